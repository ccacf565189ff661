"""A bubblewrap sandbox for running a student's code: nothing it does reaches the grader or another student.

Every process of a submission -- the graded functions (``grade_worker.py``) and
each notebook with its kernel (``sandbox_notebook.py``) -- runs through
:class:`Box.popen`: ``bwrap`` (Debian package ``bubblewrap``) with

* its own PID, network, IPC and UTS namespaces and a new session: no network
  (only a loopback of its own), no view of other processes, no terminal to
  inject keystrokes into; it dies with the grader (``--die-with-parent``), and
  when its first process ends the kernel ends every other one (a ``setsid``
  daemon included);
* a cleared environment, and read-only binds of only what Python needs: ``/usr``,
  the interpreter's prefix (its own site-packages hidden), and the workbook
  environment's site-packages at ``/opt/site-packages`` with the editable
  install's files masked -- no path leads to the workbook, its ``tools/``, its
  reference ``lib/`` or the hidden checks;
* ``/box``, a size-capped tmpfs, as the only writable place (with ``/tmp``,
  another capped tmpfs), into which the grader binds, read-only, exactly the
  folders it gives (:attr:`Box.ro`): the student edition's ``lib`` with the
  student's modules, the inputs, the data;
* a user id of its own per concurrent submission (``61000 + slot`` when the
  grader is root; the grader's own id otherwise), so a process-count limit of
  one submission is not shared with another;
* rlimits (:class:`Limits`): address space, CPU seconds, file size, open files,
  processes, no core files.

What crosses back is data only: the process's standard output, read by the
grader with a size cap (:func:`read_reply`), and its exit.  Nothing of the
sandbox's filesystem is read afterwards: ``/box`` vanishes with it.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import resource
import select
import shutil
import subprocess
import sys
import sysconfig
import time
from dataclasses import dataclass, field
from pathlib import Path

BOX = "/box"
SITE = "/opt/site-packages"
UID_BASE = 61000  # the sandboxes' user ids when the grader is root: UID_BASE + slot
MAX_REPLY = 64 * 2**20  # bytes of one reply line


class SandboxUnavailable(RuntimeError):
    """bubblewrap is missing or cannot create its namespaces here (the message says which and what to do)."""


@dataclass(frozen=True)
class Limits:
    """rlimits of every process in a sandbox (each process its own, except ``processes``: per user id)."""

    memory: int = 4 * 2**30  # address space, bytes
    cpu: int = 120  # CPU seconds of one process
    file_size: int = 64 * 2**20  # largest file a process may write, bytes
    open_files: int = 512
    processes: int = 256  # processes and threads of the sandbox's user id
    box_size: int = 256 * 2**20  # the writable tmpfs /box (and as much again for /tmp)

    def apply(self, processes: int) -> None:
        """Set the rlimits in this process (called between fork and exec: inherited by everything after)."""
        for kind, value in ((resource.RLIMIT_AS, self.memory), (resource.RLIMIT_CPU, self.cpu),
                            (resource.RLIMIT_FSIZE, self.file_size), (resource.RLIMIT_NOFILE, self.open_files),
                            (resource.RLIMIT_CORE, 0), (resource.RLIMIT_NPROC, processes)):
            resource.setrlimit(kind, (value, value))


def _purelib() -> Path:
    return Path(sysconfig.get_paths()["purelib"])


@functools.lru_cache(maxsize=1)
def _base_site_packages() -> tuple[str, ...]:
    """The site-packages folders of the base interpreter (hidden in the sandbox: only the venv's are seen)."""
    base = Path(sys.base_prefix) / "bin" / Path(sys.executable).name
    python = base if base.exists() else Path(sys.executable)
    out = subprocess.run([str(python), "-I", "-c", "import json, site; print(json.dumps(site.getsitepackages()))"],
                         capture_output=True, text=True, timeout=60)
    found = json.loads(out.stdout) if out.returncode == 0 else []
    return tuple(p for p in found if Path(p).is_dir() and Path(p).resolve() != _purelib().resolve())


def python() -> str:
    """The interpreter the sandbox runs: the base interpreter of this environment (same version, same ABI)."""
    for candidate in (Path(sys.base_prefix) / "bin" / f"python{sys.version_info.major}.{sys.version_info.minor}",
                      Path(sys.base_prefix) / "bin" / "python3"):
        if candidate.exists():
            return str(candidate)
    raise SandboxUnavailable(f"no interpreter found under {sys.base_prefix}/bin")


class _Slots:
    """Which sandbox user ids are in use, machine-wide: slot ``k`` is held by an exclusive lock on
    ``/tmp/hma-sandbox-slot-<k>.lock`` for as long as one submission is graded (other grading processes,
    pytest workers included, take other slots)."""

    @contextlib.contextmanager
    def take(self):
        import fcntl

        for slot in range(1000):
            fd = os.open(f"/tmp/hma-sandbox-slot-{slot}.lock", os.O_RDWR | os.O_CREAT, 0o600)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            try:
                yield slot
            finally:
                os.close(fd)
            return
        raise SandboxUnavailable("all 1000 sandbox slots are taken")


SLOTS = _Slots()


@dataclass
class Box:
    """How the processes of one submission are run: the read-only folders they see, their limits.

    ``ro`` maps a name to a host path, seen read-only at ``/box/<name>`` (a file or
    a folder); ``slot`` picks the user id.  With ``sandboxed=False`` (the grader's
    explicit ``--unsandboxed``) the same processes run directly, in a temporary
    folder holding links to ``ro``, with the same rlimits and environment but no
    isolation at all.
    """

    ro: dict = field(default_factory=dict)
    limits: Limits = field(default_factory=Limits)
    slot: int = 0
    sandboxed: bool = True
    _scratch: Path | None = None

    def path(self, name: str = "") -> str:
        """Where a process in the box sees ``name`` (``/box/<name>``, or in the scratch folder unsandboxed)."""
        root = BOX if self.sandboxed else str(self._scratch_dir())
        return f"{root}/{name}" if name else root

    def _scratch_dir(self) -> Path:
        if self._scratch is None:
            import tempfile

            self._scratch = Path(tempfile.mkdtemp(prefix="unsandboxed-"))
            for name, host in self.ro.items():
                (self._scratch / name).parent.mkdir(parents=True, exist_ok=True)
                (self._scratch / name).symlink_to(Path(host).resolve())
            for name in ("work", "home"):
                (self._scratch / name).mkdir()
        return self._scratch

    def close(self) -> None:
        if self._scratch is not None:
            shutil.rmtree(self._scratch, ignore_errors=True)
            self._scratch = None

    def environment(self) -> dict:
        home = self.path("home")
        site = SITE if self.sandboxed else str(_purelib())
        return {"PATH": "/usr/bin:/bin", "HOME": home, "LANG": "C.UTF-8", "PYTHONPATH": f"{site}:{self.path()}",
                "PYTHONNOUSERSITE": "1", "PYTHONDONTWRITEBYTECODE": "1", "MPLCONFIGDIR": f"{home}/.matplotlib",
                "IPYTHONDIR": f"{home}/.ipython", "JUPYTER_CONFIG_DIR": f"{home}/.jupyter",
                "JUPYTER_DATA_DIR": f"{home}/.jupyter-data", "JUPYTER_RUNTIME_DIR": f"{home}/.jupyter-runtime",
                "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

    def command(self, argv: list[str]) -> list[str]:
        """The ``bwrap`` command line that runs ``argv`` in the sandbox (see the module docstring)."""
        # --as-pid-1: the command is the namespace's init, so when it ends the kernel ends every other process
        # in the namespace before it is reaped (a reaper init would wait for them, and outlive the command)
        cmd = ["bwrap", "--unshare-pid", "--as-pid-1", "--unshare-net", "--unshare-ipc", "--unshare-uts",
               "--unshare-cgroup-try", "--die-with-parent", "--new-session", "--clearenv"]
        root = os.geteuid() == 0
        if not root:
            cmd += ["--unshare-user"]
        else:  # bwrap binds as root, then setpriv drops to the slot's own user id before anything else runs
            cmd += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
        made: set[str] = {"/"}

        def parents(dest: str):
            for parent in reversed(Path(dest).parents):
                p = str(parent)
                if p not in made and p not in ("/usr",) and not p.startswith("/usr/"):
                    cmd.extend(["--perms", "0755", "--dir", p])
                    made.add(p)

        cmd += ["--ro-bind", "/usr", "/usr"]
        for name in ("bin", "lib", "lib64", "sbin"):
            if Path(f"/{name}").is_symlink():
                cmd += ["--symlink", os.readlink(f"/{name}"), f"/{name}"]
            elif Path(f"/{name}").is_dir():
                cmd += ["--ro-bind", f"/{name}", f"/{name}"]
        prefix = str(Path(sys.base_prefix).resolve())
        if not prefix.startswith("/usr"):
            parents(prefix)
            cmd += ["--ro-bind", prefix, prefix]
        for hidden in _base_site_packages():
            cmd += ["--tmpfs", hidden]
        parents(SITE)
        purelib = _purelib()
        cmd += ["--ro-bind", str(purelib), SITE]
        for editable in sorted(purelib.glob("__editable__*")):  # the workbook's editable install: masked
            cmd += ["--ro-bind", "/dev/null", f"{SITE}/{editable.name}"]
        cmd += ["--dev", "/dev", "--proc", "/proc",
                "--size", str(self.limits.box_size), "--perms", "1777", "--tmpfs", "/tmp",
                "--size", str(self.limits.box_size), "--perms", "1777", "--tmpfs", BOX]
        for name in ("work", "home"):
            cmd += ["--perms", "1777", "--dir", f"{BOX}/{name}"]
        for name, host in sorted(self.ro.items()):
            for parent in reversed(Path(name).parents[:-1]):
                if f"{BOX}/{parent}" not in made:
                    cmd += ["--perms", "0755", "--dir", f"{BOX}/{parent}"]
                    made.add(f"{BOX}/{parent}")
            cmd += ["--ro-bind", str(Path(host).resolve()), f"{BOX}/{name}"]
        for key, value in self.environment().items():
            cmd += ["--setenv", key, value]
        cmd += ["--chdir", f"{BOX}/work"]
        if root:
            uid = str(UID_BASE + self.slot)
            cmd += ["/usr/bin/setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--no-new-privs",
                    "--inh-caps=-all", "--bounding-set=-all", "--"]
        return cmd + list(argv)

    def _processes(self) -> int:
        """The process limit: the slot's own user id as root; else shared with this user's other processes."""
        if os.geteuid() == 0 and self.sandboxed:
            return self.limits.processes
        return _own_processes() + self.limits.processes

    def popen(self, argv: list[str]) -> subprocess.Popen:
        """Start ``argv`` in the box: stdin and stdout are pipes, stderr is discarded (noise, and unbounded).

        The returned process has ``sandbox_pid``: the command, the init of the
        sandbox's PID namespace (as seen here); :func:`stop` ends it, and with it
        every process in the namespace, before the ``bwrap`` process returns.
        """
        processes = self._processes()
        info_read, info_write = os.pipe()
        if self.sandboxed:
            cmd, env, cwd = self.command(argv), {}, None
            cmd[1:1] = ["--info-fd", str(info_write)]
        else:
            cmd, env, cwd = list(argv), self.environment(), self.path("work")
        try:
            proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                    env=env, cwd=cwd, start_new_session=True, pass_fds=(info_write,),
                                    preexec_fn=lambda: self.limits.apply(processes))
        finally:
            os.close(info_write)
        with os.fdopen(info_read, "rb") as info:  # bwrap writes it, then closes it, before the command starts
            text = info.read(4096) if self.sandboxed else b""
        try:
            proc.sandbox_pid = int(json.loads(text)["child-pid"])
        except (ValueError, KeyError, TypeError):
            proc.sandbox_pid = None
        return proc


def _own_processes() -> int:
    uid = os.getuid()
    count = 0
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            with contextlib.suppress(OSError):
                if os.stat(entry.path).st_uid == uid:
                    count += len(os.listdir(f"{entry.path}/task"))
    return count


def stop(proc: subprocess.Popen, grace: float = 0.0) -> None:
    """End a box's processes and wait until every one is gone.

    With ``grace``, the box's command may first end by itself (its input is
    closed: a worker's loop ends) for that many seconds.  Then, sandboxed: SIGKILL
    to the command, the namespace's init, whose end makes the kernel end every
    other process in the namespace; ``bwrap`` returns only after that (while it
    has not returned, the init's pid cannot have been reused).  Unsandboxed:
    SIGKILL to the process group.
    """
    with contextlib.suppress(OSError):
        if proc.stdin is not None:
            proc.stdin.close()
    if grace > 0:
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=grace)
    if proc.poll() is None:
        pid = getattr(proc, "sandbox_pid", None)
        with contextlib.suppress(ProcessLookupError):
            if pid:
                os.kill(pid, 9)
            else:
                os.killpg(proc.pid, 9)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=30)
    with contextlib.suppress(OSError):
        if proc.stdout is not None:
            proc.stdout.close()


