"""The course's secret: the seed of the hidden checks, never in git, different per installation.

:func:`secret` returns, in order: the environment variable ``HMA_COURSE_SECRET``;
else the contents of ``.course-secret`` at the workbook's root (``.gitignore``
lists it); else a new random secret written there on first use (mode 0600,
created atomically, so two graders starting at once agree).  Keep the file (or
the variable) for the whole term: the hidden checks, and so every regrade,
depend on it; a new one gives new hidden data.  The student edition never holds
it, nor this module.
"""

from __future__ import annotations

import os
import re
import secrets
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SECRET_FILE = ROOT / ".course-secret"
ENVIRONMENT = "HMA_COURSE_SECRET"


def secret(path: Path = SECRET_FILE) -> str:
    """The course's secret (see the module docstring); raises ValueError for an empty or unreadable one."""
    value = os.environ.get(ENVIRONMENT)
    if value is not None:
        if not value.strip():
            raise ValueError(f"{ENVIRONMENT} is set but empty: unset it, or give the course's secret")
        return value.strip()
    if not path.exists():
        draft = path.with_name(f"{path.name}.{os.getpid()}.{secrets.token_hex(4)}")
        fd = os.open(draft, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as fh:
            fh.write(secrets.token_hex(32) + "\n")
        try:
            os.link(draft, path)  # whole or not at all; fails when another process made it first
        except FileExistsError:
            pass  # read theirs
        finally:
            draft.unlink()
    text = path.read_text(encoding="utf-8").strip()
    if not re.fullmatch(r"\S{16,}", text):
        raise ValueError(f"{path}: the course's secret should be one word of at least 16 characters; "
                         "delete the file to make a new one (the hidden checks change with it)")
    return text
