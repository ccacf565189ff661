"""How much of the machine a sandbox has used, and its share of the CPU: one :class:`Meter` per box.

A box's time limits (a call, the import, a notebook, a submission) are judged on
the box's **own time**, never on the wall clock of a box that other processes
starved::

    box time = max(CPU time of the box's whole process tree,
                   wall time - time the box was runnable but waiting for a CPU)

so a box that computes is charged its CPU (every process it started, ``setsid``
daemons and forked children included, ended ones too), a box that sleeps is
charged the wall time it slept, and a box that waits for a CPU because a
neighbour (or anything else on the machine) is using it is charged nothing for
that wait.  A wall-clock backstop (:data:`WALL_FACTOR` times the limit) still
ends a box whose time the meter cannot see (it bounds what a box can cost).

Where the numbers come from, best first (the ``kind`` of a :class:`Meter`):

* **cgroup v2** (a group of its own under the unified hierarchy, where this
  process may create one): ``cpu.stat`` ``usage_usec`` (the whole group's CPU,
  ended processes included), ``cpu.pressure`` ``some total`` (time at least one
  of its tasks was runnable and not running), ``cgroup.kill``; and, where the
  ``cpu`` and ``pids`` controllers are enabled for it, ``cpu.max`` (at most
  :data:`CPUS` CPU per box), ``cpu.weight`` (every box the same share) and
  ``pids.max``;
* **cgroup v1** (the ``cpu``, ``cpuacct``, ``pids`` hierarchies, each used where
  this process may create a group): ``cpu.cfs_quota_us`` (:data:`CPUS` CPU per
  box), ``cpu.shares`` (every box the same), ``cpuacct.usage``, ``pids.max``, and
  the waiting time of the group's tasks from ``/proc/<tid>/schedstat``;
* **the process tree** (no cgroup can be made, e.g. a TA who is not root): the
  CPU time (``/proc/<pid>/stat``: its own and its reaped children's) and the
  waiting time (``schedstat``) of every process descending from the box's first
  process.  This measures, it does not share: the box gets no guaranteed share
  of the CPU, but a starved box is still judged on its own CPU.

A hybrid machine (v1 controllers, a controller-less v2 hierarchy beside them)
uses both: v1 for the shares, the quota and the process count, v2 for the
CPU, the waiting time and the kill.  ``HMA_BOX_METER=tree`` makes no cgroup
(the fallback, as a TA who is not root gets it); ``HMA_BOX_METER=wall`` also
judges by the wall clock, as the grader did before (only to compare with).  Groups are created in this process's own
cgroup (v1) or at the v2 hierarchy's root (as root, where its controllers are
enabled; else in this process's own delegated cgroup), named
``hma-box-<grader pid>-<n>``, and removed when the box has ended.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import signal
import time
from pathlib import Path

CPUS = 1.0  # CPUs one box may use at most (its quota); its share is the same as every other box's
#: a limit of L seconds of box time ends the box after at most WALL_FACTOR * L s of wall time in any case: a box
#: starved up to this much is still judged on its own time (with cgroups nothing of a box escapes the meter; the
#: process tree misses processes whose parent did not wait for them)
WALL_FACTOR = 20.0
V1_CONTROLLERS = ("cpu", "cpuacct", "pids")
PERIOD_US = 100_000
_COUNTER = itertools.count()
_SWEPT: set = set()


def _unescape(text: str) -> str:
    """A mountinfo path (spaces and backslashes are written as octal escapes)."""
    return text.replace("\\040", " ").replace("\\011", "\t").replace("\\012", "\n").replace("\\134", "\\")


def _mounts() -> tuple[Path | None, dict]:
    """The cgroup v2 mount point, and controller -> v1 mount point, from ``/proc/self/mountinfo``."""
    v2, v1 = None, {}
    with contextlib.suppress(OSError):
        for line in Path("/proc/self/mountinfo").read_text().splitlines():
            left, _, right = line.partition(" - ")
            fields, tail = left.split(), right.split()
            if len(fields) < 5 or len(tail) < 3:
                continue
            point = Path(_unescape(fields[4]))
            if tail[0] == "cgroup2" and v2 is None:
                v2 = point
            elif tail[0] == "cgroup":
                for option in tail[2].split(","):
                    if option in V1_CONTROLLERS:
                        v1.setdefault(option, point)
    return v2, v1


def _own_cgroups() -> dict:
    """controller (``""`` for v2) -> this process's cgroup path in that hierarchy, from ``/proc/self/cgroup``."""
    own = {}
    with contextlib.suppress(OSError):
        for line in Path("/proc/self/cgroup").read_text().splitlines():
            _, controllers, path = line.split(":", 2)
            for name in controllers.split(",") if controllers else [""]:
                own[name] = path
    return own


