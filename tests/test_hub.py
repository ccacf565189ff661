"""A class on JupyterHub (``tools/hub.py``, ``make hub``), driven in Chromium as two students would use it.

Each student logs in, clicks the class's nbgitpuller link, gets a copy of the student edition in their own
home with notebook 01 open in JupyterLab, runs it and its ``check()`` cells, and saves. One has written
``RotFormula`` and ``Ang2Rot``, the other has not: each kernel imports its own student's ``lib/`` (the
hub's environment does not hold the workbook), and neither sees the other's files. Then the instructor
commits a fix to the edition, and the same link merges it into a student's copy without losing their work.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import time
import urllib.parse
from pathlib import Path

import nbformat
import pytest

from tests.browser import browser, needs_chromium

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import hub  # noqa: E402 - tools/ is not a package

needs_npm = pytest.mark.skipif(shutil.which("npm") is None,
                               reason="JupyterHub's proxy (configurable-http-proxy) comes from npm: install Node.js")
NOTEBOOK = hub.FIRST_NOTEBOOK
CHECKED = re.compile(r"^(RotFormula|Ang2Rot|Rot2Ang): (\d+)/(\d+) public checks pass", flags=re.M)


@pytest.fixture(scope="module")
def class_hub(student_edition, tmp_path_factory):
    """The hub, its homes in a temporary folder; its environment and proxy kept in build/hub between runs."""
    folder = tmp_path_factory.mktemp("hub")
    with hub.running_hub(folder, student_edition, install=ROOT / "build" / "hub") as h:
        yield h, student_edition
    assert hub.students_processes(folder) == [], "a student's server or kernel outlived the hub"


def _log_in_and_pull(browser_, h, edition, student):
    """A student's browser: log in, follow the nbgitpuller link, wait for notebook 01 and its idle kernel."""
    context = browser_.new_context(viewport={"width": 1300, "height": 900})
    page = context.new_page()
    link = hub.pull_link(h.url, edition)
    page.goto(f"{h.url}/hub/login?next={urllib.parse.quote(link.removeprefix(h.url))}")
    page.fill("#username_input", student)
    page.fill("#password_input", h.password)
    page.click("#login_submit")
    page.locator(".jp-Notebook").first.wait_for(timeout=150000)
    assert page.url.endswith(f"/user/{student}/lab/tree/{hub.TARGET}/notebooks/{NOTEBOOK}"), page.url
    # the kernel has started (the notebook's execution indicator says "idle" already before it has one)
    page.locator(".jp-StatusBar-TextItem", has_text="(ipykernel) | Idle").first.wait_for(timeout=90000)
    return context, page


def _save(page, student: str, name: str, content: str) -> None:
    """Write a file of the student's copy through the Jupyter server, as JupyterLab's editor saves it."""
    xsrf = next(c["value"] for c in page.context.cookies()
                if c["name"] == "_xsrf" and c["path"].startswith(f"/user/{student}"))
    reply = page.request.put(page.url.split("/lab/")[0] + f"/api/contents/{hub.TARGET}/{name}",
                             data=json.dumps({"type": "file", "format": "text", "content": content}),
                             headers={"X-XSRFToken": xsrf, "Content-Type": "application/json"})
    assert reply.status == 200, reply.text()


def _run_all_and_save(page, saved: Path) -> nbformat.NotebookNode:
    """Run ▸ Run All Cells, wait for the kernel to finish, save (Ctrl+S); the notebook as saved on disk."""
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
    page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
    # done: the kernel idle again and the indicator's progress (executed of requested cells) at 100 %
    page.locator(".jp-Notebook-ExecutionIndicator[data-status=idle] [role=progressbar][aria-valuenow='100']") \
        .wait_for(timeout=240000)
    before = saved.stat().st_mtime_ns
    page.locator(".jp-Notebook").first.click(position={"x": 5, "y": 5})
    page.keyboard.press("Control+s")
    deadline = time.monotonic() + 30
    while saved.stat().st_mtime_ns == before and time.monotonic() < deadline:
        time.sleep(0.2)
    assert saved.stat().st_mtime_ns != before, f"{saved} was not saved"
    return nbformat.read(saved, as_version=4)


