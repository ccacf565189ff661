"""``python -m lib.labdata compare FILE.c3d [--markerset NAME] [--json]``: a lab's file against the workbook (given).

The command's entry point; the work is in :mod:`lib.given.labdata`.
"""

from lib.given.labdata import compare, main

__all__ = ["compare", "main"]

if __name__ == "__main__":
    raise SystemExit(main())
