"""Both sites on a phone (390 px wide, touch): the sidebars open and close from their toggles (a tap, Enter,
Space), a heading chosen in the page's outline is shown below the header, display math wider than the phone says
that it scrolls, nothing fixed sits on the text, and every figure's and player's text is 9 CSS px or more in the
page itself (not only in the dialog a tap opens); and, as at 1280 px (tests/test_book.py), no page asks the network
for anything or raises, and none scrolls sideways.  Each page is opened once, at 390 px, in light mode."""

from __future__ import annotations

import io

import numpy as np
import pytest

from tests.browser import browser, needs_chromium, open_laid_out
from tests.test_book import PAGES, requests_of

PHONE = {"viewport": {"width": 390, "height": 844}, "has_touch": True, "is_mobile": True}
READABLE = 9.0

FIGURES = """() => {
  const out = [];
  for (const img of document.querySelectorAll('img[data-min-text-px]')) {
    const own = parseFloat(img.style.width) || img.naturalWidth / 2;  // the figure at its own size (2x PNG)
    out.push({what: img.alt.slice(0, 50), px: +img.dataset.minTextPx * img.clientWidth / own,
              ratio: img.clientHeight / img.clientWidth, natural: img.naturalHeight / img.naturalWidth});
  }
  for (const player of document.querySelectorAll('.animation[data-text-layout]')) {
    const img = player.querySelector('img');  // a player's frames: 1x at the player's dpi
    out.push({what: 'player ' + (img.alt || '').slice(0, 40),
              px: JSON.parse(player.dataset.textLayout).min_text_px * img.clientWidth / img.naturalWidth,
              ratio: img.clientHeight / img.clientWidth, natural: img.naturalHeight / img.naturalWidth});
  }
  return out;
}"""

WIDE_MATH = """() => [...document.querySelectorAll("div.math, mjx-container[display='true']")]
  .filter(e => e.scrollWidth > e.clientWidth + 1)
  .map(e => { const s = getComputedStyle(e), r = e.getBoundingClientRect();
    return {what: e.textContent.slice(0, 40), overflow: s.overflowX, tab: e.getAttribute('tabindex'),
            hint: e.classList.contains('scrolls-x') && s.backgroundImage.includes('radial-gradient'),
            right: r.right}; })"""

ON_TOP = """() => [...document.querySelectorAll('body *')].filter(e => {
  const s = getComputedStyle(e);
  if (!['fixed', 'sticky'].includes(s.position) || s.display === 'none' || s.visibility === 'hidden'
      || +s.opacity === 0 || e.closest('dialog:not([open])')) return false;
  const r = e.getBoundingClientRect();
  return r.width > 0 && r.height > 0 && r.bottom > 0 && r.top < innerHeight && r.right > 0 && r.left < innerWidth;
}).map(e => ({id: e.id, cls: String(e.className).slice(0, 50), bottom: e.getBoundingClientRect().bottom}))"""

SHOWN = """h => { const r = h.getBoundingClientRect(), at = document.elementFromPoint(r.left + Math.min(r.width / 2, 40),
                                                                         r.top + r.height / 2);
  return r.top >= 0 && r.bottom <= innerHeight && !!at && (h === at || h.contains(at)); }"""


def _gray(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)


def _figures(page, name) -> list:
    problems = []
    for f in page.evaluate(FIGURES):
        if f["px"] < READABLE - 0.01:
            problems.append(f"{name}: {f['what']}: smallest text {f['px']:.1f} px in the page")
        if abs(f["ratio"] - f["natural"]) > 0.02:
            problems.append(f"{name}: {f['what']}: drawn out of proportion")
    if page.evaluate("document.documentElement.scrollWidth") > 391:
        problems.append(f"{name}: the page itself scrolls sideways")
    return problems


def _math(page, name) -> list:
    problems = [f"{name}: formula {m['what']!r} is cut with no sign that it scrolls: {m}"
                for m in page.evaluate(WIDE_MATH)
                if m["overflow"] not in ("auto", "scroll") or m["tab"] != "0" or not m["hint"] or m["right"] > 391]
    return problems


def _shade_shows_what_is_hidden(page) -> None:
    """On the widest formula: its right edge is shaded while more lies to the right, its left edge once scrolled."""
    box = page.evaluate_handle("""() => [...document.querySelectorAll("mjx-container[display='true']")]
        .sort((a, b) => (b.scrollWidth - b.clientWidth) - (a.scrollWidth - a.clientWidth))[0]""").as_element()
    box.scroll_into_view_if_needed()

    def edges():
        g = _gray(box.screenshot())
        band = g[int(g.shape[0] * 0.4):int(g.shape[0] * 0.6)]
        return band[:, :3].max(), band[:, -3:].max()  # the lightest pixel: the background, shaded or not

    left, right = edges()
    assert right < 235 <= left, ("at the start", left, right)
    box.evaluate("e => { e.scrollLeft = e.scrollWidth; }")
    page.wait_for_timeout(100)
    left, right = edges()
    assert left < 235 <= right, ("at the end", left, right)


