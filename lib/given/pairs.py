"""Each notebook and its py:percent twin hold the same cells: what was typed in either file is never lost.

A student may type in either file of a pair: the ``.ipynb`` in JupyterLab, the
``.py`` in an editor.  ``make submit`` packs the ``.ipynb``.  :func:`sync` (run
first by ``make submit``, ``make check`` and ``make lab``) compares the cells of
each pair in ``notebooks/`` (their type, text and tags).  Where they differ,
the *newer* file's cells are written into the other one -- the ``.ipynb`` keeps
the outputs of the cells that did not change (jupytext's ``combine``) -- and
the other file, as it was, is kept in ``build/sync-backup/<time>/``.  So
whichever file the answer was typed in, it reaches the zip, and the file it
replaced can still be opened.  Every change is said in one zh-TW line naming
the newer file.

Which file is "newer" is decided by what changed, not only by the clock: the
cells both files last agreed on are kept in ``build/sync-state/<name>.json``.
When one file still holds them, the other is the one that changed.  When both
changed (an answer typed in the ``.py`` in an editor, another in the
``.ipynb`` in a notebook editor that does not pair them), the cells each
changed are merged into both files, as long as no cell was changed in both
(and no cell was added, removed or moved); otherwise nothing is written and
:class:`PairError` names both files and the cells changed in both, so neither
answer is lost.  Only when no agreed state is known (a pair never synced) does
the clock decide.

Without jupytext (``make check`` before the first ``make lab``: the small
environment), the pairs cannot be compared; a ``.py`` newer than its
``.ipynb`` is then named, and left alone.

From a terminal: ``python -m lib.given.pairs`` (in the workbook's folder).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from lib.given.messages import say

FOLDER = "notebooks"
BACKUP = Path("build") / "sync-backup"
#: the cells each pair last agreed on (:func:`sync_pair`)
STATE = Path("build") / "sync-state"
#: seconds by which a ``.py`` must be newer than its ``.ipynb`` to be named when the cells cannot be compared
#: (JupyterLab writes the two files of a pair one after the other)
MARGIN = 2.0


@dataclass(frozen=True)
class Change:
    """One pair brought in line: ``source`` (the newer file) was written into ``target``; ``backup`` holds
    ``target`` as it was (None: ``target`` did not exist)."""

    source: Path
    target: Path
    backup: Path | None
    merged: bool = False  # both files had changed (different cells): each one's changes went into both

    def line(self, root: Path) -> str:
        src, dst = self.source.relative_to(root).as_posix(), self.target.relative_to(root).as_posix()
        if self.merged:
            return say("pairs.merged", py=src, ipynb=dst, backup=self.backup.parent.relative_to(root).as_posix())
        kept = (say("pairs.kept", name=self.target.name, backup=self.backup.relative_to(root).as_posix())
                if self.backup else say("pairs.was_missing", name=self.target.name))
        return say("pairs.synced", source=src, target=dst, source_name=self.source.name, target_name=self.target.name,
                   kept=kept)


class PairError(ValueError):
    """A file of a pair that cannot be read (the message, in the edition's language, names it and says what to do)."""


def pairs(root: Path) -> list[tuple[Path, Path]]:
    """``(notebook.ipynb, notebook.py)`` of every notebook in ``root/notebooks`` (either file may be missing)."""
    folder = Path(root) / FOLDER
    stems = sorted({p.stem for p in folder.glob("*.ipynb")} | {p.stem for p in folder.glob("*.py")})
    return [(folder / f"{s}.ipynb", folder / f"{s}.py") for s in stems]


def cells(nb) -> list[tuple]:
    """What a pair must agree on: each cell's type, text (trailing blanks aside) and tags."""
    return [(c.cell_type, c.source.rstrip(), tuple(c.metadata.get("tags", []))) for c in nb.cells]


def _read(path: Path, reader):
    try:
        return reader(path)
    except Exception as exc:  # noqa: BLE001 - a file the student broke: say which, and stop
        other = path.with_suffix(".py" if path.suffix == ".ipynb" else ".ipynb").name
        raise PairError(say("pairs.unreadable", name=path.name, kind=type(exc).__name__, error=str(exc)[:200],
                            other=other)) from None


def _backup(root: Path, path: Path, stamp: str) -> Path | None:
    if not path.exists():
        return None
    kept = root / BACKUP / stamp / path.name
    kept.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(path, kept)
    return kept


def _state(root: Path, ipynb: Path) -> Path:
    return root / STATE / f"{ipynb.stem}.json"


def agreed(root: Path, ipynb: Path) -> list[tuple] | None:
    """The cells the pair of ``ipynb`` last agreed on, or None (never synced, or the record is unreadable)."""
    try:
        data = json.loads(_state(root, ipynb).read_text(encoding="utf-8"))
        return [(kind, source, tuple(tags)) for kind, source, tags in data["cells"]]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _agree(root: Path, ipynb: Path, now: list[tuple]) -> None:
    """Record ``now`` as the cells the pair of ``ipynb`` agrees on (written whole, then renamed)."""
    if agreed(root, ipynb) == now:
        return
    path = _state(root, ipynb)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_suffix(".part")
    part.write_text(json.dumps({"cells": [list(c) for c in now]}, ensure_ascii=False), encoding="utf-8")
    os.replace(part, path)


def _merge(base: list[tuple], text, book) -> tuple[list[int], list[int]] | None:
    """The cells only the ``.py`` changed and the cells changed in both, when ``base``, ``text`` and ``book`` have
    the same cells in the same order (their kinds); None when a cell was added, removed or moved."""
    mine, theirs = cells(text), cells(book)
    if not (len(base) == len(mine) == len(theirs)) or any(b[0] != m[0] or b[0] != t[0]
                                                         for b, m, t in zip(base, mine, theirs)):
        return None
    from_py = [k for k, (b, m, t) in enumerate(zip(base, mine, theirs)) if m != b and t == b]
    both = [k for k, (b, m, t) in enumerate(zip(base, mine, theirs)) if m != b and t != b and m != t]
    return from_py, both


def sync_pair(root: Path, ipynb: Path, py: Path, stamp: str | None = None) -> Change | None:
    """Bring one pair in line (see the module docstring); the change made, or None when they agree.

    Raises
    ------
    PairError
        A file cannot be read, or both files changed the same cell (or added, removed or moved cells) since
        they last agreed: nothing is written.
    """
    import jupytext
    import nbformat
    from jupytext.combine import combine_inputs_with_outputs
    from jupytext.config import load_jupytext_config

    stamp = stamp or time.strftime("%Y%m%d-%H%M%S")
    if not py.exists() and not ipynb.exists():
        return None
    text = _read(py, jupytext.read) if py.exists() else None
    book = _read(ipynb, lambda p: nbformat.read(p, as_version=4)) if ipynb.exists() else None
    if text is not None and book is not None and cells(text) == cells(book):
        _agree(root, ipynb, cells(book))
        return None
    base = agreed(root, ipynb) if text is not None and book is not None else None
    if base is not None and cells(text) != base and cells(book) != base:  # both changed since they agreed
        merged = _merge(base, text, book)
        if merged is None or merged[1]:
            from lib.given.submission import where

            raise PairError(say("pairs.both_changed", py=py.name, ipynb=ipynb.name,
                                cells=where(book, merged[1]) if merged else say("pairs.cells_moved")))
        for k in merged[0]:  # what only the .py changed, into the notebook (its outputs kept)
            book.cells[k].source = text.cells[k].source
            book.cells[k].metadata["tags"] = list(text.cells[k].metadata.get("tags", []))
            if not book.cells[k].metadata["tags"]:
                del book.cells[k].metadata["tags"]
        kept = _backup(root, ipynb, stamp)
        _backup(root, py, stamp)
        nbformat.write(book, ipynb)
        jupytext.write(book, py, fmt="py:percent", config=load_jupytext_config(str(ipynb.parent)))
        _agree(root, ipynb, cells(book))
        return Change(py, ipynb, kept, merged=True)
    if base is not None:  # the file that still holds what they agreed on is the one that did not change
        py_newer = cells(book) == base
    else:
        py_newer = book is None or (text is not None and py.stat().st_mtime_ns >= ipynb.stat().st_mtime_ns)
    if py_newer:
        backup = _backup(root, ipynb, stamp)
        merged = combine_inputs_with_outputs(text, book, fmt="py:percent") if book is not None else text
        merged.metadata.pop("jupytext", None)
        for cell in merged.cells:  # jupytext's layout of the .py, not the notebook's
            cell.metadata.pop("lines_to_next_cell", None)
        nbformat.write(merged, ipynb)
        os.utime(py)  # the text file stays the newer one, as JupyterLab's pairing expects
        _agree(root, ipynb, cells(merged))
        return Change(py, ipynb, backup)
    backup = _backup(root, py, stamp)
    jupytext.write(book, py, fmt="py:percent", config=load_jupytext_config(str(ipynb.parent)))
    _agree(root, ipynb, cells(book))
    return Change(ipynb, py, backup)


def sync(root: Path | str = ".", log=print) -> list[Change]:
    """Bring every pair of ``root/notebooks`` in line; say each change in one line (``log``).

    Raises
    ------
    PairError
        A file of a pair cannot be read (nothing of that pair is changed).
    """
    root = Path(root).resolve()
    try:
        import jupytext  # noqa: F401 - the full environment (make lab, make submit) has it
    except ImportError:
        for ipynb, py in pairs(root):
            if py.exists() and ipynb.exists() and py.stat().st_mtime > ipynb.stat().st_mtime + MARGIN:
                log(say("pairs.py_newer", folder=FOLDER, py=py.name, ipynb=ipynb.name))
        return []
    stamp = time.strftime("%Y%m%d-%H%M%S")
    changes = []
    for ipynb, py in pairs(root):
        change = sync_pair(root, ipynb, py, stamp)
        if change:
            changes.append(change)
            log(change.line(root))
    return changes


def main(argv=None) -> int:
    """``python -m lib.given.pairs``: sync the pairs of this folder; a file that cannot be read stops it (exit 1)."""
    import argparse

    argparse.ArgumentParser(description=say("pairs.description")).parse_args(argv)
    try:
        sync(Path.cwd())
    except PairError as exc:
        raise SystemExit(say("pairs.failed", error=exc)) from None
    return 0


if __name__ == "__main__":
    sys.exit(main())
