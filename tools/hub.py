"""A class on JupyterHub on this machine: ``make hub`` (and ``tests/test_hub.py``, ``bench/bench_hub.py``).

``python tools/hub.py [--port 8000] [--edition build/student] [--folder build/hub]``
starts JupyterHub on 127.0.0.1 with the configuration ``tools/hub/jupyterhub_config.py``
(shared-password log-in, one home per student under ``FOLDER/home/``), behind
configurable-http-proxy (npm, pinned by ``tools/hub/package-lock.json``), and prints
the nbgitpuller link that gives each student their own copy of the student edition,
pulled from its git repository (``make student`` makes ``build/student`` one).

What it installs, once, under ``FOLDER``: ``venv/`` (the edition's
``requirements.txt`` with JupyterHub and nbgitpuller, ``requirements-hub.txt``, all
pinned by ``constraints.txt``; the workbook itself is *not* installed: a student's
notebook imports the student's own ``lib/``) and ``proxy/`` (``npm ci``).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
import urllib.request
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HUB_FILES = Path(__file__).resolve().parent / "hub"
TARGET = "hma-hw2"  # the folder each student's copy lands in, in their home
UNIX_PREFIX = "hma-hub-"  # student <name> runs as the Unix user hma-hub-<name> (tools/hub/class_spawner.py)
#: the names a student may log in with: the Unix name stays within useradd's 32 characters
USERNAME_PATTERN = rf"^[a-z][a-z0-9-]{{0,{31 - len(UNIX_PREFIX)}}}$"
FIRST_NOTEBOOK = "01_rotation_formulas.ipynb"
#: JupyterLab's news and update pop-ups (they would cover a student's first screen): off for the class
LAB_OVERRIDES = {"@jupyterlab/apputils-extension:notification": {"fetchNews": "false", "checkForUpdates": False}}


def unix_name(student: str) -> str:
    """The Unix user a student's server and kernels run as."""
    return UNIX_PREFIX + student


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _run(command: list, what: str, cwd: Path | None = None) -> None:
    """Run an installer quietly; on failure stop with the end of what it said."""
    print(f"hub: installing {what} ...", flush=True)
    run = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
    if run.returncode:
        raise SystemExit(f"hub: installing {what} failed (exit {run.returncode}):\n{(run.stdout + run.stderr)[-3000:]}")


