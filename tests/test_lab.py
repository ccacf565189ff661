"""The students' main tool in a real JupyterLab: ``make lab``, the sliders of notebook 01, lib/ in the file browser.

Driven by Playwright through Debian's Chromium (skipped with a message where it is absent).
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lib.given import messages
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


def test_student_edition_lab_prints_a_link_that_works_and_opens_lib_rotations(student_edition, tmp_path):
    """make lab's recipe in a copy of the edition (with build litter: an .egg-info folder): the link it prints
    opens Lab in a browser that has never seen the server (no cookie: the token must be in the link, after
    ``&``, not a second ``?``), at the root, notebook 01 open, no .egg-info listed; lib/rotations.py opens."""
    from lib.given.lab import SECOND_QUERY

    work = tmp_path / "edition"
    shutil.copytree(student_edition, work)
    (work / "hma_hw2_workbook.egg-info").mkdir()
    recipe = re.search(r"^lab: .*\n(?:\t@\$\(if.*\n)?\t@?(.+)$", (work / "Makefile").read_text(), flags=re.M).group(1)
    command = shlex.split(recipe.replace("$(BIN)/python", sys.executable).replace("$(ROOT_FLAG)", ""))
    assert command[1:3] == ["-m", "lib.given.lab"], command
    env = {"PYTHONPATH": str(work)}
    with jupyter_lab(command, work, tmp_path / "lab", env) as _, browser() as b:
        log = tmp_path / "lab" / "lab.log"
        deadline = time.monotonic() + 30
        while "JupyterLab 已啟動" not in log.read_text(encoding="utf-8") and time.monotonic() < deadline:
            time.sleep(0.2)
        text = log.read_text(encoding="utf-8")
        printed = re.search(r"JupyterLab 已啟動.*\n\s+(http\S+)", text)
        assert printed, text[-3000:]
        link = printed.group(1)
        assert "/lab/tree/notebooks/01_rotation_formulas.ipynb?file-browser-path=/&token=" in link, link
        assert not SECOND_QUERY.search(text), [ln for ln in text.splitlines() if SECOND_QUERY.search(ln)]
        page = b.new_context(viewport={"width": 1300, "height": 900}).new_page()  # no cookie of the server's
        visited = []
        page.on("framenavigated", lambda frame: visited.append(frame.url) if frame == page.main_frame else None)
        _open(page, link)
        assert not [u for u in visited if "/login" in u], visited
        listing = set(page.locator(".jp-DirListing-itemName").all_inner_texts())
        assert {"lib", "data", "notebooks", "README.md"} <= listing and not [n for n in listing if "egg-info" in n]
        assert page.locator(".lm-TabBar-tabLabel", has_text="01_rotation_formulas.ipynb").count() == 1
        page.locator(".jp-DirListing-itemName", has_text=re.compile(r"^lib$")).dblclick()
        page.locator(".jp-DirListing-itemName", has_text=re.compile(r"^rotations\.py$")).dblclick()
        editor = page.locator(".jp-FileEditor .cm-content")
        editor.wait_for(timeout=30000)
        assert page.locator(".lm-TabBar-tabLabel", has_text="rotations.py").count() == 1
        assert "lib" in page.locator(".jp-BreadCrumbs").first.inner_text()  # opened from lib/
        first_line = (work / "lib" / "rotations.py").read_text(encoding="utf-8").splitlines()[0]
        page.wait_for_function("line => document.querySelector('.jp-FileEditor .cm-content').innerText.includes(line)",
                               arg=first_line.strip('"'), timeout=20000)


@pytest.mark.parametrize("folder", ["workbook", "edition"])
def test_make_lab_as_root_says_so_and_starts(folder, student_edition):
    """As root (a container) JupyterLab needs --allow-root: make lab adds it and says why, only as root."""
    where = ROOT if folder == "workbook" else student_edition
    run = subprocess.run(["make", "-n", "lab"], cwd=where, capture_output=True, text=True, timeout=60)
    root = os.geteuid() == 0
    assert run.returncode == 0, run.stderr
    said = "running as root" if folder == "workbook" else messages.t("make.root")  # the edition: its language
    assert ("--allow-root" in run.stdout) == root and (said in run.stdout) == root
