"""Runs one notebook and its kernel inside a submission's sandbox (``tools/sandbox.py``), for the grader.

``python sandbox_notebook.py NOTEBOOK BOX LIMIT``: copies the (read-only)
``NOTEBOOK`` into the sandbox's writable ``work/notebooks/``, executes it there
top to bottom in a fresh kernel that imports ``BOX/lib`` (the student's)
(:func:`lib.given.submission.run_notebook`), and writes one JSON line
``{"status": {...}, "notebook": "<executed .ipynb>"}`` on a private copy of its
standard output.  The kernel is this process's child: it inherits /dev/null as
its standard output, never the reply channel, and it ends with the sandbox.

``LIMIT`` is seconds of the box's own time (:mod:`boxtime`: the CPU of every
process in the box, or the wall time it did not spend waiting for a CPU), so a
notebook that a busy machine slows down is not cut off: a watchdog thread ends
the kernel when the box has used it (the cells run so far are kept, the status
says "timed out"); the wall clock only backs it up (:data:`boxtime.WALL_FACTOR`).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import threading
from pathlib import Path

import boxtime


def _watchdog(limit: float, fired: threading.Event, done: threading.Event) -> None:
    """End every other process of the box (the kernel and what it started) once the box has used ``limit``."""
    watch = boxtime.Stopwatch(boxtime.Meter.inside())
    while not done.wait(0.2):
        if watch.over(limit):
            fired.set()
            for entry in os.scandir("/proc"):
                if entry.name.isdigit() and int(entry.name) != os.getpid():
                    try:
                        os.kill(int(entry.name), signal.SIGKILL)
                    except OSError:
                        pass
            return


def main(notebook: str, box: str, limit: float) -> None:
    channel = os.fdopen(os.dup(1), "w", encoding="utf-8")
    devnull = os.open(os.devnull, os.O_RDWR)
    for fd in (1, 2):
        os.dup2(devnull, fd)
    sys.path.insert(0, box)
    import nbformat

    from lib.given.submission import run_notebook

    work = Path("notebooks")
    work.mkdir(exist_ok=True)
    local = work / Path(notebook).name
    shutil.copyfile(notebook, local)
    fired, done = threading.Event(), threading.Event()
    threading.Thread(target=_watchdog, args=(limit, fired, done), daemon=True).start()
    try:
        nb, status = run_notebook(local, Path(box), boxtime.WALL_FACTOR * limit)
    except Exception as exc:  # noqa: BLE001 - an unreadable notebook is reported, never fatal
        nb, status = None, {"ran": False, "errors": [], "timed_out": False, "failure": f"{type(exc).__name__}: {exc}"}
    done.set()
    if fired.is_set():  # the watchdog ended the kernel: the notebook ran out of its time
        status = {**status, "ran": False, "timed_out": True}
        status.pop("failure", None)
    text = nbformat.writes(nb) if nb is not None else nbformat.writes(nbformat.v4.new_notebook())
    channel.write(json.dumps({"status": status, "notebook": text}) + "\n")
    channel.flush()


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit("usage: python sandbox_notebook.py NOTEBOOK BOX LIMIT (started by grade.py)")
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