def _checks(nb) -> dict[str, tuple[int, int]]:
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    return {m[1]: (int(m[2]), int(m[3])) for m in CHECKED.finditer(text)}


@needs_chromium
@needs_npm
def test_two_students_on_the_hub_each_with_their_own_work(class_hub):
    h, edition = class_hub
    solution = (ROOT / "lib" / "rotations.py").read_text(encoding="utf-8")
    stub = (edition / "lib" / "rotations.py").read_text(encoding="utf-8")
    copy = {s: h.home(s) / hub.TARGET for s in ("alice", "bob")}
    with browser() as b:
        alice, alice_page = _log_in_and_pull(b, h, edition, "alice")
        _save(alice_page, "alice", "lib/rotations.py", solution)  # alice has done exercise 1.1 and 2.1
        alice_nb = _run_all_and_save(alice_page, copy["alice"] / "notebooks" / NOTEBOOK)
        bob, bob_page = _log_in_and_pull(b, h, edition, "bob")
        bob_nb = _run_all_and_save(bob_page, copy["bob"] / "notebooks" / NOTEBOOK)

        alice_checks, bob_checks = _checks(alice_nb), _checks(bob_nb)
        assert {"RotFormula", "Ang2Rot"} <= alice_checks.keys(), alice_checks
        assert all(passed == total > 0 for passed, total in alice_checks.values()), alice_checks
        assert bob_checks["RotFormula"][0] == 0 < bob_checks["RotFormula"][1], bob_checks  # his stub, not hers
        errors = [o["ename"] for c in alice_nb.cells for o in c.get("outputs", []) if o["output_type"] == "error"]
        assert errors == [], errors  # the whole notebook ran, from notebooks/, with nothing installed
        assert (copy["alice"] / "lib" / "rotations.py").read_text(encoding="utf-8") == solution
        assert (copy["bob"] / "lib" / "rotations.py").read_text(encoding="utf-8") == stub
        assert _checks(nbformat.read(copy["bob"] / "notebooks" / NOTEBOOK, as_version=4)) == bob_checks

        # the instructor fixes the edition (as make student does: one more commit); alice's link merges it
        readme = edition / "README.md"
        readme.write_text(readme.read_text(encoding="utf-8") + "\nFix: a note added after the start.\n",
                          encoding="utf-8")
        subprocess.run(["git", "commit", "-qam", "A fix"], cwd=edition, check=True, capture_output=True,
                       env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@localhost", "GIT_COMMITTER_NAME": "t",
                            "GIT_COMMITTER_EMAIL": "t@localhost", "PATH": "/usr/bin:/bin"})
        alice_page.goto(hub.pull_link(h.url, edition))
        alice_page.locator(".jp-Notebook").first.wait_for(timeout=90000)
        assert "a note added after the start" in (copy["alice"] / "README.md").read_text(encoding="utf-8")
        assert (copy["alice"] / "lib" / "rotations.py").read_text(encoding="utf-8") == solution  # kept
        assert _checks(nbformat.read(copy["alice"] / "notebooks" / NOTEBOOK, as_version=4)) == alice_checks
        assert "a note added" not in (copy["bob"] / "README.md").read_text(encoding="utf-8")  # until bob clicks
        alice.close()
        bob.close()


def test_hub_says_what_is_wrong_before_installing(tmp_path):
    """A port in use, or an edition that is not a git repository: one clear line, nothing installed."""
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(SystemExit, match=f"port {port} is in use"):
            with hub.running_hub(tmp_path / "hub", tmp_path, port=port):
                pass
    assert not (tmp_path / "hub").exists()
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "hub.py"), "--edition", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode != 0 and "is not a git repository: run make student first" in run.stderr


def test_make_hub_starts_the_class_hub():
    run = subprocess.run(["make", "-n", "hub", "PORT=8765"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "tools/make_student.py --out build/student" in run.stdout and "tools/hub.py --port 8765" in run.stdout