def _nothing_on_top(page, name) -> list:
    height = page.evaluate("document.documentElement.scrollHeight")
    page.evaluate(f"window.scrollTo(0, {int(height * 0.6)})")
    page.wait_for_timeout(200)
    page.evaluate("window.scrollBy(0, -400)")  # scrolling up is what calls the theme's "back to top" button
    page.wait_for_timeout(700)
    found = [e for e in page.evaluate(ON_TOP) if "bd-header-article" not in e["cls"]]
    problems = [f"{name}: {e} sits on the text" for e in found]
    # the sticky header (the toggles) ends above where a heading jumped to lands
    stuck, padding = page.evaluate("""() => { const h = document.querySelector('.bd-header-article');
        return [h ? parseFloat(getComputedStyle(h).top || 0) + h.offsetHeight : 0,
                parseFloat(getComputedStyle(document.documentElement).scrollPaddingTop)]; }""")
    if stuck > padding + 1:
        problems.append(f"{name}: the header ends {stuck} px down, below where a heading jumped to lands ({padding} px)")
    return problems


def _sidebars(page, name) -> None:
    for side in ("primary", "secondary"):
        dialog = page.locator(f"#pst-{side}-sidebar-modal")
        toggle = page.locator(f".sidebar-toggle.{side}-toggle:visible").first
        label = toggle.get_attribute("aria-label")
        for how in ("tap", "Enter", " "):
            if how == "tap":
                toggle.tap()
            else:
                toggle.focus()
                page.keyboard.press(how)
            page.wait_for_timeout(400)
            assert dialog.evaluate("d => d.open"), (name, side, how)
            box = dialog.bounding_box()
            assert box["x"] >= 0 and box["x"] + box["width"] <= 391, (name, side, how, box)  # on screen
            assert dialog.locator("a:visible").count() > 2, (name, side, how)
            page.keyboard.press("Escape")
            page.wait_for_timeout(300)
            assert not dialog.evaluate("d => d.open"), (name, side, how)
            assert page.evaluate("document.activeElement.getAttribute('aria-label')") == label, (name, side, how)
    # a heading chosen in the outline: the outline closes, the heading is on screen below the header
    page.locator(".sidebar-toggle.secondary-toggle:visible").first.tap()
    page.wait_for_timeout(400)
    link = page.locator("#pst-secondary-sidebar-modal a.nav-link").nth(3)
    target = link.get_attribute("href")
    link.tap()
    page.wait_for_timeout(800)
    assert not page.locator("#pst-secondary-sidebar-modal").evaluate("d => d.open"), name
    heading = page.locator(f"[id='{target.lstrip('#')}'] > :is(h1, h2, h3, h4)").first
    assert heading.evaluate(SHOWN), (name, target, heading.bounding_box())
    # another page, from the site's navigation
    page.locator(".sidebar-toggle.primary-toggle:visible").first.tap()
    page.wait_for_timeout(400)
    other = page.locator("#pst-primary-sidebar-modal a.reference.internal:not(.current)").last
    href = other.get_attribute("href")
    other.tap()
    page.wait_for_url(f"**/{href.split('#')[0]}", timeout=10000)


@needs_chromium
@pytest.mark.parametrize("edition", ["site", "student_site"])
def test_a_phone_navigates_and_reads_every_page(edition, request):
    site = request.getfixturevalue(edition)
    names = [n for n in PAGES if (site / f"{n}.html").is_file()]
    assert len(names) >= 7, names
    problems, shaded = [], False
    with browser() as b:
        page = b.new_context(**PHONE).new_page()
        seen, errors = requests_of(page), []
        page.on("pageerror", lambda e: errors.append(str(e)))
        for k, name in enumerate(names):
            open_laid_out(page, (site / f"{name}.html").as_uri())
            problems += _figures(page, name) + _math(page, name)
            if not shaded and page.evaluate(WIDE_MATH):
                _shade_shows_what_is_hidden(page)
                shaded = True
            problems += _nothing_on_top(page, name)
            if name == names[1]:  # a notebook's page (the first is the landing page)
                _sidebars(page, name)
    assert [u for u in seen if not u.startswith("file:")] == [] and errors == [], (seen, errors)
    assert shaded, "no formula wider than a phone was found: the shade went untested"
    assert problems == [], "\n".join(problems)
