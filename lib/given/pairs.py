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

Without jupytext (``make check`` before the first ``make lab``: the small
environment), the pairs cannot be compared; a ``.py`` newer than its
``.ipynb`` is then named, and left alone.

From a terminal: ``python -m lib.given.pairs`` (in the workbook's folder).
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from lib.given.messages import say

FOLDER = "notebooks"
BACKUP = Path("build") / "sync-backup"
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

    def line(self, root: Path) -> str:
        src, dst = self.source.relative_to(root).as_posix(), self.target.relative_to(root).as_posix()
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


def sync_pair(root: Path, ipynb: Path, py: Path, stamp: str | None = None) -> Change | None:
    """Bring one pair in line (see the module docstring); the change made, or None when they agree."""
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
        return None
    py_newer = book is None or (text is not None and py.stat().st_mtime_ns >= ipynb.stat().st_mtime_ns)
    if py_newer:
        backup = _backup(root, ipynb, stamp)
        merged = combine_inputs_with_outputs(text, book, fmt="py:percent") if book is not None else text
        merged.metadata.pop("jupytext", None)
        for cell in merged.cells:  # jupytext's layout of the .py, not the notebook's
            cell.metadata.pop("lines_to_next_cell", None)
        nbformat.write(merged, ipynb)
        os.utime(py)  # the text file stays the newer one, as JupyterLab's pairing expects
        return Change(py, ipynb, backup)
    backup = _backup(root, py, stamp)
    jupytext.write(book, py, fmt="py:percent", config=load_jupytext_config(str(ipynb.parent)))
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
