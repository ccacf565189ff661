"""Memory of a class on JupyterHub: per student's server, per kernel and notebook, and what 150 students need.

Usage: ``python bench/bench_hub.py [--students 3]`` (``make bench``). Builds the student
edition into a temporary folder with the solution's three files in it (a student who
has done the homework), starts the class's hub (``tools/hub.py``; its environment and
proxy in ``build/hub/``), starts ``--students`` servers through the hub's REST API and
reads their resident memory (RSS, from /proc) once JupyterLab's server is up and idle.
Then each notebook 01-06 runs top to bottom in a kernel of the hub's environment, in
the edition's ``notebooks/`` folder, and the kernel's peak RSS (``VmHWM``) is read just
before it ends. A script, not a test: it prints figures, which depend on this machine.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import hub  # noqa: E402 - tools/ is not a package

SOLUTION_FILES = ("lib/rotations.py", "lib/segments.py", "lib/joints.py")
CLASS = 150


def status_kib(pid: int, field: str) -> int:
    """A ``VmRSS``/``VmHWM`` line of /proc/PID/status, in KiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise ValueError(f"/proc/{pid}/status has no {field}")


def servers_of(student: str) -> list[int]:
    """The pids of this student's single-user server (its environment's JUPYTERHUB_USER)."""
    return hub.processes_with("JUPYTERHUB_USER", student)


def api(h: hub.Hub, token: str, method: str, path: str) -> dict:
    request = urllib.request.Request(f"{h.url}/hub/api{path}", method=method,
                                     headers={"Authorization": f"token {token}"})
    with urllib.request.urlopen(request, timeout=30) as reply:
        body = reply.read()
    return json.loads(body) if body else {}


def start_servers(h: hub.Hub, token: str, students: list[str]) -> None:
    for student in students:
        api(h, token, "POST", f"/users/{student}")
        api(h, token, "POST", f"/users/{student}/server")
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        if all(api(h, token, "GET", f"/users/{s}")["servers"].get("", {}).get("ready") for s in students):
            time.sleep(3)  # the server has finished loading its extensions
            return
        time.sleep(1)
    raise RuntimeError("the students' servers did not become ready within 180 s")


def kernel_peak(notebook: Path) -> tuple[float, float]:
    """(seconds, peak RSS in MiB) of a kernel running ``notebook`` (run inside the hub's environment)."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(notebook, as_version=4)
    client = NotebookClient(nb, timeout=600, resources={"metadata": {"path": str(notebook.parent)}})
    start = time.perf_counter()
    with client.setup_kernel():  # the kernel stays up until the peak is read
        for index, cell in enumerate(nb.cells):
            client.execute_cell(cell, index)
        peak = status_kib(client.km.provisioner.process.pid, "VmHWM") / 1024
    return time.perf_counter() - start, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=3)
    parser.add_argument("--kernel", type=Path, help=argparse.SUPPRESS)  # one notebook, in the hub's environment
    args = parser.parse_args()
    if args.kernel:
        print(json.dumps(kernel_peak(args.kernel)))
        return
    tmp = Path(tempfile.mkdtemp(prefix="bench-hub-"))
    try:
        edition = tmp / "edition"
        subprocess.run([sys.executable, "tools/make_student.py", "--out", str(edition)], cwd=ROOT, check=True,
                       capture_output=True)
        for name in SOLUTION_FILES:
            shutil.copy2(ROOT / name, edition / name)
        token = secrets.token_hex(16)
        students = [f"student{i + 1}" for i in range(args.students)]
        with hub.running_hub(tmp / "hub", edition, install=ROOT / "build" / "hub",
                             extra_env={"HMA_HUB_SERVICE_TOKEN": token}) as h:
            start_servers(h, token, students)
            server = [sum(status_kib(p, "VmRSS") for p in servers_of(s)) / 1024 for s in students]
            hub_mib = status_kib(h.process.pid, "VmRSS") / 1024
            kernels = {}
            for notebook in sorted((edition / "notebooks").glob("0*.ipynb")):
                run = subprocess.run([str(h.venv / "bin" / "python"), __file__, "--kernel", str(notebook)],
                                     capture_output=True, text=True, check=True, env={
                                         k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
                kernels[notebook.stem] = json.loads(run.stdout.strip().splitlines()[-1])
        print(f"JupyterHub itself: {hub_mib:.0f} MiB RSS (with configurable-http-proxy beside it)")
        print(f"a student's JupyterLab server, idle: {min(server):.0f}-{max(server):.0f} MiB RSS "
              f"({len(students)} servers)")
        for name, (seconds, peak) in kernels.items():
            print(f"kernel running {name} top to bottom: {seconds:5.1f} s, peak {peak:4.0f} MiB RSS")
        worst = max(peak for _, peak in kernels.values())
        per_student = max(server) + worst
        print(f"per active student (server + the largest kernel): {per_student:.0f} MiB; "
              f"{CLASS} students all at once: {CLASS * per_student / 1024:.1f} GiB; "
              f"a third of them at once: {CLASS / 3 * per_student / 1024:.1f} GiB")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
