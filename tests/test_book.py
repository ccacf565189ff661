"""The HTML book: rendered offline, checked as a reader's browser sees it.

The page checks run headless Chromium (Debian's ``chromium``); they skip with a
message where it is not installed (a student's laptop). ``.ci/run`` installs it,
so CI always runs them. Nothing here installs anything.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = "01_rotation_formulas"  # math, widgets and two players
SECOND = "03_static_offset"  # its index blurb holds Markdown code
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium not found: install Debian's 'chromium' to check the book's pages"
)


@pytest.fixture(scope="module")
def book(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("html")
    pages = [f"notebooks/{name}.ipynb" for name in (PAGE, SECOND)]
    subprocess.run([sys.executable, "tools/render_book.py", "--out", str(out), *pages],
                   cwd=ROOT, check=True, capture_output=True)
    return out


def browse(page: Path, tmp: Path) -> tuple[str, Path]:
    """DOM after the page's scripts ran, and Chromium's net log of the visit."""
    netlog = tmp / "net.json"
    profile = tmp / "profile"
    dom = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync", f"--user-data-dir={profile}",
         f"--log-net-log={netlog}", "--virtual-time-budget=20000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout
    return dom, netlog


def page_requests(netlog: Path) -> list[str]:
    """URLs the page itself asked the network for (Chromium's own background traffic excluded).

    A request made on behalf of a ``file://`` page carries that page in its
    network isolation key; the browser's own requests (update checks, clock) do not.
    """
    log = json.loads(netlog.read_text())
    names = {v: k for k, v in log["constants"]["logEventTypes"].items()}
    urls, page_sources = {}, set()
    for event in log["events"]:
        kind, params, source = names.get(event["type"]), event.get("params", {}), event["source"]["id"]
        if kind == "REQUEST_ALIVE" and "url" in params:
            urls[source] = params["url"]
        if kind == "URL_REQUEST_START_JOB" and "file://" in params.get("network_isolation_key", ""):
            page_sources.add(source)
    return sorted(urls.get(s, "?") for s in page_sources)


def test_page_refers_to_nothing_online(book):
    html = (book / f"{PAGE}.html").read_text(encoding="utf-8")
    external = re.findall(r'<(?:script|link|img|iframe)[^>]+(?:src|href)="(https?:[^"]+)"', html)
    assert external == []
    assert 'src="_static/mathjax/tex-svg-full.js"' in html
    assert (book / "_static" / "mathjax" / "tex-svg-full.js").stat().st_size > 1_000_000
    assert "font-awesome" not in html and "require.min.js" not in html
    assert "Interactive sliders: run this notebook in JupyterLab" in html  # widgets need a kernel
    text = re.sub(r"<[^>]+>", "", html)  # what a reader sees (code highlighting removed)
    assert "from lib.rotations import" not in text  # the setup cell is tagged hide-input
    assert "def rodrigues(n, theta):" in text  # the teaching code stays visible
    index = (book / "index.html").read_text(encoding="utf-8")
    assert index.index(f'href="{PAGE}.html"') < index.index(f'href="{SECOND}.html"')  # in order
    assert "`" not in index and "<code>subcali.c3d</code>" in index  # the blurbs' Markdown is rendered


@needs_chromium
def test_net_log_detects_a_page_that_fetches(tmp_path):
    """The request check itself can fail: a page with a CDN script is caught."""
    leaky = tmp_path / "leaky.html"
    leaky.write_text('<html><head><script src="https://cdn.example.org/x.js"></script></head><body>x</body></html>')
    _, netlog = browse(leaky, tmp_path)
    assert page_requests(netlog) == ["https://cdn.example.org/x.js"]


@needs_chromium
def test_page_renders_offline_in_chromium(book, tmp_path):
    dom, netlog = browse(book / f"{PAGE}.html", tmp_path)
    assert page_requests(netlog) == [], "the page requested something from the network"
    assert dom.count("<mjx-container") > 50, "MathJax did not typeset the math"
    assert "\\begin{bmatrix}" not in dom.split("<body", 1)[1].split("<script", 1)[0]
    assert dom.count('class="anim-slider"') == 2, "the two JS players are missing"
    assert 'src="data:image/png;base64' in dom