def _install_once(folder: Path, inputs: list[Path], install, ready=lambda: True) -> None:
    """Fill ``folder`` with ``install()`` unless its stamp says it was filled from these very ``inputs``.

    The stamp is the SHA-256 of the inputs' bytes; ``ready()`` adds a check of what was installed.  Under an
    exclusive lock (``.<name>.lock`` beside it): two processes that need it at once (two hubs, two test
    workers) install it once, the second waits and finds it stamped."""
    import fcntl

    stamp = folder / ".installed"
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in inputs)).hexdigest()
    folder.parent.mkdir(parents=True, exist_ok=True)
    with open(folder.parent / f".{folder.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if stamp.is_file() and stamp.read_text() == digest and ready():
            return
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        install()
        stamp.write_text(digest)


def ensure_venv(folder: Path, edition: Path) -> Path:
    """The single-user servers' environment, ``folder/venv``: what students run, JupyterHub and nbgitpuller."""
    venv = folder / "venv"
    inputs = [edition / "requirements.txt", ROOT / "requirements-hub.txt", ROOT / "constraints.txt"]
    missing = [str(p) for p in inputs if not p.is_file()]
    if missing:
        raise SystemExit(f"hub: expected {', '.join(missing)} (is {edition} a student edition? run make student)")

    def install() -> None:
        _run([sys.executable, "-m", "venv", str(venv)], f"a virtual environment in {venv}")
        pip = [str(venv / "bin" / "python"), "-m", "pip", "--disable-pip-version-check", "install", "--quiet"]
        _run([*pip, "-r", str(inputs[0]), "-r", str(inputs[1]), "-c", str(inputs[2])],
             "the students' packages, JupyterHub and nbgitpuller (pinned by constraints.txt)")
        settings = venv / "share" / "jupyter" / "lab" / "settings"
        settings.mkdir(parents=True, exist_ok=True)
        (settings / "overrides.json").write_text(json.dumps(LAB_OVERRIDES, indent=2) + "\n")

    _install_once(venv, inputs, install)
    return venv


def ensure_proxy(folder: Path) -> Path:
    """configurable-http-proxy from npm (``npm ci`` of ``tools/hub/package-lock.json``) in ``folder/proxy``."""
    proxy = folder / "proxy"
    inputs = [HUB_FILES / "package.json", HUB_FILES / "package-lock.json"]
    command = proxy / "node_modules" / ".bin" / "configurable-http-proxy"

    def install() -> None:
        if shutil.which("npm") is None:
            raise SystemExit("hub: JupyterHub's proxy (configurable-http-proxy) comes from npm, and npm is not "
                             "installed (Debian: apt-get install nodejs npm)")
        for p in inputs:
            shutil.copy2(p, proxy / p.name)
        _run(["npm", "ci", "--no-audit", "--no-fund"], "configurable-http-proxy (npm ci)", cwd=proxy)

    _install_once(proxy, inputs, install, ready=command.exists)
    return command


def pull_link(base: str, repo: Path, notebook: str = FIRST_NOTEBOOK, branch: str = "main") -> str:
    """The nbgitpuller link a student clicks: their own copy of ``repo`` in ``~/hma-hw2``, ``notebook`` open.

    A second click pulls the instructor's fixes into the same copy and keeps the student's changes
    (nbgitpuller merges; see the README)."""
    query = urllib.parse.urlencode({"repo": repo.resolve().as_uri(), "branch": branch, "targetPath": TARGET,
                                    "urlpath": f"lab/tree/{TARGET}/notebooks/{notebook}"})
    return f"{base}/hub/user-redirect/git-pull?{query}"


@dataclass
class Hub:
    """A running hub: its address, its folder (``home/<student>``: each student's files), its password, its
    process and the students' environment (``venv``: their servers and kernels run from it)."""

    url: str
    folder: Path
    password: str
    process: subprocess.Popen
    venv: Path

    def home(self, student: str) -> Path:
        return self.folder / "home" / student


def _wait_healthy(url: str, process: subprocess.Popen, log: Path, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"JupyterHub stopped (exit {process.returncode}); its log, {log}:\n"
                               + log.read_text(errors="replace")[-3000:])
        try:
            with urllib.request.urlopen(f"{url}/hub/health", timeout=2) as reply:
                if reply.status == 200:
                    return
        except OSError:
            pass
        time.sleep(0.3)
    raise RuntimeError(f"JupyterHub did not answer {url}/hub/health within {timeout:.0f} s; its log: {log}")


def processes_with(variable: str, value: str, prefix: bool = False) -> list[int]:
    """The pids whose environment sets ``variable`` to ``value`` (or to a value starting with it), from /proc."""
    wanted = f"{variable}={value}".encode()
    found = []
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            environ = (proc / "environ").read_bytes().split(b"\0")
        except OSError:  # gone, or not ours
            continue
        if any(entry.startswith(wanted) if prefix else entry == wanted for entry in environ):
            found.append(int(proc.name))
    return found


def students_processes(folder: Path) -> list[int]:
    """The pids of the processes (servers, kernels) whose home is one of this hub's students' homes."""
    return processes_with("HOME", f"{folder.resolve() / 'home'}{os.sep}", prefix=True)


def _stop_students(folder: Path, grace: float = 10) -> None:
    """End what the hub left of its students' servers and kernels (a server stuck in shutdown, a killed hub)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        pids = students_processes(folder)
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, sig)
        deadline = time.monotonic() + grace
        while pids and time.monotonic() < deadline:
            time.sleep(0.2)
            pids = students_processes(folder)
        if not pids:
            return


@contextlib.contextmanager
def running_hub(folder: Path, edition: Path, port: int | None = None, password: str | None = None,
                install: Path | None = None, timeout: float = 90, extra_env: dict | None = None):
    """Start the class's hub; yield a :class:`Hub`; stop it and every student's server.

    ``folder`` holds the hub's database and the students' homes; ``install`` (default ``folder``) the
    environment and the proxy, installed there first when missing or out of date."""
    if os.geteuid() != 0:
        raise SystemExit("hub: each student's server runs as a Unix user of their own, which only root can "
                         "make and start: run it as root (sudo make hub), or use The Littlest JupyterHub (README)")
    if port:  # before installing anything: a hub already there would answer this one's health check
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                raise SystemExit(f"hub: port {port} is in use (another hub? stop it, or choose another port)")
    folder = folder.resolve()
    folder.mkdir(parents=True, exist_ok=True)
    os.chmod(folder, 0o700)  # the hub's database, cookie secret and log, and the homes: no student reads them
    install = (install or folder).resolve()
    venv, proxy = ensure_venv(install, edition), ensure_proxy(install)
    port = port or _free_port()
    password = password or secrets.token_urlsafe(12)
    env = {**os.environ, "HMA_HUB_ROOT": str(folder), "HMA_HUB_VENV": str(venv), "HMA_HUB_PROXY": str(proxy),
           "HMA_HUB_EDITION": str(edition.resolve()),
           "HMA_HUB_PORT": str(port), "HMA_HUB_API_PORT": str(_free_port()),
           "HMA_HUB_PROXY_API_PORT": str(_free_port()), "HMA_HUB_PASSWORD": password,
           "PATH": f"{venv / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}", **(extra_env or {})}
    env.pop("PYTHONPATH", None)  # the students' servers see their own lib/, never this checkout's
    log = folder / "jupyterhub.log"
    with os.fdopen(os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600), "wb") as out:
        process = subprocess.Popen([str(venv / "bin" / "jupyterhub"), "-f", str(HUB_FILES / "jupyterhub_config.py")],
                                   cwd=folder, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
                                   umask=0o077)
    url = f"http://127.0.0.1:{port}"
    try:
        _wait_healthy(url, process, log, timeout)
        yield Hub(url, folder, password, process, venv)
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)  # the hub stops the students' servers (cleanup_servers), then itself
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        _stop_students(folder)  # the servers run in sessions of their own: nothing of the class outlives it


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--port", type=int, default=8000)
    parser.add_argument("--edition", type=Path, default=ROOT / "build" / "student",
                        help="the student edition's git repository (make student)")
    parser.add_argument("--folder", type=Path, default=ROOT / "build" / "hub",
                        help="the hub's database, environment, proxy and the students' homes")
    parser.add_argument("--password", help="the class password (default: a new random one, printed)")
    args = parser.parse_args()
    if not (args.edition / ".git").is_dir():
        raise SystemExit(f"hub: {args.edition} is not a git repository: run make student first")
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # kill (or a timeout) stops the hub and servers too
    with running_hub(args.folder, args.edition, args.port, args.password) as hub:
        print(f"JupyterHub: {hub.url}/hub/login (any student name, password {hub.password})")
        print(f"the students' link (nbgitpuller): {pull_link(hub.url, args.edition)}")
        print(f"their homes: {hub.folder / 'home'}/<name>; Ctrl+C stops the hub and every student's server")
        with contextlib.suppress(KeyboardInterrupt):
            hub.process.wait()


if __name__ == "__main__":
    main()
