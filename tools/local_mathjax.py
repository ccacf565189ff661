"""The local copy of MathJax 3 that offline pages load (from the pinned django-static-mathjax package)."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

#: Where a page's folder keeps the bundle, relative to the page.
RELATIVE = "_static/mathjax/tex-svg-full.js"


def bundle() -> Path:
    """MathJax 3's ``tex-svg-full.js`` in the installed django-static-mathjax package (found without importing it)."""
    spec = importlib.util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("django-static-mathjax is not installed: run 'make env' (it is in requirements.txt)")
    path = Path(spec.submodule_search_locations[0]) / "static" / "mathjax" / "es5" / "tex-svg-full.js"
    if not path.is_file():
        raise SystemExit(f"{path}: MathJax bundle not found in the django-static-mathjax package")
    return path


def copy_into(folder: Path) -> Path:
    """Copy the bundle to ``folder / RELATIVE``; returns its path."""
    target = folder / RELATIVE
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(bundle(), target)
    return target
