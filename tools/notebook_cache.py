"""Disk caches of notebook runs, keyed by everything a run reads: ``make student``'s and the grader's.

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

The grader's (:func:`graded`, :func:`keep_graded`): a submitted notebook run in its sandbox, keyed by the
notebook's bytes, every file of the ``lib`` its box reads (the student's files and the given code), the data,
``course.toml``, the sandbox (``tools/sandbox.py``, the runner, the limits), the time limit, and the versions
above.  A regrade (a roster
fixed, marks merged, a late policy changed) or a second zip with the same notebook and the same files reads the
run back instead of executing it again; a notebook that hit a limit or whose sandbox failed is never kept (a
regrade runs it again).  Same inputs, same run: no submission's entry can be another's unless every byte the run
reads is the same.  In ``graded/`` under the same folder, which no sandbox sees.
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


def _feed_tree(h, role: str, root: Path) -> None:
    paths = sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts) if root.is_dir() \
        else [root]
    h.update(f"{role} {len(paths)}\0".encode())
    for path in paths:
        h.update(str(path.relative_to(root if root.is_dir() else root.parent)).encode() + b"\0" + path.read_bytes()
                 + b"\0")


def graded_key(notebook: Path, reads: dict, settings: str) -> str:
    """The key of a graded notebook's run: its bytes, every file or folder in ``reads`` (name -> path: what its
    box mounts), ``settings`` (the limits, the sandbox's mode) and the versions of :func:`key`."""
    h = hashlib.sha256(f"{VERSION} graded {sys.version} {settings}".encode())
    # how the box is made (what it mounts, its limits) is tools/sandbox.py's: part of every run
    for path in (ROOT / "requirements.txt", ROOT / "constraints.txt", ROOT / "lib" / "given" / "nbrun.py",
                 ROOT / "tools" / "sandbox.py"):
        h.update(path.read_bytes() + b"\0")
    h.update(notebook.read_bytes() + b"\0")
    for name in sorted(reads):
        _feed_tree(h, name, Path(reads[name]))
    return h.hexdigest()


def graded(key_: str):
    """``(notebook, status)`` of a kept run, or None (none kept, the cache off, or an unreadable entry)."""
    where = folder()
    entry = None if where is None else where / "graded" / f"{key_}.json"
    if entry is None or not entry.is_file():
        return None
    try:
        data = json.loads(entry.read_text(encoding="utf-8"))
        return nbformat.reads(data["notebook"], as_version=4), dict(data["status"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def keep_graded(key_: str, nb: nbformat.NotebookNode, status: dict) -> None:
    """Keep a run that ended by itself (no limit reached, no sandbox failure); others are not kept."""
    where = folder()
    if where is None or status.get("timed_out") or status.get("failure"):
        return
    entry = where / "graded" / f"{key_}.json"
    entry.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile("w", encoding="utf-8", dir=entry.parent, suffix=".tmp", delete=False) as f:
        json.dump({"notebook": nbformat.writes(nb), "status": status}, f)
    os.replace(f.name, entry)
