"""The workbook's site for everyone: axe-core with every rule, a visible focus ring on every Tab stop, formulas
that scroll instead of being cut, tables that stay tables, players that do not talk over themselves, figures that
open at a readable size on a phone.  (The student site's axe run is in test_book.py: two files, two workers.)"""

from __future__ import annotations

import re

from tests.browser import browser, needs_chromium, open_laid_out
from tests.test_book import FIRST, NOTEBOOKS, PAGES, accessibility_violations, html


def each_page(site, names, width: int):
    """``(name, page)`` for each page of the site, opened at ``width`` px and laid out (MathJax and book.js run)."""
    with browser() as b:
        page = b.new_page(viewport={"width": width, "height": 900})
        for name in names:
            open_laid_out(page, (site / f"{name}.html").as_uri())
            yield name, page



@needs_chromium
def test_no_serious_accessibility_violation_on_the_workbook_site(site):
    assert accessibility_violations(site) == []


@needs_chromium
def test_the_accessibility_run_finds_what_is_planted(site, tmp_path):
    """The run above, on one page of the site with three violations planted: each is found at both widths (the
    rules it turns off and its result types hide none of them)."""
    import shutil

    copy = tmp_path / "site"
    shutil.copytree(site, copy)
    page = copy / "index.html"  # the lightest page: what is found does not depend on the page
    page.write_text(page.read_text(encoding="utf-8").replace(
        "</main>", '<img src="nothing.png"><button></button><a href="#top"><img src="n.png"></a></main>', 1),
        encoding="utf-8")
    found = {(width, rule) for _, width, _, rule, _, _ in accessibility_violations(copy, pages=["index"])}
    assert {(w, r) for w in (1280, 390) for r in ("image-alt", "button-name", "link-name")} <= found, found


FOCUS_STOP = """() => { const e = document.activeElement, r = e.getBoundingClientRect();
    return {tag: e.tagName, name: (e.getAttribute('aria-label') || e.textContent.trim()).slice(0, 30),
            x: r.left, y: r.top, w: r.width, h: r.height}; }"""


