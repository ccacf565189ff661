"""The course site (tools/build_book.py: Sphinx + myst-nb + sphinx-book-theme), checked as readers see it.

The site is built once (from the notebooks' stored outputs, which strict nbval checks).  Structure is checked in the
HTML; what needs a browser (math typeset, players playing, search, a phone's
width, and that no page asks the network for anything) in headless Chromium
through Playwright, skipped with a message where Chromium is absent.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from tests.browser import browser, needs_chromium, open_laid_out

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb"))
PAGES = ["index", *NOTEBOOKS, "search"]
FIRST = "01_rotation_formulas"  # math, widget notes and two players


def html(site: Path, page: str) -> str:
    return (site / f"{page}.html").read_text(encoding="utf-8")


def test_landing_page(site):
    index = html(site, "index")
    text = re.sub(r"<[^>]+>", "", index)  # what a reader sees (code highlighting removed)
    assert "人體動作與力學分析:作業二" in text and "make lab" in text and "make check" in text
    for stem in NOTEBOOKS:
        assert f'href="{stem}.html"' in index
    assert "以 sympy 推導尤拉角" in index  # each notebook with its aim


def test_every_page_has_the_sidebar_and_its_neighbours(site):
    for k, stem in enumerate(NOTEBOOKS):
        page = html(site, stem)
        nav = page.split('bd-docs-nav"', 1)[1].split("</nav>", 1)[0]  # the sidebar
        assert all(f'href="{other}.html"' in nav for other in NOTEBOOKS if other != stem), stem
        prev_next = page.split('class="prev-next-area"', 1)[1].split("</footer>", 1)[0]
        previous = "index" if k == 0 else NOTEBOOKS[k - 1]
        assert f'href="{previous}.html"' in prev_next, stem
        if k + 1 < len(NOTEBOOKS):
            assert f'href="{NOTEBOOKS[k + 1]}.html"' in prev_next, stem
        assert 'class="page-toc' in page  # the page's own sections as an outline


def test_downloads_of_the_ipynb_and_the_py(site):
    for stem in NOTEBOOKS:
        page = html(site, stem)
        assert f'href="_sources/{stem}.ipynb"' in page and f'href="{stem}.py"' in page, stem
        assert (site / "_sources" / f"{stem}.ipynb").is_file()
        assert (site / f"{stem}.py").read_text(encoding="utf-8") == \
            (ROOT / "notebooks" / f"{stem}.py").read_text(encoding="utf-8")


def test_setup_cells_are_toggles_and_code_has_copy_buttons(site):
    page = html(site, FIRST)
    setup = page.split("tag_hide-input", 1)[1].split("</details>", 1)[0]
    assert '<details class="admonition hide above-input">' in setup  # collapsed behind a toggle ...
    assert "from lib.rotations import" in re.sub(r"<[^>]+>", "", setup)  # ... with the set-up code inside
    assert "copybutton.js" in page and (site / "_static" / "copybutton.js").is_file()
    assert "互動滑桿 (sliders) 需要 Python kernel" in page  # a widget output became a note (zh-TW)
    external = re.findall(r'<(?:script|link|img|iframe)[^>]+(?:src|href)="(https?:[^"]+)"', page)
    assert external == [] and "font-awesome" not in page
    assert (site / "_static" / "mathjax" / "tex-svg-full.js").stat().st_size > 1_000_000


def test_make_book_executes_each_notebook_afresh_in_its_folder(tmp_path, runs_notebooks):
    """make book runs build_book.py without --no-execute, and so each notebook is executed again, in its own
    folder, before the site is assembled: its stored outputs are not what the site shows."""
    recipe = re.search(r"^book: .*\n\t(.+)$", (ROOT / "Makefile").read_text(encoding="utf-8"), flags=re.M).group(1)
    assert "tools/build_book.py" in recipe and "--no-execute" not in recipe, recipe
    import nbformat

    sys.path.insert(0, str(ROOT / "tools"))
    from build_book import assemble

    folder = tmp_path / "notebooks"
    folder.mkdir()
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# A notebook\n\nWhere it runs."),
                                         nbformat.v4.new_code_cell("import os\nprint(os.getcwd())")])
    nb.cells[1].outputs = [nbformat.v4.new_output("stream", name="stdout", text="a stale output\n")]
    nbformat.write(nb, folder / "01_here.ipynb")
    assemble([folder / "01_here.ipynb"], tmp_path / "src", "workbook", run=True)
    shown = nbformat.read(tmp_path / "src" / "01_here.ipynb", as_version=4).cells[1].outputs
    assert [o.get("text", "").strip() for o in shown] == [str(folder.resolve())]


def requests_of(page) -> list:
    seen = []
    page.on("request", lambda r: seen.append(r.url))
    return seen


@needs_chromium
def test_a_page_that_fetches_is_caught(tmp_path):
    """The request check itself can fail: a page with a CDN script is caught."""
    leaky = tmp_path / "leaky.html"
    leaky.write_text('<html><head><script src="https://cdn.example.org/x.js"></script></head><body>x</body></html>')
    with browser() as b:
        page = b.new_page()
        seen = requests_of(page)
        page.goto(leaky.as_uri())
        page.wait_for_timeout(500)
    assert [u for u in seen if not u.startswith("file:")] == ["https://cdn.example.org/x.js"]


@needs_chromium
def test_every_page_offline_and_phone_wide(site):
    """At 1280 px here; at 390 px (both sites, the same checks and the phone's) in tests/test_phone.py."""
    with browser() as b:
        for name in PAGES:
            page = b.new_page(viewport={"width": 1280, "height": 900})
            seen, errors = requests_of(page), []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto((site / f"{name}.html").as_uri())
            page.wait_for_load_state("load")
            page.wait_for_timeout(1000)
            assert [u for u in seen if not u.startswith("file:")] == [], name
            assert errors == [], (name, errors)
            page.close()


@needs_chromium
def test_math_typesets_and_the_players_play(site):
    with browser() as b:
        page = b.new_page(viewport={"width": 1280, "height": 900})
        page.goto((site / f"{FIRST}.html").as_uri())
        page.wait_for_function("document.querySelectorAll('mjx-container').length > 50", timeout=60000)
        body = page.locator(".bd-article").inner_text()
        assert "\\begin{bmatrix}" not in body  # no raw LaTeX left
        sliders = page.locator("input.anim-slider")
        assert sliders.count() == 2, "the two players of notebook 01"
        player = page.locator(".animation").first
        player.scroll_into_view_if_needed()
        before = sliders.first.input_value()
        player.locator("button[title='播放']").click()
        page.wait_for_timeout(1500)
        assert sliders.first.input_value() != before, "the player did not move to another frame"


@needs_chromium
@pytest.mark.parametrize("query", ["Rot2Ang", "gimbal", "萬向鎖", "尤拉角"])
def test_search_finds_notebook_01_offline(site, query):
    with browser() as b:
        page = b.new_page()
        seen = requests_of(page)
        page.goto((site / "search.html").as_uri() + f"?q={query}")
        page.locator("#search-results li a").first.wait_for(timeout=30000)
        hits = page.locator("#search-results li a").all_inner_texts()
        assert any(h.startswith("習題一") for h in hits), (query, hits)
        assert [u for u in seen if not u.startswith("file:")] == []


# --------------------------------------------------------------------------- everyone can read it


def test_theme_words_are_traditional_chinese(site, student_site):
    sys.path.insert(0, str(ROOT / "tools"))
    from build_book import THEME_WORDS

    for folder in (site, student_site):
        for path in folder.glob("*.html"):
            text = path.read_text(encoding="utf-8")
            left = [w for w in THEME_WORDS if w in text]
            assert not left, (path.name, left)
            assert "Toggle hidden content" not in text and "Show code cell source" not in text, path.name
            assert '<html lang="zh-TW"' in text or 'lang="zh-TW"' in text, path.name


def test_every_figure_says_what_it_shows(site):
    for name in NOTEBOOKS:
        page = html(site, name)
        alts = re.findall(r'<img alt="([^"]*)"[^>]*? src="_images/', page)
        assert all(a and not a.startswith("_images/") and len(a) > 40 for a in alts), (name, alts)
        assert len(alts) == page.count('class="figure-open"')  # each opens full size on a tap
    assert any("knee flexion left" in a for a in re.findall(r'alt="([^"]*)"', html(site, "02_joint_angles")))


#: the impacts this project does not allow
SERIOUS = ("serious", "critical")


def accessibility_violations(folder: Path, pages=PAGES) -> list:
    """axe-core (axe-playwright-python) with every rule that can report a serious or critical violation on,
    experimental and AAA included, on every page of a site at 1280 px in the light theme and at 390 px in the dark
    one (the system's choice): the serious and critical violations.

    A rule that declares its impact gives every violation it finds that impact (axe-core's ``finalizeRuleResult``
    overwrites its checks' impacts with the rule's), so a rule declared ``minor`` or ``moderate`` (e.g.
    ``hidden-content``, a third of page 01's time, and ``region``) can never report what is asserted here: those
    are not run.  A rule with no declared impact is run."""
    from axe_playwright_python.sync_playwright import Axe

    axe, found, rules = Axe(), [], None
    with browser() as b:
        for width, scheme in ((1280, "light"), (390, "dark")):
            context = b.new_context(viewport={"width": width, "height": 900}, color_scheme=scheme)
            page = context.new_page()
            for name in pages:
                open_laid_out(page, (folder / f"{name}.html").as_uri())
                if rules is None:
                    axe.run(page, options={"runOnly": {"type": "rule", "values": ["document-title"]}})  # puts axe in
                    declared = page.evaluate("axe._audit.rules.map(r => [r.id, r.impact || null])")
                    rules = {r: {"enabled": impact in (None, *SERIOUS)} for r, impact in declared}
                    assert page.evaluate("axe.getRules().length") == len(rules)  # every rule, each on or off
                    assert sum(on["enabled"] for on in rules.values()) > 70, rules  # experimental ones included
                # resultTypes: the passing nodes get no selectors computed (axe's API, "Performance"); violations
                # come back whole
                for v in axe.run(page, options={"rules": rules, "resultTypes": ["violations"]}).response["violations"]:
                    if v["impact"] in SERIOUS:
                        found.append((name, width, scheme, v["id"], v["impact"],
                                      [n["html"][:120] for n in v["nodes"][:2]]))
            context.close()
    return found


@needs_chromium
def test_no_serious_accessibility_violation_on_the_student_site(student_site):
    assert accessibility_violations(student_site) == []


@needs_chromium
def test_the_keyboard_reaches_the_first_player_soon_and_sees_where_it_is(site):
    """Tab from the top of page 01 to its first Play button: every stop shows a focus ring; few stops."""
    with browser() as b:
        page = b.new_page(viewport={"width": 1280, "height": 900})
        page.goto((site / f"{FIRST}.html").as_uri())
        page.wait_for_function("document.querySelectorAll('mjx-container').length > 50", timeout=60000)
        page.wait_for_timeout(500)
        for tabs in range(1, 200):
            page.keyboard.press("Tab")
            stop = page.evaluate("""() => { const e = document.activeElement, s = getComputedStyle(e);
                return {tag: e.tagName, name: e.getAttribute('aria-label') || e.getAttribute('alt') || '',
                        ring: s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2}; }""")
            assert stop["ring"], (tabs, stop)
            assert stop["tag"] != "MJX-CONTAINER" or stop["name"].endswith("(可左右捲動)"), (tabs, stop)
            if stop["tag"] == "BUTTON" and stop["name"] == "播放":
                break
        print(f"Tab presses from the top of page 01 to its first Play button: {tabs}")
        assert tabs <= 40, tabs


@needs_chromium
def test_figures_and_players_are_shown_at_a_readable_size(site):
    """At 1280 px the figures and player frames are shown whole: 9-pt text stays 12.5 px (100 dpi)."""
    with browser() as b:
        page = b.new_page(viewport={"width": 1280, "height": 900})
        for name in ("01_rotation_formulas", "02_joint_angles", "03_static_offset"):
            open_laid_out(page, (site / f"{name}.html").as_uri())
            scales = page.evaluate("""() => [...document.querySelectorAll('.cell_output img, .animation img')]
                .map(i => ({player: !!i.closest('.animation'), shown: i.clientWidth, natural: i.naturalWidth}))""")
            assert scales, name
            for s in scales:  # figures are 2x PNGs shown at half their pixels; frames at their own
                full = s["natural"] if s["player"] else s["natural"] / 2
                assert s["shown"] >= 0.95 * full, (name, s)
        # a player's frame says what it shows, and says it again when the frame changes
        page.goto((site / f"{FIRST}.html").as_uri())
        player = page.locator(".animation").first
        player.scroll_into_view_if_needed()
        first = player.locator("img").get_attribute("alt")
        player.locator("button[title='下一格']").click()
        assert player.locator("img").get_attribute("alt") != first and first.startswith("1/")
        assert player.locator(".anim-caption").inner_text() == player.locator("img").get_attribute("alt")
