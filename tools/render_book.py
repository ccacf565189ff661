"""Execute the notebooks and render them as an HTML book.

Usage: ``python tools/render_book.py --out build/html notebooks/*.ipynb``

Each notebook is executed afresh (the stored outputs are not trusted) in its
own folder, written to ``<out>/<name>.html``, and ``<out>/index.html`` links the
pages in order with the first line of each notebook's introduction.
"""

from __future__ import annotations

import argparse
import html
from pathlib import Path

import nbformat
from nbconvert import HTMLExporter

from nbtools import execute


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


def index_page(entries: list[tuple[str, str, str]]) -> str:
    """HTML of the book's index: ``entries`` of (file name, title, blurb)."""
    items = "\n".join(
        f'  <li><a href="{html.escape(href)}">{html.escape(title)}</a><br>{html.escape(blurb)}</li>'
        for href, title, blurb in entries
    )
    return f"""<!DOCTYPE html>
<html lang="zh-Hant">
<head><meta charset="utf-8"><title>HMA HW2 workbook</title>
<style>body{{font-family:sans-serif;max-width:48em;margin:2em auto;line-height:1.6}}li{{margin:1em 0}}</style>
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
    exporter = HTMLExporter(template_name="lab")
    entries = []
    for path in sorted(args.notebooks):
        nb = nbformat.read(path, as_version=4)
        execute(nb, path.parent.resolve())
        body, _ = exporter.from_notebook_node(nb, resources={"metadata": {"name": path.stem}})
        page = args.out / f"{path.stem}.html"
        page.write_text(body, encoding="utf-8")
        entries.append((page.name, *summary(nb)))
        print(f"rendered {path} -> {page}")
    (args.out / "index.html").write_text(index_page(entries), encoding="utf-8")
    print(f"index: {args.out / 'index.html'}")


if __name__ == "__main__":
    main()