class Reader:
    """Lines from a box's standard output, each within a deadline and :data:`MAX_REPLY` bytes."""

    def __init__(self, proc: subprocess.Popen, max_bytes: int = MAX_REPLY):
        self.proc, self.fd, self.max_bytes = proc, proc.stdout.fileno(), max_bytes
        self.buffer = b""
        os.set_blocking(self.fd, False)

    def line(self, limit: float) -> tuple[bytes | None, str | None]:
        """``(line, None)``, or ``(None, why)``: ``"timeout"``, ``"closed"`` (the process ended) or ``"too long"``."""
        deadline = time.monotonic() + limit
        while b"\n" not in self.buffer:
            if len(self.buffer) > self.max_bytes:
                return None, "too long"
            left = deadline - time.monotonic()
            if left <= 0:
                return None, "timeout"
            ready, _, _ = select.select([self.fd], [], [], min(left, 0.5))
            if ready:
                try:
                    chunk = os.read(self.fd, 1 << 20)
                except BlockingIOError:
                    continue
                if not chunk:
                    return None, "closed"
                self.buffer += chunk
        line, self.buffer = self.buffer.split(b"\n", 1)
        if len(line) > self.max_bytes:
            return None, "too long"
        return line, None


@functools.lru_cache(maxsize=1)
def unavailable() -> str | None:
    """None when a sandbox can be made here; else why not, and how to fix it (checked once per process)."""
    if shutil.which("bwrap") is None:
        return ("bubblewrap is not installed: as root, `apt-get install bubblewrap` (Debian/Ubuntu), "
                "`dnf install bubblewrap` (Fedora); then grade again")
    box = Box()
    try:
        proc = box.popen([python(), "-c", "print('ok')"])
        out, _ = proc.communicate(timeout=60)
    except (OSError, subprocess.TimeoutExpired, SandboxUnavailable) as exc:
        return f"bubblewrap could not start a sandbox ({exc})"
    if proc.returncode != 0 or out.strip() != b"ok":
        probe = subprocess.run(box.command(["/bin/true"]), capture_output=True, text=True, timeout=60)
        why = probe.stderr.strip().splitlines()[-1:] or [f"exit status {proc.returncode}"]
        return (f"bubblewrap cannot create its namespaces here ({why[0]}); on a machine that forbids "
                "unprivileged user namespaces run the grader as root, or enable them "
                "(sysctl kernel.unprivileged_userns_clone=1)")
    return None
