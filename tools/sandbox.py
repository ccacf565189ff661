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
* ``/box``, a size-capped tmpfs, as the only writable place (with ``/tmp``
  and ``/dev/shm``, capped tmpfs too: the sandbox's root, its ``/dev`` and its
  masks are remounted read-only), into which the grader binds, read-only,
  exactly the folders it gives (:attr:`Box.ro`): the student edition's ``lib``
  with the student's modules, the inputs, the data;
* cgroups of its own (:class:`boxtime.Meter`, joined before ``bwrap`` runs):
  the same CPU share as every other box, at most one CPU, a process count;
  and every time limit judged on the box's own time (:mod:`boxtime`), never on
  the wall clock of a box a neighbour starved;
* a user id of its own per concurrent submission (``61000 + slot`` when the
  grader is root; the grader's own id otherwise), so a process-count limit of
  one submission is not shared with another;
* rlimits (:class:`Limits`): address space, CPU seconds, file size, open files,
  processes, no core files;
* a fresh, empty session keyring (joined before ``bwrap`` starts) and a seccomp
  filter (:func:`seccomp_program`, given to ``bwrap --seccomp``) that makes the
  kernel-keyring calls (``keyctl``, ``add_key``, ``request_key``), ``ptrace``,
  ``pidfd_getfd``, ``process_vm_readv/writev``, ``kcmp``, ``perf_event_open``,
  ``bpf``, ``userfaultfd`` and ``io_uring`` fail with ``EPERM``: bwrap's
  namespaces do not isolate keyrings, so without it code inside could read the
  grader's session keyring, or leave a key in the slot user's keyring for the
  next submission (:func:`clear_user_keyrings` empties it around each one).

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
import stat
import subprocess
import sys
import sysconfig
from dataclasses import dataclass, field
from pathlib import Path

import boxtime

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
    shm_size: int = 16 * 2**20  # the writable tmpfs /dev/shm (POSIX shared memory, semaphores)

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


# --------------------------------------------------------------------------- seccomp and keyrings

#: Calls denied in every sandbox (EPERM), by name: keyrings, looking into other processes, and kernel
#: interfaces a graded function never needs.
DENIED = ("keyctl", "add_key", "request_key", "ptrace", "pidfd_getfd", "process_vm_readv", "process_vm_writev",
          "kcmp", "perf_event_open", "bpf", "userfaultfd", "io_uring_setup", "io_uring_enter", "io_uring_register")
#: machine -> (AUDIT_ARCH_*, syscall numbers of :data:`DENIED`); from the kernel's syscall tables
_SYSCALLS = {
    "x86_64": (0xC000003E, {"keyctl": 250, "add_key": 248, "request_key": 249, "ptrace": 101, "pidfd_getfd": 438,
                            "process_vm_readv": 310, "process_vm_writev": 311, "kcmp": 312, "perf_event_open": 298,
                            "bpf": 321, "userfaultfd": 323, "io_uring_setup": 425, "io_uring_enter": 426,
                            "io_uring_register": 427}),
    "aarch64": (0xC00000B7, {"keyctl": 219, "add_key": 217, "request_key": 218, "ptrace": 117, "pidfd_getfd": 438,
                             "process_vm_readv": 270, "process_vm_writev": 271, "kcmp": 272, "perf_event_open": 241,
                             "bpf": 280, "userfaultfd": 282, "io_uring_setup": 425, "io_uring_enter": 426,
                             "io_uring_register": 427}),
}
_X32_BIT = 0x40000000  # x86_64's x32 ABI: same calls, numbers with this bit (denied whole)
KEYCTL_JOIN_SESSION_KEYRING, KEYCTL_CLEAR = 1, 7
KEY_SPEC_USER_KEYRING, KEY_SPEC_USER_SESSION_KEYRING = -4, -5


@functools.lru_cache(maxsize=None)
def seccomp_program(machine: str | None = None) -> bytes:
    """A classic-BPF seccomp filter (``struct sock_filter[]``, as ``bwrap --seccomp FD`` reads it).

    Another architecture's calls (a 32-bit ``int 0x80``) and the x32 ABI fail
    whole; each call of :data:`DENIED` fails with ``EPERM``; every other call is allowed.
    """
    import struct

    machine = machine or os.uname().machine
    if machine not in _SYSCALLS:
        raise SandboxUnavailable(f"no seccomp table for this machine ({machine}); known: {', '.join(_SYSCALLS)}")
    arch, numbers = _SYSCALLS[machine]
    ld_abs, jeq, jge, ret = 0x20, 0x15, 0x35, 0x06  # BPF_LD|W|ABS, BPF_JMP|JEQ|K, BPF_JMP|JGE|K, BPF_RET|K
    allow, deny = 0x7FFF0000, 0x00050000 | 1  # SECCOMP_RET_ALLOW; SECCOMP_RET_ERRNO | EPERM
    nrs = [numbers[name] for name in DENIED]
    # layout: 0 ld arch; 1 jeq arch; 2 ld nr; 3 jge x32; 4.. jeq each; then ret allow; ret deny
    n = len(nrs)
    deny_at = 4 + n + 1
    prog = [(ld_abs, 0, 0, 4), (jeq, 0, deny_at - 2, arch), (ld_abs, 0, 0, 0)]
    prog.append((jge, deny_at - 4, 0, _X32_BIT) if machine == "x86_64" else (jge, 0, 0, 0xFFFFFFFF))
    for k, nr in enumerate(nrs):
        prog.append((jeq, deny_at - (4 + k) - 1, 0, nr))
    prog += [(ret, 0, 0, allow), (ret, 0, 0, deny)]
    return b"".join(struct.pack("=HBBI", *ins) for ins in prog)


def _keyctl(*args: int) -> int:
    """``keyctl(2)`` through libc (no keyutils needed); -1 on failure."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    number = _SYSCALLS.get(os.uname().machine, (0, {}))[1].get("keyctl")
    if number is None:
        return -1
    return libc.syscall(ctypes.c_long(number), *[ctypes.c_long(a) for a in args])


def join_fresh_session_keyring() -> None:
    """Leave the caller's session keyring for a new, empty, anonymous one (before a sandbox starts)."""
    _keyctl(KEYCTL_JOIN_SESSION_KEYRING, 0)


def clear_user_keyrings(uid: int) -> None:
    """Empty the user and user-session keyrings of ``uid`` (a slot's user id, as root): nothing left by one
    submission is there for the next.  Runs ``/bin/true`` as that user, clearing them on the way."""
    def as_uid():
        _keyctl(KEYCTL_CLEAR, KEY_SPEC_USER_KEYRING)
        _keyctl(KEYCTL_CLEAR, KEY_SPEC_USER_SESSION_KEYRING)

    with contextlib.suppress(OSError, subprocess.SubprocessError):
        subprocess.run(["/bin/true"], user=uid, group=uid, extra_groups=[], preexec_fn=as_uid, timeout=30,
                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def lock_dir() -> Path:
    """A folder of this user's own for the slot locks: ``$XDG_RUNTIME_DIR/hma-sandbox``, else
    ``~/.cache/hma-sandbox``, else ``<tmp>/hma-sandbox-<uid>`` -- never a name shared with other users
    (a lock file another user made first would stop this one: ``PermissionError``)."""
    import tempfile

    uid = os.geteuid()
    candidates = []
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    if runtime:
        candidates.append(Path(runtime) / "hma-sandbox")
    home = os.environ.get("HOME")
    if home:
        candidates.append(Path(home) / ".cache" / "hma-sandbox")
    candidates.append(Path(tempfile.gettempdir()) / f"hma-sandbox-{uid}")
    for folder in candidates:
        try:
            folder.mkdir(mode=0o700, parents=True, exist_ok=True)
            info = os.lstat(folder)
        except OSError:
            continue
        if stat.S_ISDIR(info.st_mode) and info.st_uid == uid and os.access(folder, os.W_OK):
            return folder
    raise SandboxUnavailable(f"no folder of this user's own for the sandbox's locks (tried "
                             f"{', '.join(map(str, candidates))})")


class _Slots:
    """Which sandbox user ids are in use: slot ``k`` is held by an exclusive lock on
    ``<lock_dir>/slot-<k>.lock`` for as long as one submission is graded (other grading processes of the same
    user, pytest workers included, take other slots).  As root the folder is root's, so the slots (and their
    user ids) are shared by every grader root runs; another user's graders have their own."""

    @contextlib.contextmanager
    def take(self):
        import fcntl

        folder = lock_dir()
        for slot in range(1000):
            fd = os.open(folder / f"slot-{slot}.lock", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            try:
                if os.geteuid() == 0:
                    clear_user_keyrings(UID_BASE + slot)
                yield slot
            finally:
                if os.geteuid() == 0:
                    clear_user_keyrings(UID_BASE + slot)
                os.close(fd)
            return
        raise SandboxUnavailable("all 1000 sandbox slots are taken")


SLOTS = _Slots()


class View:
    """What a ``bwrap`` sandbox sees: its mount arguments, built in order, each destination's missing parent
    folders made first (0755, in the sandbox's own root).  Used by :class:`Box` and by the class hub's
    spawner (``tools/hub/class_spawner.py``)."""

    def __init__(self):
        self.args: list[str] = []
        self.made: set[str] = {"/"}

    def parents(self, dest: str) -> None:
        for parent in reversed(Path(dest).parents):
            p = str(parent)
            if p not in self.made and p != "/usr" and not p.startswith("/usr/"):
                self.args += ["--perms", "0755", "--dir", p]
                self.made.add(p)

    def bind(self, source, dest=None, writable: bool = False) -> None:
        """``source`` at ``dest`` (default: the same path), read-only unless ``writable``."""
        dest = str(dest or source)
        self.parents(dest)
        self.args += ["--bind" if writable else "--ro-bind", str(source), dest]
        self.made.add(dest)

    def system(self, prefix: str | None = None) -> None:
        """``/usr``, the ``/bin``, ``/lib``, ``/lib64``, ``/sbin`` links (or folders) and the interpreter's prefix
        (``sys.base_prefix``: the base interpreter, without its site-packages' contents), read-only."""
        self.args += ["--ro-bind", "/usr", "/usr"]
        for name in ("bin", "lib", "lib64", "sbin"):
            if Path(f"/{name}").is_symlink():
                self.args += ["--symlink", os.readlink(f"/{name}"), f"/{name}"]
            elif Path(f"/{name}").is_dir():
                self.args += ["--ro-bind", f"/{name}", f"/{name}"]
        prefix = str(Path(prefix or sys.base_prefix).resolve())
        if not prefix.startswith("/usr"):
            self.bind(prefix)

    def devices(self, shm_size: int) -> None:
        """``/dev`` (bwrap's device nodes) with a ``/dev/shm`` of ``shm_size`` bytes, and a fresh ``/proc`` with
        the kernel's key listings masked (keys are not namespaced: their names stay unseen).  Call
        :meth:`read_only` with ``/dev`` once every mount is made."""
        self.args += ["--dev", "/dev", "--perms", "1777", "--size", str(shm_size), "--tmpfs", "/dev/shm",
                      "--proc", "/proc"]
        for listing in ("/proc/keys", "/proc/key-users"):
            if Path(listing).exists():
                self.args += ["--ro-bind", "/dev/null", listing]

    def read_only(self, *mounts: str) -> None:
        self.args += [a for m in mounts for a in ("--remount-ro", m)]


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
        view = View()
        view.system()
        masks = list(_base_site_packages())
        for hidden in masks:  # empty, read-only (remounted below), a page at most
            view.args += ["--perms", "0555", "--size", "4096", "--tmpfs", hidden]
        purelib = _purelib()
        view.bind(purelib, SITE)
        for editable in sorted(purelib.glob("__editable__*")):  # the workbook's editable install: masked
            view.args += ["--ro-bind", "/dev/null", f"{SITE}/{editable.name}"]
        view.devices(self.limits.shm_size)
        view.args += ["--size", str(self.limits.box_size), "--perms", "1777", "--tmpfs", "/tmp",
                      "--size", str(self.limits.box_size), "--perms", "1777", "--tmpfs", BOX]
        view.made.add(BOX)
        for name in ("work", "home"):
            view.args += ["--perms", "1777", "--dir", f"{BOX}/{name}"]
        for name, host in sorted(self.ro.items()):
            view.bind(Path(host).resolve(), f"{BOX}/{name}")
        # nothing else is writable: the sandbox's root and its /dev are tmpfs that bwrap made (owned by the grader's
        # user when it is not root), remounted read-only once every mount point in them exists
        view.read_only("/dev", *masks, "/")
        cmd += view.args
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
        every process in the namespace, before the ``bwrap`` process returns.  It
        also has ``meter`` (:class:`boxtime.Meter`): the box's own cgroups (its CPU
        share and quota, its process count), joined before ``bwrap`` runs, and what
        the box has used -- :class:`Reader` judges time limits on it.
        """
        processes = self._processes()
        meter = boxtime.Meter(processes=self.limits.processes)  # the box's CPU share, and what it uses
        info_read, info_write = os.pipe()
        passed = [info_write]
        if self.sandboxed:
            program = seccomp_program()
            filter_read, filter_write = os.pipe()  # the filter (a few hundred bytes) fits in the pipe's buffer
            os.write(filter_write, program)
            os.close(filter_write)
            passed.append(filter_read)
            cmd, env, cwd = self.command(argv), {}, None
            cmd[1:1] = ["--info-fd", str(info_write), "--seccomp", str(filter_read)]
        else:
            cmd, env, cwd = list(argv), self.environment(), self.path("work")

        def before_exec():
            meter.join()
            join_fresh_session_keyring()
            self.limits.apply(processes)

        try:
            proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                    env=env, cwd=cwd, start_new_session=True, pass_fds=tuple(passed),
                                    preexec_fn=before_exec)
        except BaseException:
            meter.close()
            raise
        finally:
            for fd in passed:
                os.close(fd)
        meter.root = proc.pid
        proc.meter = meter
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
    meter = getattr(proc, "meter", None)
    try:
        proc.wait(timeout=30)  # bwrap reaps the namespace's init, then returns
    except subprocess.TimeoutExpired:
        if meter is not None:
            meter.kill()  # bwrap too: only when it did not return
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=30)
    if meter is not None:
        meter.close()  # what is left in the box's groups (unsandboxed: what left the process group), then them
    with contextlib.suppress(OSError):
        if proc.stdout is not None:
            proc.stdout.close()


def stopwatch(proc: subprocess.Popen) -> boxtime.Stopwatch:
    """The box's own time from now on (:class:`boxtime.Stopwatch` of the process's meter)."""
    return boxtime.Stopwatch(proc.meter)


class Reader:
    """Lines from a box's standard output, each within a limit of the box's own time and :data:`MAX_REPLY` bytes."""

    def __init__(self, proc: subprocess.Popen, max_bytes: int = MAX_REPLY):
        self.proc, self.fd, self.max_bytes = proc, proc.stdout.fileno(), max_bytes
        self.buffer = b""
        os.set_blocking(self.fd, False)

    def line(self, limit: float, watch: boxtime.Stopwatch | None = None) -> tuple[bytes | None, str | None]:
        """``(line, None)``, or ``(None, why)``: ``"timeout"``, ``"closed"`` (the process ended) or ``"too long"``.

        ``limit`` is seconds of the box's own time (:mod:`boxtime`: its CPU, or the wall time it did not spend
        waiting for a CPU), counted by ``watch`` (default: from now)."""
        watch = watch or stopwatch(self.proc)
        while b"\n" not in self.buffer:
            if len(self.buffer) > self.max_bytes:
                return None, "too long"
            if watch.over(limit):
                return None, "timeout"
            ready, _, _ = select.select([self.fd], [], [], 0.1)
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
        try:
            out, _ = proc.communicate(timeout=60)
        finally:
            stop(proc)
    except (OSError, subprocess.TimeoutExpired, SandboxUnavailable) as exc:
        return f"bubblewrap could not start a sandbox ({exc})"
    if proc.returncode != 0 or out.strip() != b"ok":
        probe = subprocess.run(box.command(["/bin/true"]), capture_output=True, text=True, timeout=60)
        why = probe.stderr.strip().splitlines()[-1:] or [f"exit status {proc.returncode}"]
        return (f"bubblewrap cannot create its namespaces here ({why[0]}); on a machine that forbids "
                "unprivileged user namespaces run the grader as root, or enable them "
                "(sysctl kernel.unprivileged_userns_clone=1)")
    return None
