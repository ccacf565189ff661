"""Runs one notebook and its kernel inside a submission's sandbox (``tools/sandbox.py``), for the grader.

``python sandbox_notebook.py NOTEBOOK BOX LIMIT``: copies the (read-only)
``NOTEBOOK`` into the sandbox's writable ``work/notebooks/``, executes it there
top to bottom in a fresh kernel that imports ``BOX/lib`` (the student's), within
``LIMIT`` seconds (:func:`lib.given.submission.run_notebook`), and writes one JSON line
``{"status": {...}, "notebook": "<executed .ipynb>"}`` on a private copy of its
standard output.  The kernel is this process's child: it inherits /dev/null as
its standard output, never the reply channel, and it ends with the sandbox.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path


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
    try:
        nb, status = run_notebook(local, Path(box), limit)
    except Exception as exc:  # noqa: BLE001 - an unreadable notebook is reported, never fatal
        nb, status = None, {"ran": False, "errors": [], "timed_out": False, "failure": f"{type(exc).__name__}: {exc}"}
    text = nbformat.writes(nb) if nb is not None else nbformat.writes(nbformat.v4.new_notebook())
    channel.write(json.dumps({"status": status, "notebook": text}) + "\n")
    channel.flush()


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit("usage: python sandbox_notebook.py NOTEBOOK BOX LIMIT (started by grade.py)")
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
