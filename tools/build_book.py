"""Build the workbook's site with Sphinx + myst-nb + sphinx-book-theme (the engine of Jupyter Book 1).

Usage::

    python tools/build_book.py --out build/html notebooks/*.ipynb            # make book
    python tools/build_book.py --out build/student-site --no-execute --edition student build/student/notebooks/*.ipynb

Each notebook is executed afresh in its own folder (the stored outputs are not
trusted; ``--no-execute`` keeps the notebooks as they are, for the student
edition), then the site is assembled in ``build/book-src/<edition>/``: the notebooks, their
py:percent twins (downloads), a landing page (``index.md``: the course, the
notebooks with their aims, how to run the workbook) and the configuration of
``tools/book/``, and built by ``sphinx-build`` into ``<out>``.

The theme gives the sidebar, previous/next, the in-page outline, full-text search,
the download menu (``.ipynb``; ``conf.py`` adds the ``.py``), the ``hide-input``
toggles and the copy buttons.  What it cannot do is done here, before Sphinx
sees the notebooks: a widget output (it needs a kernel) becomes a note pointing
to the kernel-free player beside it, and the players' Font Awesome link to a
CDN is dropped (``book.css`` draws their buttons with plain glyphs); MathJax 3
is a local copy.  Nothing on any page asks the network for anything.  And after
Sphinx, on every page (:func:`finish_page`): each figure gets the alt text its
notebook output carries (``lib.given.plots.show``) and opens full size on a tap, and
the theme's own words, which come out Simplified or English on a ``zh_TW`` page
(pydata-sphinx-theme ships a ``zh`` locale only), are put in Traditional Chinese
(:data:`THEME_WORDS`).
Jupyter Book 2 (mystmd) is not used: it fetches its site template over the
network when it builds (see the README).
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import html as html_lib
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat

import local_mathjax
from lib.given import course as lib_course
from lib.given.nbrun import execute

CONFIG = Path(__file__).resolve().parent / "book"
SOURCES = Path(__file__).resolve().parents[1] / "build" / "book-src"  # the assembled Sphinx sources
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
#: The theme's words on a zh_TW page, as they come out, and in Traditional Chinese.
THEME_WORDS = {
    "跳转至主要内容": "跳至主要內容", "回到顶部": "回到頁首", "上一页": "上一頁", "下一页": "下一頁",
    "当前页面": "目前頁面", 'aria-label="网页导航"': 'aria-label="網站導覽"',
    'title="Color mode"': 'title="色彩模式"', 'aria-label="Color mode"': 'aria-label="色彩模式"',
    'title="System Settings"': 'title="依系統設定"', ">System Settings<": ">依系統設定<",
    'placeholder="Search..."': 'placeholder="搜尋…"', 'aria-label="Search..."': 'aria-label="搜尋…"',
    'aria-label="Main"': 'aria-label="主要導覽"', 'aria-label="Page"': 'aria-label="本頁目錄"',
    'aria-label="Toggle primary sidebar"': 'aria-label="切換主要側欄"',
    'aria-label="Toggle secondary sidebar"': 'aria-label="切換本頁目錄"',
    'title="Toggle primary sidebar"': 'title="切換主要側欄" aria-label="切換主要側欄"',
    'title="Toggle secondary sidebar"': 'title="切換本頁目錄" aria-label="切換本頁目錄"',
    # myst-nb's toggle: its name is what it shows (axe label-content-name-mismatch)
    '<summary aria-label="Toggle hidden content">': "<summary>",
    # the search button shows "搜尋 Ctrl+K": its name is what it shows (label-content-name-mismatch)
    'title="搜尋" aria-label="搜尋" data-bs-placement="bottom"': 'title="搜尋 (Ctrl+K)" data-bs-placement="bottom"',
    # the search page without JavaScript, in Simplified Chinese
    "请启用 JavaScript 以启用搜索功能。": "請啟用 JavaScript 以使用搜尋功能。",
}
#: sphinx-copybutton's words have no zh-TW entry (it falls back to English: "Copied!"): one is added.
COPYBUTTON_ZH_TW = ("  'zh-TW': {\n    'copy': '複製',\n    'copy_to_clipboard': '複製到剪貼簿',\n"
                    "    'copy_success': '已複製!',\n    'copy_failure': '複製失敗',\n  },\n")
# a figure, with or without the link to its file that Sphinx puts around a scaled image
FIGURE = re.compile(r'(?:<a class="reference internal image-reference" href="[^"]*">)?'
                    r'<img alt="(_images/([0-9a-f]{64})\.[a-z]+)" src="\1"([^>]*)/>(?:</a>)?')
WIDGET_NOTE = (
    '<p class="book-note">互動滑桿 (sliders) 需要 Python kernel:請在 JupyterLab 執行這本筆記本來使用它們。'
    "網頁上,下面不需要 kernel 的播放器可以直接播放。</p>"
)
FONT_AWESOME = re.compile(r'<link rel="stylesheet"\s+href="https?://[^"]*font-awesome[^"]*"\s*/?>')
#: The two sites; their titles are the course's (``course.toml [course]``: name, assignment, term).
EDITIONS = {
    "workbook": {"title": "{title}", "subtitle": "{term} · 3-D rotations and joint angles: the course workbook"},
    "student": {"title": "{title}(學生版)", "subtitle": "{term} · the homework: the exercises to do are marked ✏️"},
}


def edition_of(name: str, spec=None) -> dict:
    """An edition's title and subtitle filled in from the course (``lib.given.course``)."""
    spec = spec or lib_course.current()
    return {k: v.format(title=spec.title(), term=spec.term).lstrip(" ·") for k, v in EDITIONS[name].items()}


