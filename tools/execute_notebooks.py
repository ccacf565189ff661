"""Re-execute notebooks from their py:percent sources and store the outputs.

Usage: ``python tools/execute_notebooks.py notebooks/01_rotation_formulas.py [...]``

For each ``X.py`` the paired ``X.ipynb`` is rebuilt from the text source (the
single place authors edit), executed in ``notebooks/``, and written with
diff-friendly outputs (no timestamps, no widget state).  Commit both files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import jupytext
import nbformat

from lib.given.nbrun import execute


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="+", type=Path, help="py:percent notebook sources")
    args = parser.parse_args()
    for src in args.sources:
        if src.suffix != ".py":
            parser.error(f"{src}: expected the .py (py:percent) source of a notebook")
        nb = jupytext.read(src)
        nb.metadata.pop("jupytext", None)  # pairing is configured in jupytext.toml
        nb.metadata.setdefault("kernelspec", {"name": "python3", "display_name": "Python 3", "language": "python"})
        execute(nb, src.parent.resolve())
        target = src.with_suffix(".ipynb")
        nbformat.write(nb, target)
        print(f"executed {src} -> {target} ({len(nb.cells)} cells)")


if __name__ == "__main__":
    main()
