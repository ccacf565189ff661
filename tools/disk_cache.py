"""What the workbook's disk caches share (``tools/digest_cache.py``, ``tools/notebook_cache.py``): where a cache
lives, and an entry written so that no reader ever sees half of it."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def folder(variable: str, name: str) -> Path | None:
    """The cache's folder: ``$variable`` when set, ``build/cache/<name>`` otherwise; None when ``$variable`` is
    ``off``."""
    where = os.environ.get(variable, "")
    if where == "off":
        return None
    return Path(where) if where else ROOT / "build" / "cache" / name


def write_atomically(path: Path, write) -> bool:
    """``write(file)`` (a binary file) into a temporary name beside ``path``, then renamed to it: two processes
    writing one entry are both right. False (and nothing left behind) when the disk refuses: the result stands,
    uncached."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
    except OSError:
        return False
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
        return True
    except OSError:
        Path(tmp).unlink(missing_ok=True)
        return False
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