def _write(path: Path, value: str) -> bool:
    try:
        path.write_text(value)
        return True
    except OSError:
        return False


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _sweep(parent: Path) -> None:
    """Remove the groups a grader that is gone left in ``parent`` (once per folder and process)."""
    if parent in _SWEPT:
        return
    _SWEPT.add(parent)
    with contextlib.suppress(OSError):
        for entry in parent.iterdir():
            parts = entry.name.split("-")
            if entry.name.startswith("hma-box-") and len(parts) == 4 and parts[2].isdigit() \
                    and not _alive(int(parts[2])):
                _write(entry / "cgroup.kill", "1")
                with contextlib.suppress(OSError):
                    entry.rmdir()


def _make(parent: Path, name: str) -> Path | None:
    _sweep(parent)
    group = parent / name
    try:
        group.mkdir()
    except OSError:
        return None
    if not os.access(group / "cgroup.procs", os.W_OK):
        with contextlib.suppress(OSError):
            group.rmdir()
        return None
    return group


# --------------------------------------------------------------------------- the process tree


def _stat(pid: str) -> tuple[int, float] | None:
    """(parent pid, CPU seconds: its own and its reaped children's) of a process, from ``/proc/<pid>/stat``."""
    text = _read(Path(f"/proc/{pid}/stat"))
    fields = text[text.rfind(")") + 2:].split()
    if len(fields) < 15:
        return None
    ticks = sum(int(f) for f in fields[11:15])  # utime, stime, cutime, cstime
    return int(fields[1]), ticks / os.sysconf("SC_CLK_TCK")


def _waited(pid: str) -> float:
    """Seconds the threads of a process have spent runnable but not running (``schedstat``'s run delay)."""
    total = 0
    with contextlib.suppress(OSError):
        for task in os.scandir(f"/proc/{pid}/task"):
            parts = _read(Path(task.path) / "schedstat").split()
            if len(parts) >= 2:
                total += int(parts[1])
    return total / 1e9


def tree_usage(root: int | None) -> tuple[float, float]:
    """(CPU seconds, waiting seconds) of ``root`` and every process descending from it, now alive or a zombie
    (``root=None``: of every process this ``/proc`` shows -- inside a box, the whole box)."""
    table = {}
    with contextlib.suppress(OSError):
        for entry in os.scandir("/proc"):
            if entry.name.isdigit() and (found := _stat(entry.name)) is not None:
                table[int(entry.name)] = found
    if root is None:
        members = set(table)
    else:
        children: dict = {}
        for pid, (ppid, _) in table.items():
            children.setdefault(ppid, []).append(pid)
        members, todo = set(), [root] if root in table else []
        while todo:
            pid = todo.pop()
            if pid not in members:
                members.add(pid)
                todo += children.get(pid, [])
    return sum(table[p][1] for p in members), sum(_waited(str(p)) for p in members)


# --------------------------------------------------------------------------- one box's meter


