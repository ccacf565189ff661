"""Runs a submission's notebooks and their kernel inside its sandbox (``tools/sandbox.py``), for the grader.

``python sandbox_notebook.py BOX LIMIT NOTEBOOK [NOTEBOOK ...]``: copies the
(read-only) notebooks into the sandbox's writable ``work/notebooks/``, executes
them there in turn, top to bottom, in one kernel that imports ``BOX/lib`` (the
student's), each as if in a fresh kernel
(:func:`lib.given.submission.run_notebooks`: as ``make submit`` runs them, but
the figures outside the ✏️ cells drawn and not kept: nobody reads them), and
writes one JSON line ``{"status": {...}, "notebook": "<executed .ipynb>"}`` per
notebook, in their order, on a private copy of its standard output, each as soon
as that notebook ends.  The kernel is this process's child: it inherits
/dev/null as its standard output, never the reply channel, and it ends with the
sandbox.

``LIMIT`` is seconds of the box's own time per notebook (:mod:`boxtime`: the
CPU of every process in the box, or the wall time it did not spend waiting for a
CPU), so a notebook that a busy machine slows down is not cut off: a watchdog
thread ends the kernel when the box has used it on one notebook (the cells run
so far are kept, the status says "timed out", and the next notebook gets a new
kernel); the wall clock only backs it up (:data:`boxtime.WALL_FACTOR`).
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


class Watchdog(threading.Thread):
    """Ends every other process of the box (the kernel and what it started) once the box has used ``limit``
    since the notebook now running began (:meth:`start_notebook`)."""

    def __init__(self, limit: float):
        super().__init__(daemon=True)
        self.limit, self.meter = limit, boxtime.Meter.inside()
        self.lock, self.watch, self.fired, self.done = threading.Lock(), None, False, threading.Event()

    def start_notebook(self) -> None:
        with self.lock:
            self.watch, self.fired = boxtime.Stopwatch(self.meter), False

    def end_notebook(self) -> bool:
        """Stop watching; True when the watchdog ended the kernel of this notebook."""
        with self.lock:
            self.watch, fired = None, self.fired
        return fired

    def run(self) -> None:
        while not self.done.wait(0.2):
            with self.lock:
                if self.watch is None or not self.watch.over(self.limit):
                    continue
                self.watch, self.fired = None, True
            for entry in os.scandir("/proc"):
                if entry.name.isdigit() and int(entry.name) != os.getpid():
                    try:
                        os.kill(int(entry.name), signal.SIGKILL)
                    except OSError:
                        pass


def main(box: str, limit: float, notebooks: list[str]) -> None:
    channel = os.fdopen(os.dup(1), "w", encoding="utf-8")
    devnull = os.open(os.devnull, os.O_RDWR)
    for fd in (1, 2):
        os.dup2(devnull, fd)
    sys.path.insert(0, box)
    import nbformat

    from lib.given.submission import run_notebooks

    work = Path("notebooks")
    work.mkdir(exist_ok=True)
    local = []
    for notebook in notebooks:
        local.append(work / Path(notebook).name)
        shutil.copyfile(notebook, local[-1])
    watchdog = Watchdog(limit)
    watchdog.start()

    def reply(nb, status) -> None:
        text = nbformat.writes(nb) if nb is not None else nbformat.writes(nbformat.v4.new_notebook())
        channel.write(json.dumps({"status": status, "notebook": text}) + "\n")
        channel.flush()

    readable, unreadable = [], {}
    for k, path in enumerate(local):
        try:
            nbformat.read(path, as_version=4)
            readable.append(k)
        except Exception as exc:  # noqa: BLE001 - whatever the file holds: reported in its place, never fatal
            unreadable[k] = {"ran": False, "errors": [], "timed_out": False, "failure": f"{type(exc).__name__}: {exc}"}
    replied = 0

    def reply_unreadable() -> None:
        nonlocal replied
        while replied in unreadable:
            reply(None, unreadable[replied])
            replied += 1

    try:
        reply_unreadable()
        watchdog.start_notebook()
        for _, nb, status in run_notebooks([local[k] for k in readable], Path(box), boxtime.WALL_FACTOR * limit,
                                              draft=True):
            if watchdog.end_notebook():  # the watchdog ended the kernel: the notebook ran out of its time
                status = {**status, "ran": False, "timed_out": True}
                status.pop("failure", None)
            reply(nb, status)
            replied += 1
            reply_unreadable()
            watchdog.start_notebook()
    except Exception as exc:  # noqa: BLE001 - a kernel that would not start: reported for what is left
        failure = {"ran": False, "errors": [], "timed_out": watchdog.end_notebook(),
                   "failure": f"{type(exc).__name__}: {exc}"}
        while replied < len(local):
            reply(None, unreadable.get(replied, failure))
            replied += 1
    watchdog.done.set()


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit("usage: python sandbox_notebook.py BOX LIMIT NOTEBOOK [NOTEBOOK ...] (started by grade.py)")
    main(sys.argv[1], float(sys.argv[2]), sys.argv[3:])