def offline_outputs(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Replace live-widget outputs with a note and drop the players' CDN stylesheet link."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outputs = []
        for out in cell.outputs:
            data = out.get("data", {})
            if WIDGET_MIME in data:
                out = nbformat.v4.new_output("display_data", data={"text/html": WIDGET_NOTE})
            elif "text/html" in data:
                data["text/html"] = FONT_AWESOME.sub("", "".join(data["text/html"]))
            outputs.append(out)
        cell.outputs = outputs
    return nb


def figure_alts(nb: nbformat.NotebookNode) -> dict[str, dict]:
    """sha256 of each figure's PNG (myst-nb's file name for it) -> its output's alt text and smallest text (px)."""
    alts = {}
    for cell in nb.cells:
        for out in cell.get("outputs", []) if cell.cell_type == "code" else []:
            png, meta = out.get("data", {}).get("image/png"), out.get("metadata", {}).get("image/png", {})
            if png and meta.get("alt"):
                alts[hashlib.sha256(base64.b64decode("".join(png))).hexdigest()] = {
                    "alt": meta["alt"], "min_text_px": meta.get("layout", {}).get("min_text_px")}
    return alts


def finish_page(page: str, alts: dict[str, dict]) -> str:
    """A built page with its figures described and opening full size, and the theme's words in zh-TW."""
    for old, new in THEME_WORDS.items():
        page = page.replace(old, new)

    def figure(match):
        path, digest, rest = match.groups()
        known = alts.get(digest, {})  # the figures' own descriptions are English, like their labels
        alt = html_lib.escape(known.get("alt", "圖:見上下文的說明"), quote=True)
        extra = ' lang="en"' if known else ""
        if known.get("min_text_px"):  # for the check that a phone shows the text at 9 px or more
            extra += f' data-min-text-px="{known["min_text_px"]}"'
        return (f'<a class="figure-open" href="{path}" title="開啟原尺寸的圖">'
                f'<img alt="{alt}"{extra} src="{path}"{rest}/></a>')

    return FIGURE.sub(figure, page)


def summary(nb: nbformat.NotebookNode) -> tuple[str, str]:
    """Title (first ``#`` heading) and aim (first prose line) of a notebook."""
    title, aim = "", ""
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for line in cell.source.splitlines():
            text = line.strip()
            if text.startswith("# ") and not title:
                title = text[2:].strip()
            elif text and not text.startswith("#") and title and not aim:
                aim = text
        if title and aim:
            break
    return title, aim


def index_page(edition: dict, entries: list[tuple[str, str, str]]) -> str:
    """The landing page (MyST Markdown): the course, the notebooks and their aims, how to run them."""
    items = "\n".join(f"{k}. [{title}]({stem}.ipynb):{aim}" for k, (stem, title, aim) in enumerate(entries, 1))
    toctree = "\n".join(stem for stem, _, _ in entries)
    return f"""# {edition['title']}

{edition['subtitle']}:3-D 旋轉、尤拉角與固定角 (Euler and fixed angles),以及由動作捕捉資料計算的下肢關節角度。

## 筆記本

{items}

## 怎麼執行這些筆記本

這個網站是筆記本執行後的樣子,可以閱讀、搜尋、下載(每一頁右上角的下載選單有 `.ipynb` 與 `.py`)。
要自己執行、使用滑桿 (sliders),請取得工作簿後在它的資料夾執行:

```bash
make lab      # 第一次會建立 .venv、安裝固定版本的套件,然後開啟 JupyterLab 與 notebook 01
make check    # 公開檢查 (public checks):每個函式的檢查與錯誤診斷
```

沒有 `make` 的 Windows 使用者請照 README 中 PowerShell 的指令(`py -3.11 -m venv .venv` 等)。
在 JupyterLab 中由上到下逐格執行 (`Shift+Enter`);網頁上的滑桿格子換成了不需要 kernel 的播放器。

```{{toctree}}
:hidden:
:maxdepth: 2

{toctree}
```
"""


def assemble(notebooks: list[Path], src: Path, edition: str, run: bool) -> list[tuple[str, str, str]]:
    """Write the Sphinx source folder ``src``: configuration, notebooks, their .py twins, the landing page."""
    if src.exists():
        shutil.rmtree(src)
    shutil.copytree(CONFIG, src)
    local_mathjax.copy_into(src)  # _static/mathjax/tex-svg-full.js
    (src / "_downloads_py").mkdir()
    entries, alts = [], {}
    for path in sorted(notebooks):
        nb = nbformat.read(path, as_version=4)
        if run:
            execute(nb, path.parent.resolve())
            print(f"executed {path}", flush=True)
        alts |= figure_alts(nb)
        nbformat.write(offline_outputs(nb), src / path.name)
        twin = path.with_suffix(".py")
        if twin.is_file():
            shutil.copy2(twin, src / "_downloads_py" / twin.name)
        entries.append((path.stem, *summary(nb)))
    book = {**edition_of(edition), "notebooks": [stem for stem, _, _ in entries],
            "footer": "Built offline from the course workbook (Sphinx + myst-nb + sphinx-book-theme)."}
    (src / "book.json").write_text(json.dumps(book, ensure_ascii=False), encoding="utf-8")
    (src / "index.md").write_text(index_page(edition_of(edition), entries), encoding="utf-8")
    (src / "figure_alts.json").write_text(json.dumps(alts, ensure_ascii=False), encoding="utf-8")
    return entries


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=Path("build/html"))
    parser.add_argument("--no-execute", action="store_true", help="keep the notebooks' outputs as they are")
    parser.add_argument("--edition", choices=sorted(EDITIONS), default="workbook")
    args = parser.parse_args()
    start = time.perf_counter()
    src = SOURCES / args.edition
    assemble(args.notebooks, src, args.edition, run=not args.no_execute)
    executed = time.perf_counter()
    if args.out.exists():
        shutil.rmtree(args.out)
    build = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-n", "--keep-going",
                            str(src), str(args.out)], capture_output=True, text=True)
    problems = [ln for ln in build.stderr.splitlines() if "WARNING" in ln or "ERROR" in ln]
    if build.returncode != 0:
        raise SystemExit(f"sphinx-build failed:\n{build.stderr}")
    for line in problems:
        print(line)
    alts = json.loads((src / "figure_alts.json").read_text(encoding="utf-8"))
    for page in args.out.glob("*.html"):
        page.write_text(finish_page(page.read_text(encoding="utf-8"), alts), encoding="utf-8")
    copybutton = args.out / "_static" / "copybutton.js"
    if copybutton.is_file():
        text = copybutton.read_text(encoding="utf-8")
        if "'zh-TW'" not in text:
            copybutton.write_text(text.replace("const messages = {\n", "const messages = {\n" + COPYBUTTON_ZH_TW, 1),
                                  encoding="utf-8")
    done = time.perf_counter()
    print(f"site: {args.out / 'index.html'}  ({len(args.notebooks)} notebooks; "
          f"{'execution' if not args.no_execute else 'assembly'} {executed - start:.1f} s, "
          f"sphinx {done - executed:.1f} s, total {done - start:.1f} s)")


if __name__ == "__main__":
    main()
