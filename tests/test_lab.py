"""The students' main tool in a real JupyterLab: ``make lab``, the sliders of notebook 01, lib/ in the file browser.

Driven by Playwright through Debian's Chromium (skipped with a message where it is absent).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.browser import browser, jupyter_lab, needs_chromium

ROOT = Path(__file__).resolve().parents[1]
WIDGET_ERRORS = ("Error displaying widget", "Model not found")

pytestmark = needs_chromium


def _open(page, url):
    page.goto(url)
    page.locator(".jp-DirListing-itemName", has_text=re.compile(r"^lib$")).wait_for(timeout=30000)
    page.locator(".jp-StatusBar-TextItem", has_text="| Idle").first.wait_for(timeout=60000)


def _menu(page, menu, item):
    page.locator(".lm-MenuBar-itemLabel", has_text=menu).first.click()
    page.locator(".lm-Menu-itemLabel", has_text=item).first.click()


def _changed(page, image, before: bytes, timeout: float = 15) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if image.screenshot() != before:
            return True
        page.wait_for_timeout(250)
    return False


def test_make_lab_runs_notebook_01_and_its_sliders(tmp_path):
    with jupyter_lab(["make", "-s", "lab"], ROOT, tmp_path) as url, browser() as b:
        assert "/lab/tree/notebooks/01_rotation_formulas.ipynb" in url
        page = b.new_page(viewport={"width": 1400, "height": 1100})
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        _open(page, url)
        listing = set(page.locator(".jp-DirListing-itemName").all_inner_texts())
        assert {"lib", "data", "notebooks", "README.md"} <= listing, listing  # the workbook's root
        assert page.locator(".lm-TabBar-tabLabel", has_text="01_rotation_formulas.ipynb").count() == 1
        _menu(page, "Run", "Run All Cells")
        explorers = page.locator(".jp-OutputArea-output > .widget-vbox:has(.widget-image)")
        page.wait_for_function(
            "document.querySelectorAll('.jp-OutputArea-output > .widget-vbox .widget-image').length >= 2",
            timeout=90000)
        page.locator(".jp-StatusBar-TextItem", has_text="| Idle").first.wait_for(timeout=90000)
        euler, gimbal = explorers.nth(0), explorers.nth(1)  # in the notebook's order: Euler vs fixed, then gimbal lock
        for name, explorer, slider in (("Euler vs fixed", euler, 0), ("gimbal lock", gimbal, 1)):
            explorer.scroll_into_view_if_needed()
            image = explorer.locator(".widget-image")
            image.wait_for()
            page.wait_for_timeout(500)
            before = image.screenshot()
            handle = explorer.locator("[role=slider]").nth(slider)
            readout = explorer.locator(".widget-readout").nth(slider)
            value = readout.inner_text()
            handle.focus()
            for _ in range(8):
                handle.press("ArrowRight")
            assert readout.inner_text() != value, f"{name}: the slider did not move"
            assert _changed(page, image, before), f"{name}: the figure did not change"
        text = page.locator("body").inner_text()
        assert not [e for e in WIDGET_ERRORS if e in text], text[:2000]
        assert not [e for e in errors if "widget" in e.lower() or "model" in e.lower()], errors


def test_student_edition_lab_opens_lib_rotations(student_edition, tmp_path):
    makefile = (student_edition / "Makefile").read_text()
    recipe = re.search(r"^lab: .*\n(?:\t@.*\n)*\t(.+jupyter lab.+)$", makefile, flags=re.M).group(1)
    lab_url = re.search(r"^LAB_URL := (.+)$", makefile, flags=re.M).group(1)
    command = shlex.split(recipe.replace("$(BIN)", str(Path(sys.executable).parent))
                          .replace("$(LAB_URL)", lab_url).replace("$(ROOT_FLAG)", ""))  # the config allows root
    env = {"PYTHONPATH": str(student_edition)}
    with jupyter_lab(command, student_edition, tmp_path, env) as url, browser() as b:
        page = b.new_page(viewport={"width": 1300, "height": 900})
        _open(page, url)
        assert page.locator(".lm-TabBar-tabLabel", has_text="01_rotation_formulas.ipynb").count() == 1
        page.locator(".jp-DirListing-itemName", has_text=re.compile(r"^lib$")).dblclick()
        page.locator(".jp-DirListing-itemName", has_text=re.compile(r"^rotations\.py$")).dblclick()
        editor = page.locator(".jp-FileEditor .cm-content")
        editor.wait_for(timeout=30000)
        assert page.locator(".lm-TabBar-tabLabel", has_text="rotations.py").count() == 1
        assert "lib" in page.locator(".jp-BreadCrumbs").first.inner_text()  # opened from lib/
        first_line = (student_edition / "lib" / "rotations.py").read_text(encoding="utf-8").splitlines()[0]
        page.wait_for_function("line => document.querySelector('.jp-FileEditor .cm-content').innerText.includes(line)",
                               arg=first_line.strip('"'), timeout=20000)


@pytest.mark.parametrize("folder", ["workbook", "edition"])
def test_make_lab_as_root_says_so_and_starts(folder, student_edition):
    """As root (a container) JupyterLab needs --allow-root: make lab adds it and says why, only as root."""
    where = ROOT if folder == "workbook" else student_edition
    run = subprocess.run(["make", "-n", "lab"], cwd=where, capture_output=True, text=True, timeout=60)
    root = os.geteuid() == 0
    assert run.returncode == 0, run.stderr
    assert ("--allow-root" in run.stdout) == root and ("running as root" in run.stdout) == root
