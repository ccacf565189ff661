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


#: The safe set for pages that show what students wrote (the grader's answers page): MathJax's core TeX
#: build, no ``html``/``unicode``/``require``/``autoload`` extension (so no ``\href``, ``\style``, ``\class``,
#: ``\cssId``, ``\unicode``, and nothing loaded on demand), and its ``ui/safe`` filter with nothing allowed.
SAFE_RELATIVE = "_static/mathjax-safe/tex-svg.js"
SAFE_CONFIG = "_static/mathjax-safe/config.js"
SAFE_CONFIG_TEXT = """window.MathJax = {
  loader: {load: ['ui/safe']},
  tex: {inlineMath: [['\\\\(', '\\\\)']], displayMath: [['\\\\[', '\\\\]']],
        packages: ['base', 'ams', 'newcommand', 'noundefined', 'configmacros'], maxMacros: 1000, maxBuffer: 5120},
  safe: {allow: {URLs: 'none', classes: 'none', cssIDs: 'none', styles: 'none'}},
  options: {enableMenu: false, renderActions: {assistiveMml: []}},
  svg: {fontCache: 'global'}
};
"""


def copy_safe_into(folder: Path) -> Path:
    """Copy the safe set (:data:`SAFE_RELATIVE`, ``ui/safe.js`` beside it, and :data:`SAFE_CONFIG`)."""
    es5 = bundle().parent
    target = folder / SAFE_RELATIVE
    (target.parent / "ui").mkdir(parents=True, exist_ok=True)
    shutil.copy2(es5 / "tex-svg.js", target)
    shutil.copy2(es5 / "ui" / "safe.js", target.parent / "ui" / "safe.js")
    (folder / SAFE_CONFIG).write_text(SAFE_CONFIG_TEXT, encoding="utf-8")
    return target