class Meter:
    """One box's groups (or, without them, its process tree): its CPU share and what it has used.

    Create it before the box's first process, call :meth:`join` in that process
    before it runs anything (``preexec_fn``), set :attr:`root` to its pid, read
    :meth:`usage` while it runs, and :meth:`close` it after the box has ended.
    """

    def __init__(self, processes: int | None = None, cpus: float = CPUS, cgroups: bool = True):
        self.v2: Path | None = None
        self.v1: dict = {}  # controller -> group folder
        self.root: int | None = None  # the box's first process (the process tree's root)
        self.everything = False  # the tree is every process this /proc shows (inside the box)
        self._last = (0.0, 0.0)
        mode = os.environ.get("HMA_BOX_METER", "")
        self.wall_clock = mode == "wall"  # judge by the wall clock, as the grader did before (a test's control)
        if cgroups and mode not in ("tree", "wall"):
            self._create(processes, cpus)

    @classmethod
    def inside(cls) -> Meter:
        """The meter of the box this process runs in (its PID namespace: every process ``/proc`` shows)."""
        meter = cls(cgroups=False)
        meter.everything = True
        return meter

    @property
    def kind(self) -> str:
        """``cgroup v2``, ``cgroup v1``, ``cgroup v1 + v2`` or ``process tree``: where the figures come from."""
        kinds = (["cgroup v1"] if self.v1 else []) + (["cgroup v2"] if self.v2 else [])
        return " + ".join(kinds) or "process tree"

    @property
    def shared(self) -> bool:
        """Whether the box has a CPU share and quota of its own (a ``cpu`` controller group)."""
        return "cpu" in self.v1 or (self.v2 is not None and (self.v2 / "cpu.max").exists())

    def _create(self, processes: int | None, cpus: float) -> None:
        name = f"hma-box-{os.getpid()}-{next(_COUNTER)}"
        mount_v2, mounts_v1 = _mounts()
        own = _own_cgroups()
        if mount_v2 is not None:
            parents = [mount_v2] if os.geteuid() == 0 else []
            parents.append(mount_v2 / own.get("", "/").lstrip("/"))
            for parent in dict.fromkeys(parents):
                if (group := _make(parent, name)) is not None:
                    self.v2 = group
                    break
        if self.v2 is not None:
            if (self.v2 / "cpu.max").exists():  # the cpu controller is enabled here: a quota (the weight is equal)
                _write(self.v2 / "cpu.max", f"{int(cpus * PERIOD_US)} {PERIOD_US}")
            if processes and (self.v2 / "pids.max").exists():
                _write(self.v2 / "pids.max", str(processes))
        made: dict = {}
        for controller, mount in mounts_v1.items():
            parent = mount / own.get(controller, "/").lstrip("/")
            if parent not in made:
                made[parent] = _make(parent, name)
            if made[parent] is not None:
                self.v1[controller] = made[parent]
        if "cpu" in self.v1:
            _write(self.v1["cpu"] / "cpu.cfs_period_us", str(PERIOD_US))
            _write(self.v1["cpu"] / "cpu.cfs_quota_us", str(int(cpus * PERIOD_US)))
        if processes and "pids" in self.v1:
            _write(self.v1["pids"] / "pids.max", str(processes))

    def _groups(self) -> list[Path]:
        return list(dict.fromkeys([*self.v1.values(), *([self.v2] if self.v2 else [])]))

    def join(self) -> None:
        """Move the calling process into the box's groups (between ``fork`` and ``exec``: everything it starts
        is in them too)."""
        for group in self._groups():
            with contextlib.suppress(OSError):
                fd = os.open(group / "cgroup.procs", os.O_WRONLY)
                try:
                    os.write(fd, b"0")
                finally:
                    os.close(fd)

    def usage(self) -> tuple[float, float]:
        """(CPU seconds, waiting seconds) of the whole box so far; never less than an earlier reading."""
        cpu = waited = None
        if self.v2 is not None:
            for line in _read(self.v2 / "cpu.stat").splitlines():
                if line.startswith("usage_usec "):
                    cpu = int(line.split()[1]) / 1e6
            for line in _read(self.v2 / "cpu.pressure").splitlines():
                if line.startswith("some "):
                    waited = int(line.rsplit("total=", 1)[1]) / 1e6
        if cpu is None and "cpuacct" in self.v1:
            text = _read(self.v1["cpuacct"] / "cpuacct.usage").strip()
            cpu = int(text) / 1e9 if text.isdigit() else None
        if waited is None and self.v1:
            tasks = _read(next(iter(self.v1.values())) / "tasks").split()
            waited = sum(_waited(t) for t in tasks)  # a thread's /proc/<tid> holds its schedstat
        if cpu is None or waited is None:
            tree = tree_usage(None) if self.everything else tree_usage(self.root) if self.root else (0.0, 0.0)
            cpu = tree[0] if cpu is None else cpu
            waited = tree[1] if waited is None else waited
        self._last = (max(self._last[0], cpu), max(self._last[1], waited))
        return self._last

    def pids(self) -> list[int]:
        """The processes in the box's groups (empty without groups)."""
        for group in self._groups():
            return [int(p) for p in _read(group / "cgroup.procs").split()]
        return []

    def kill(self) -> None:
        """SIGKILL every process in the box's groups (``cgroup.kill`` where there is one)."""
        if self.v2 is not None and _write(self.v2 / "cgroup.kill", "1"):
            return
        for _ in range(20):  # a process forking while it is killed: until the group is empty
            pids = self.pids()
            if not pids:
                return
            for pid in pids:
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
            time.sleep(0.01)

    def close(self, wait: float = 10.0) -> None:
        """End what is left in the groups and remove them (a group leaves once its last process is reaped)."""
        groups = self._groups()
        if not groups:
            return
        self.kill()
        deadline = time.monotonic() + wait
        for group in groups:
            while True:
                try:
                    group.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    if time.monotonic() > deadline:
                        break
                    self.kill()
                    time.sleep(0.02)
        self.v2, self.v1 = None, {}


class Stopwatch:
    """A box's own time since it was started (see the module docstring)."""

    def __init__(self, meter: Meter):
        self.meter = meter
        self.wall0 = time.monotonic()
        self.cpu0, self.waited0 = meter.usage()

    def wall(self) -> float:
        return time.monotonic() - self.wall0

    def elapsed(self) -> float:
        """Seconds of box time: max(its CPU, wall time less its waiting for a CPU)."""
        if self.meter.wall_clock:
            return self.wall()
        cpu, waited = self.meter.usage()
        return max(0.0, cpu - self.cpu0, self.wall() - (waited - self.waited0))

    def over(self, limit: float) -> bool:
        """Whether the box has used ``limit`` seconds of its time, or :data:`WALL_FACTOR` times that of wall."""
        wall = self.wall()
        if wall * (os.cpu_count() or 1) < limit:  # its CPU since the start is at most wall x cores: not yet
            return False
        return wall >= WALL_FACTOR * limit or self.elapsed() >= limit
