"""Execute notebooks reproducibly: no timestamps, no widget state, no kernel noise.

Shared by ``execute_notebooks.py`` (store outputs in the repository) and
``render_book.py`` (the HTML book).
"""

from __future__ import annotations

from pathlib import Path

import nbformat
from nbclient import NotebookClient

KERNEL = "python3"
TIMEOUT = 600  # seconds per cell


def clean(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Drop what changes from run to run without being content."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("collapsed", None)
        cell.metadata.pop("scrolled", None)
    return nb


def execute(nb: nbformat.NotebookNode, cwd: Path, allow_errors: bool = False) -> nbformat.NotebookNode:
    """Run every cell of ``nb`` with the working directory ``cwd``; return the cleaned notebook.

    ``allow_errors``: keep going past failing cells (their error is stored as their output).
    """
    clean(nb)
    client = NotebookClient(
        nb,
        kernel_name=KERNEL,
        timeout=TIMEOUT,
        record_timing=False,
        allow_errors=allow_errors,
        resources={"metadata": {"path": str(cwd)}},
    )
    client.execute()
    return clean(nb)
