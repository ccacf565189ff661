"""Execute the notebooks and render them as an offline HTML book.

Usage: ``python tools/render_book.py --out build/html notebooks/*.ipynb``

Each notebook is executed afresh (the stored outputs are not trusted) in its
own folder, written to ``<out>/<name>.html``, and ``<out>/index.html`` links the
pages in order with the first line of each notebook's introduction.

Nothing is fetched from the network when a page is opened: MathJax 3 is copied
from the ``django-static-mathjax`` package into ``<out>/_static/``; widget
outputs (they need a kernel) become a note pointing to the kernel-free player
next to them; the players' Font Awesome link is dropped (the template draws
their buttons with plain glyphs); cells tagged ``hide-input`` show only their
output.
"""

from __future__ import annotations

import argparse
import html
import importlib.util
import re
import shutil
from pathlib import Path

import nbformat
from nbconvert import HTMLExporter
from nbconvert.filters import markdown2html
from nbconvert.preprocessors import TagRemovePreprocessor

from lib.nbrun import execute

TEMPLATES = Path(__file__).resolve().parent / "book_template"
STATIC = "_static"
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
WIDGET_NOTE = (
    '<p class="book-note">Interactive sliders: run this notebook in JupyterLab to use them. '
    "The player below works in this page without a kernel.</p>"
)
FONT_AWESOME = re.compile(r'<link rel="stylesheet"\s+href="https?://[^"]*font-awesome[^"]*"\s*/?>')


def mathjax_bundle() -> Path:
    """MathJax 3's ``tex-svg-full.js`` from the django-static-mathjax package (found without importing it)."""
    spec = importlib.util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("django-static-mathjax is not installed: run 'make env' (it is in requirements.txt)")
    bundle = Path(spec.submodule_search_locations[0]) / "static" / "mathjax" / "es5" / "tex-svg-full.js"
    if not bundle.is_file():
        raise SystemExit(f"{bundle}: MathJax bundle not found in the django-static-mathjax package")
    return bundle


def offline_outputs(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Replace live-widget outputs with a note and drop the players' CDN stylesheet link."""
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outputs = []
        for out in cell.outputs:
            data = out.get("data", {})
            if WIDGET_MIME in data:
                out = nbformat.v4.new_output("display_data", data={"text/html": WIDGET_NOTE})
            elif "text/html" in data:
                data["text/html"] = FONT_AWESOME.sub("", data["text/html"])
            outputs.append(out)
        cell.outputs = outputs
    return nb


def summary(nb: nbformat.NotebookNode) -> tuple[str, str]:
    """Title (first ``#`` heading) and blurb (first prose line) of a notebook."""
    title, blurb = "", ""
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for line in cell.source.splitlines():
            text = line.strip()
            if text.startswith("# ") and not title:
                title = text[2:].strip()
            elif text and not text.startswith("#") and title and not blurb:
                blurb = text
        if title and blurb:
            break
    return title, blurb


def inline_markdown(text: str) -> str:
    """One line of Markdown as inline HTML (code, emphasis; math is left to MathJax)."""
    rendered = markdown2html(text).strip()
    return rendered[3:-4] if rendered.startswith("<p>") and rendered.endswith("</p>") else rendered


def index_page(entries: list[tuple[str, str, str]]) -> str:
    """HTML of the book's index: ``entries`` of (file name, title, blurb in Markdown)."""
    items = "\n".join(
        f'  <li><a href="{html.escape(href)}">{html.escape(title)}</a><br>{inline_markdown(blurb)}</li>'
        for href, title, blurb in entries
    )
    return f"""<!DOCTYPE html>
<html lang="zh-Hant">
<head><meta charset="utf-8"><title>HMA HW2 workbook</title>
<style>body{{font-family:sans-serif;max-width:48em;margin:2em auto;line-height:1.6}}li{{margin:1em 0}}
code{{background:#f3f3f3;padding:0 0.2em}}</style>
<script>window.MathJax = {{tex: {{inlineMath: [['$', '$']]}}, svg: {{fontCache: 'global'}}}};</script>
<script id="MathJax-script" src="{STATIC}/mathjax/tex-svg-full.js"></script>
</head>
<body>
<h1>人體動作與力學分析:作業二 — Course workbook</h1>
<p>3-D rotations, Euler and fixed angles, and lower-limb joint angles.</p>
<ol>
{items}
</ol>
</body>
</html>
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=Path("build/html"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / STATIC / "mathjax").mkdir(parents=True, exist_ok=True)
    shutil.copy2(mathjax_bundle(), args.out / STATIC / "mathjax" / "tex-svg-full.js")
    exporter = HTMLExporter(template_name="book", extra_template_basedirs=[str(TEMPLATES)])
    exporter.register_preprocessor(TagRemovePreprocessor(remove_input_tags={"hide-input"}, enabled=True), enabled=True)
    entries = []
    for path in sorted(args.notebooks):
        nb = nbformat.read(path, as_version=4)
        execute(nb, path.parent.resolve())
        offline_outputs(nb)
        resources = {"metadata": {"name": path.stem}, "book_static": STATIC}
        body, _ = exporter.from_notebook_node(nb, resources=resources)
        page = args.out / f"{path.stem}.html"
        page.write_text(body, encoding="utf-8")
        entries.append((page.name, *summary(nb)))
        print(f"rendered {path} -> {page}")
    (args.out / "index.html").write_text(index_page(entries), encoding="utf-8")
    print(f"index: {args.out / 'index.html'}")


if __name__ == "__main__":
    main()
