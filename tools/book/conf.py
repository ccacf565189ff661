"""Sphinx configuration of the workbook's site (myst-nb + sphinx-book-theme: the engine of Jupyter Book 1).

``tools/build_book.py`` copies this folder next to the executed notebooks and runs
``sphinx-build`` on it; ``book.json`` (written by the builder) gives the title.
Everything is offline: MathJax 3 from ``_static/mathjax/`` (a local copy), no
widget manager from a CDN, the theme's own bundled icons and fonts, and a search
index that splits Chinese words with jieba (Sphinx 8.2: 9.0's Chinese search
breaks in the browser, sphinx-doc/sphinx#14229).
"""

import json
from pathlib import Path

BOOK = json.loads((Path(__file__).parent / "book.json").read_text(encoding="utf-8"))

project = BOOK["title"]
author = "Human Motion Analysis (HMA) course"
copyright = "the course's workbook authors"
language = "zh_TW"
html_search_language = "zh"
html_search_options = {"dict": str(Path(__file__).parent / "search_words.txt")}  # keep 萬向鎖 etc. whole

extensions = ["myst_nb", "sphinx_copybutton"]
exclude_patterns = ["_build", "**.ipynb_checkpoints", "book.json", "search_words.txt", "figure_alts.json"]
nb_execution_mode = "off"  # the builder executed the notebooks (or, for the student edition, did not on purpose)
nb_ipywidgets_js = {}  # no widget manager from a CDN: widget outputs became a note pointing to the players
nb_merge_streams = True
nb_render_markdown_format = "myst"  # the notebooks' prose cells display Markdown with $math$: typeset it too
nb_code_prompt_show = "顯示程式碼"  # the hide-input toggles, in zh-TW
nb_code_prompt_hide = "隱藏程式碼"
myst_enable_extensions = ["dollarmath", "amsmath"]
mathjax_path = "mathjax/tex-svg-full.js"
mathjax3_config = {"tex": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]]},
                   "svg": {"fontCache": "global"},
                   # formulas out of the Tab order: a keyboard reaches the page's controls, not 166 formulas
                   # no MathJax context menu: it speaks English only, and a formula is not a control
                   "options": {"enableMenu": False, "menuOptions": {"settings": {"inTabOrder": False}}}}

html_theme = "sphinx_book_theme"
html_title = BOOK["title"]
html_static_path = ["_static"]
html_css_files = ["book.css"]
html_js_files = ["book.js"]  # wide boxes reachable from the keyboard
html_extra_path = ["_downloads_py"]  # the notebooks' py:percent twins, beside the pages
html_last_updated_fmt = None
html_copy_source = True  # the .ipynb downloads
html_theme_options = {
    "use_download_button": True,
    "use_fullscreen_button": False,
    "use_repository_button": False,
    "home_page_in_toc": True,
    "show_toc_level": 2,
    "navigation_with_keys": False,
    "show_navbar_depth": 1,
    "extra_footer": BOOK.get("footer", ""),
}
copybutton_exclude = ".linenos, .gp, .go"


def add_py_download(app, pagename, templatename, context, doctree):
    """Put the page's py:percent twin next to the .ipynb in the theme's download menu."""
    if pagename not in BOOK.get("notebooks", []):
        return
    for group in context.get("header_buttons", []):
        if group.get("label") == "download-buttons":
            group["buttons"].insert(1, {
                "type": "link", "url": context["pathto"](f"{pagename}.py", 1), "text": ".py",
                "tooltip": "下載 py:percent 格式的筆記本(jupytext)", "icon": "fas fa-file-code",
                "label": "download-py-button"})


def setup(app):
    app.connect("html-page-context", add_py_download, priority=502)  # after the theme's own buttons
