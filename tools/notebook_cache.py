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
from pathlib import Path

import nbformat

import disk_cache
from lib.given.nbrun import execute

ROOT = Path(__file__).resolve().parents[1]
VERSION = 1  # the entry's format


def folder() -> Path | None:
    """Where entries live, or None when the cache is off."""
    return disk_cache.folder("HMA_NOTEBOOK_CACHE", "notebooks")


def _versions(h, *more: Path) -> None:
    """Add what every run depends on: the pins, how a notebook is executed, and ``more`` files."""
    for path in (ROOT / "requirements.txt", ROOT / "constraints.txt", ROOT / "lib" / "given" / "nbrun.py", *more):
        h.update(path.read_bytes() + b"\0")


def _feed(h, role: str, root: Path, paths: list[Path]) -> None:
    """Add ``paths`` (under ``root``), each by its name there and its bytes."""
    h.update(f"{role} {len(paths)}\0".encode())
    for path in paths:
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")


def _tree(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts) if root.is_dir() else []


def _files(root: Path) -> list[Path]:
    """What a kernel importing ``root/lib`` can read of ``root``: its lib, data and top-level files."""
    return sorted([p for p in root.iterdir() if p.is_file()] + _tree(root / "lib") + _tree(root / "data"))


def key(nb: nbformat.NotebookNode, workdir: Path, lib_root: Path) -> str:
    """The key of running ``nb`` in ``workdir`` with ``lib_root/lib`` importable (see the module's docstring)."""
    h = hashlib.sha256(f"{VERSION} {sys.version}".encode())
    _versions(h)
    cells = [{k: v for k, v in cell.items() if k != "id"} for cell in nb.cells]  # ids are drawn anew each build
    h.update(json.dumps([nb.metadata, cells], sort_keys=True).encode() + b"\0")
    _feed(h, "lib", lib_root, _files(lib_root))
    _feed(h, "edition", workdir.parent, _files(workdir.parent))
    _feed(h, "shim", workdir, _tree(workdir / "lib"))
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
        disk_cache.write_atomically(entry, lambda fh: fh.write(nbformat.writes(ran).encode("utf-8")))
    return ran, False


def graded_inputs(reads: dict, settings: str):
    """What a submission's graded notebooks all read (a hash to extend with the notebooks: :func:`graded_keys`):
    every file or folder in ``reads`` (name -> path: what its box mounts), ``settings`` (the limits, the sandbox's
    mode), how the box is made (``tools/sandbox.py``: what it mounts, its limits) and the versions of :func:`key`."""
    h = hashlib.sha256(f"{VERSION} graded {sys.version} {settings}".encode())
    _versions(h, ROOT / "tools" / "sandbox.py")
    for name in sorted(reads):
        root = Path(reads[name])
        if root.is_dir():
            _feed(h, name, root, _tree(root))
        else:
            _feed(h, name, root.parent, [root])
    return h


def graded_keys(inputs, notebooks: list[Path], limit: float) -> list[str]:
    """The keys of the graded runs of ``notebooks``, run in turn in one kernel, each within ``limit`` seconds,
    given their submission's :func:`graded_inputs`: each key covers its notebook and those run before it."""
    h, keys = inputs.copy(), []
    h.update(f"{limit!r}\0".encode())
    for notebook in notebooks:
        h.update(notebook.read_bytes() + b"\0")
        keys.append(h.copy().hexdigest())
    return keys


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
    text = json.dumps({"notebook": nbformat.writes(nb), "status": status})
    disk_cache.write_atomically(where / "graded" / f"{key_}.json", lambda fh: fh.write(text.encode("utf-8")))
