"""A disk cache of the notebook runs that ``make student`` makes, keyed by everything a run reads.

``tools/make_student.py`` executes each student notebook twice (with the reference ``lib``, then with the
stubbed one). A rebuild of an unchanged workbook (the instructor fixing a sentence of one notebook, a test that
builds the edition again) ran all twelve again; with this cache a run whose inputs are unchanged is read back.
The key is a SHA-256 of

* this format's :data:`VERSION`, Python's version, the pins (``requirements.txt``, ``constraints.txt``) and
  ``lib/given/nbrun.py`` (how a notebook is executed);
* the notebook to run (its metadata and cells, outputs cleared by the caller, but not the cells' ids, which
  nothing run reads and a build draws anew);
* every file under ``lib/`` and ``data/`` and the top-level files of the folder whose ``lib`` the kernel imports
  and of the working directory's parent (the edition), and the working directory's ``lib`` (the notebooks' shim).

A run's outputs are what ``make student`` reads of it: its cells' errors (their names), its figures and its
sentences; a traceback's file names may be another build folder's (the key holds contents, not places), which
nothing reads.  An entry is one ``.ipynb``, written to a temporary name and renamed; a broken entry is run
again.  The cache lives in ``build/cache/notebooks`` (``HMA_NOTEBOOK_CACHE`` moves it; ``off`` turns it off):
instructor-side, never in the edition.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

import nbformat

from lib.given.nbrun import execute

ROOT = Path(__file__).resolve().parents[1]
VERSION = 1  # the entry's format


def folder() -> Path | None:
    """Where entries live, or None when the cache is off."""
    where = os.environ.get("HMA_NOTEBOOK_CACHE", "")
    if where == "off":
        return None
    return Path(where) if where else ROOT / "build" / "cache" / "notebooks"


def _files(root: Path) -> list[Path]:
    """What a kernel importing ``root/lib`` can read of ``root``: its lib, data and top-level files."""
    found = [p for p in root.iterdir() if p.is_file()]
    for sub in ("lib", "data"):
        if (root / sub).is_dir():
            found += [p for p in (root / sub).rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    return sorted(found)


def key(nb: nbformat.NotebookNode, workdir: Path, lib_root: Path) -> str:
    """The key of running ``nb`` in ``workdir`` with ``lib_root/lib`` importable (see the module's docstring)."""
    h = hashlib.sha256(f"{VERSION} {sys.version}".encode())
    for path in (ROOT / "requirements.txt", ROOT / "constraints.txt", ROOT / "lib" / "given" / "nbrun.py"):
        h.update(path.read_bytes() + b"\0")
    cells = [{k: v for k, v in cell.items() if k != "id"} for cell in nb.cells]  # ids are drawn anew each build
    h.update(json.dumps([nb.metadata, cells], sort_keys=True).encode() + b"\0")
    shim = sorted(p for p in (workdir / "lib").rglob("*") if p.is_file()) if (workdir / "lib").is_dir() else []
    for role, root, paths in (("lib", lib_root, _files(lib_root)), ("edition", workdir.parent, _files(workdir.parent)),
                              ("shim", workdir, shim)):
        h.update(f"{role} {len(paths)}\0".encode())
        for path in paths:
            h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def run(nb: nbformat.NotebookNode, workdir: Path, lib_root: Path) -> tuple[nbformat.NotebookNode, bool]:
    """``nb`` executed in ``workdir`` with ``PYTHONPATH=lib_root`` (errors kept as outputs), or its stored run.

    Returns the executed copy and whether it was read from the cache; ``nb`` itself is not changed.
    """
    where = folder()
    entry = None if where is None else where / f"{key(nb, workdir, lib_root)}.ipynb"
    if entry is not None and entry.is_file():
        try:
            return nbformat.reads(entry.read_text(encoding="utf-8"), as_version=4), True
        except (OSError, ValueError):  # a broken entry: run again, and write it anew
            pass
    ran = execute(nbformat.from_dict(nb), workdir, allow_errors=True, env={**os.environ, "PYTHONPATH": str(lib_root)})
    if entry is not None:
        entry.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", encoding="utf-8", dir=entry.parent, suffix=".tmp", delete=False) as f:
            f.write(nbformat.writes(ran))
        os.replace(f.name, entry)
    return ran, False