def ring_on_four_sides(changed, width, height):
    """Whether the changed pixels (a [rows, columns] mask around a box of `width` x `height` px) form a ring: their
    extent spans the box, and each of its four edges (a strip a quarter of the box deep)
    changes along 80 % of its length."""
    import numpy as np

    rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
    if not len(rows):
        return False
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    if r1 - r0 < 0.9 * min(height, changed.shape[0]) or c1 - c0 < 0.9 * min(width, changed.shape[1]):
        return False
    dr, dc = max(3, (r1 - r0) // 4), max(3, (c1 - c0) // 4)  # a rounded corner bends into the quarter
    edges = [changed[r0:r0 + dr, c0:c1].any(axis=0), changed[r1 - dr:r1, c0:c1].any(axis=0),
             changed[r0:r1, c0:c0 + dc].any(axis=1), changed[r0:r1, c1 - dc:c1].any(axis=1)]
    return all(edge.mean() > 0.8 for edge in edges)


def test_a_ring_is_told_from_an_underline_and_a_side_bar():
    import numpy as np

    ring = np.zeros((38, 100), bool)
    ring[6:9, 6:94] = ring[29:32, 6:94] = ring[6:32, 6:9] = ring[6:32, 91:94] = True
    assert ring_on_four_sides(ring, 88, 26)
    underline = np.zeros_like(ring)
    underline[29:32, 6:94] = True
    side = np.zeros_like(ring)
    side[6:32, 6:9] = True
    open_top = ring.copy()
    open_top[6:9, 30:94] = False
    assert not any(ring_on_four_sides(m, 88, 26) for m in (underline, side, open_top, np.zeros_like(ring)))


@needs_chromium
def test_every_tab_stop_shows_a_ring_that_can_be_seen(site):
    """Tab through page 01 (links, buttons, toggles, code and formula boxes, figures, players): each stop,
    photographed focused and then blurred, differs along all four sides of its box: a ring that is drawn,
    not one clipped to an edge or hidden by a scroll box."""
    import io

    import numpy as np
    from PIL import Image

    def shot(page, clip):
        return np.asarray(Image.open(io.BytesIO(page.screenshot(clip=clip))).convert("RGB"), dtype=float)

    with browser() as b:
        page = b.new_page(viewport={"width": 1280, "height": 900})
        page.goto((site / f"{FIRST}.html").as_uri())
        page.wait_for_function("document.querySelectorAll('mjx-container').length > 50", timeout=60000)
        page.wait_for_timeout(500)
        kinds = set()
        for _ in range(80):
            page.keyboard.press("Tab")
            page.wait_for_timeout(60)
            stop = page.evaluate(FOCUS_STOP)
            if stop["y"] < 0 or stop["y"] + stop["h"] > 900:  # still sliding in (the skip link): let it settle
                page.wait_for_timeout(500)
                stop = page.evaluate(FOCUS_STOP)
            if stop["y"] < 6 or stop["y"] + stop["h"] > 894 or stop["x"] < 6 or stop["x"] + stop["w"] > 1274:
                continue  # not wholly on screen with the ring around it
            x0, y0 = max(stop["x"] - 6, 0), max(stop["y"] - 6, 0)
            x1, y1 = min(stop["x"] + stop["w"] + 6, 1280), min(stop["y"] + stop["h"] + 6, 900)
            if x1 - x0 < 4 or y1 - y0 < 4:
                continue  # not on screen
            clip = {"x": x0, "y": y0, "width": x1 - x0, "height": y1 - y0}
            focused = shot(page, clip)
            page.evaluate("document.activeElement.setAttribute('data-was-focused', '1'); document.activeElement.blur()")
            page.wait_for_timeout(30)
            plain = shot(page, clip)
            page.evaluate("const e = document.querySelector('[data-was-focused]'); e.focus({preventScroll: true});"
                          "e.removeAttribute('data-was-focused')")
            changed = np.abs(focused - plain).sum(axis=2) > 90  # a clear change of colour
            outline = 2 * (clip["width"] + clip["height"])
            assert changed.sum() >= 1.2 * outline, (stop, int(changed.sum()), outline)
            assert ring_on_four_sides(changed, stop["w"], stop["h"]), stop
            kinds.add(stop["tag"])
        assert {"A", "BUTTON", "SUMMARY"} <= kinds, kinds


@needs_chromium
def test_inline_math_is_never_cut_on_a_narrow_phone(site):
    """At 320 px every inline formula either fits its line or scrolls in its own box, reachable by Tab."""
    for name, page in each_page(site, NOTEBOOKS, width=320):
        cut = page.evaluate("""() => [...document.querySelectorAll('.bd-article span.math')].filter(s => {
            const m = s.querySelector('mjx-container'); if (!m) return false;
            const fits = m.getBoundingClientRect().right <= s.getBoundingClientRect().right + 1;
            const scrolls = s.scrollWidth > s.clientWidth && getComputedStyle(s).overflowX === 'auto'
                            && s.getAttribute('tabindex') === '0';
            return !(fits || scrolls); }).map(s => s.textContent.slice(0, 40))""")
        assert cut == [], (name, cut)


@needs_chromium
def test_tables_stay_tables_and_every_scroll_box_has_its_own_name(site):
    for name, page in each_page(site, PAGES, width=390):
        roles = page.evaluate("[...document.querySelectorAll('table')].map(t => t.getAttribute('role'))")
        assert all(r in (None, "table") for r in roles), (name, roles)
        names = page.evaluate("[...document.querySelectorAll('[data-scroll-stop]')].map(e => e.getAttribute('aria-label'))")
        assert len(names) == len(set(names)), (name, names)


def test_english_text_is_marked_english_and_the_ui_speaks_zh_tw(site):
    for name in NOTEBOOKS:
        page = html(site, name)
        figures = re.findall(r'<img alt="([^"]*)"([^>]*)src="_images/', page)
        assert all('lang="en"' in rest for _, rest in figures), name
        assert page.count('class="anim-caption"') == len(re.findall(r'class="anim-caption"[^>]*lang="en"', page))
        players = re.findall(r'aria-label="幀(播放器:([^)]*))"', page)
        assert all(re.search(r"[\u4e00-\u9fff]", p) for p in players), (name, players)  # the players' names
    assert "'zh-TW'" in (site / "_static" / "copybutton.js").read_text(encoding="utf-8")
    assert "請啟用 JavaScript" in html(site, "search") and "请启用" not in html(site, "search")
    assert '"enableMenu": false' in html(site, FIRST)  # no English-only MathJax menu


@needs_chromium
def test_a_player_says_each_frame_once(site):
    """While a player plays its caption is not a live region (each frame would cut off the last); when it
    stops (at the end or paused) the frame shown is announced once, and so is each step."""
    watch = """() => { const c = document.querySelector('.anim-caption'); window.said = [];
        new MutationObserver(() => { if (c.getAttribute('aria-live') !== 'off' && c.textContent)
            window.said.push(c.textContent); }).observe(c, {childList: true, characterData: true, subtree: true}); }"""
    with browser() as b:
        page = b.new_page(viewport={"width": 1280, "height": 900})
        page.goto((site / f"{FIRST}.html").as_uri())
        player = page.locator(".animation").first
        player.scroll_into_view_if_needed()
        frames = int(player.locator("input.anim-slider").get_attribute("max")) + 1
        page.evaluate(watch)
        player.locator("button[title='播放']").click()
        page.wait_for_function("window.said.length > 0", timeout=30000)
        page.wait_for_timeout(400)
        said = page.evaluate("window.said")
        assert len(said) == 1 and said[0].startswith(f"{frames}/{frames}:"), said  # the last frame, once
        player.locator("button[title='上一格']").click()
        page.wait_for_timeout(200)
        said = page.evaluate("window.said")
        assert len(said) == 2 and said[1].startswith(f"{frames - 1}/{frames}:"), said
        player.locator("button[title='第一格']").click()
        player.locator("button[title='播放']").click()
        page.wait_for_timeout(500)
        player.locator("button[title='暫停']").click()
        page.wait_for_timeout(300)
        said = page.evaluate("window.said")[3:]  # after the first frame's step: only the paused frame
        assert len(said) == 1 and not said[0].startswith(f"{frames}/"), said


@needs_chromium
def test_a_figure_opens_at_its_own_size_on_a_phone(site):
    """At 390 px a figure keeps its smallest text at 9 px in the page (tests/test_phone.py); a tap opens it at its
    own size in a dialog, where the smallest text is 9 CSS px or more too; Escape closes it, the focus back on the
    figure."""
    with browser() as b:
        page = b.new_page(viewport={"width": 390, "height": 844})
        for name in ("02_joint_angles", "03_static_offset", "06_your_lab_data"):
            page.goto((site / f"{name}.html").as_uri())
            page.wait_for_load_state("load")
            links = page.locator("a.figure-open")
            assert links.count() > 0, name
            for k in range(min(links.count(), 3)):
                link = links.nth(k)
                link.scroll_into_view_if_needed()
                smallest = float(link.locator("img").get_attribute("data-min-text-px"))
                inline = link.locator("img").evaluate("i => i.clientWidth / (i.naturalWidth / 2)")
                link.click()
                big = page.locator("dialog.figure-dialog[open] img")
                big.wait_for(timeout=5000)
                scale = big.evaluate("i => i.clientWidth / (i.naturalWidth / 2)")
                print(f"{name} figure {k}: smallest text {smallest * inline:.1f} px in the page, "
                      f"{smallest * scale:.1f} px opened")
                assert scale * smallest >= 9.0, (name, k, inline, scale, smallest)
                page.keyboard.press("Escape")
                page.wait_for_timeout(150)
                assert page.locator("dialog.figure-dialog[open]").count() == 0
                assert page.evaluate("document.activeElement.classList.contains('figure-open')")


