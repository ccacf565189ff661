"""Execute notebooks reproducibly: no timestamps, no widget state, no kernel noise.

Used to store the workbook's outputs (``tools/execute_notebooks.py``), to build
the book and the student edition, by the student's ``make submit`` and by the
grader.  The kernel is a separate process: ``env`` sets its environment (e.g.
``PYTHONPATH`` to the folder whose ``lib`` it should import) and ``limit`` bounds
the whole notebook's run time.
"""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

KERNEL = "python3"
TIMEOUT = 600  # seconds per cell


def clean(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Drop what changes from run to run without being content; one output per run of a stream (the kernel
    splits what a cell prints into messages as its buffer fills, differently from run to run)."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("collapsed", None)
        cell.metadata.pop("scrolled", None)
        merged = []
        for out in cell.get("outputs", []):
            if (out.get("output_type") == "stream" and merged and merged[-1].get("output_type") == "stream"
                    and merged[-1].get("name") == out.get("name")):
                merged[-1]["text"] = "".join(merged[-1]["text"]) + "".join(out["text"])
            else:
                merged.append(out)
        if "outputs" in cell:
            cell.outputs = merged
    return nb


def execute(nb: nbformat.NotebookNode, cwd: Path, allow_errors: bool = False, env: dict | None = None,
            limit: float | None = None) -> nbformat.NotebookNode:
    """Run every cell of ``nb`` with the working directory ``cwd``; return the cleaned notebook.

    Parameters
    ----------
    nb : NotebookNode
        Executed in place.
    cwd : Path
        The kernel's working directory.
    allow_errors : bool
        Keep going past failing cells (their error is stored as their output).
    env : dict, optional
        The kernel's whole environment (default: this process's).
    limit : float, optional
        Seconds for the whole notebook; a cell still running then is stopped and
        ``nbclient.exceptions.CellTimeoutError`` raised (the kernel is shut down).
    """
    clean(nb)
    deadline = None if limit is None else time.monotonic() + limit
    client = NotebookClient(
        nb,
        kernel_name=KERNEL,
        timeout=TIMEOUT,
        timeout_func=None if deadline is None else lambda cell: max(1, int(deadline - time.monotonic())),
        record_timing=False,
        allow_errors=allow_errors,
        resources={"metadata": {"path": str(cwd)}},
    )
    # the kernel's own stderr is noise here (its TCP warning, a ZMQ traceback when a timed-out kernel is
    # killed): what a cell prints reaches the notebook through the kernel's messages, not this stream
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    client.execute(**quiet, **({} if env is None else {"env": env}))
    return clean(nb)
