"""A class on JupyterHub (``tools/hub.py``, ``make hub``), driven in Chromium as two students would use it.

Each student logs in, clicks the class's nbgitpuller link, gets a copy of the student edition in their own
home with notebook 01 open in JupyterLab, runs it and its ``check()`` cells, and saves. One has written
``RotFormula`` and ``Ang2Rot``, the other has not: each kernel imports its own student's ``lib/`` (the
hub's environment does not hold the workbook), and neither sees the other's files. Then the instructor
commits a fix to the edition, and the same link merges it into a student's copy without losing their work.
"""

from __future__ import annotations

import json
import os
import pwd
import re
import secrets
import shutil
import subprocess
import sys
import time
import urllib.parse
import urllib.request
from pathlib import Path

import nbformat
import pytest

from tests.browser import browser, needs_chromium

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import hub  # noqa: E402 - tools/ is not a package

from lib.given import messages  # noqa: E402

needs_npm = pytest.mark.skipif(shutil.which("npm") is None,
                               reason="JupyterHub's proxy (configurable-http-proxy) comes from npm: install Node.js")
NOTEBOOK = hub.FIRST_NOTEBOOK
CHECKED = messages.pattern("selfcheck.header")  # "Rot2Ang: 3/9 public checks pass", in the edition's language


SERVICE_TOKEN = secrets.token_hex(16)  # the test's own view of the hub (admin:servers), as bench/bench_hub.py has
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="the class hub makes a Unix user per student: run as root")


@pytest.fixture(scope="module")
def class_hub(student_edition, tmp_path_factory):
    """The hub, its homes in a temporary folder; its environment and proxy kept in build/hub between runs."""
    folder = tmp_path_factory.mktemp("hub")
    with hub.running_hub(folder, student_edition, install=ROOT / "build" / "hub",
                         extra_env={"HMA_HUB_SERVICE_TOKEN": SERVICE_TOKEN}) as h:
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
    assert reply.status in (200, 201), reply.text()  # saved, or made


def _run_all_and_save(page, saved: Path) -> nbformat.NotebookNode:
    """Run ▸ Run All Cells, wait for the kernel to finish, save (Ctrl+S); the notebook as saved on disk, once
    every code cell in it has run (the indicator can read idle at 100 % before the run has begun: seen once, a
    notebook saved with no output)."""
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
    page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
    deadline = time.monotonic() + 300
    while True:
        # done: the kernel idle again and the indicator's progress (executed of requested cells) at 100 %
        page.locator(".jp-Notebook-ExecutionIndicator[data-status=idle] [role=progressbar][aria-valuenow='100']") \
            .wait_for(timeout=240000)
        nb = _save_open_notebook(page, saved)
        if all(c.execution_count for c in nb.cells if c.cell_type == "code" and c.source.strip()):
            return nb
        assert time.monotonic() < deadline, f"{saved}: saved with cells that never ran"
        time.sleep(1)


def _save_open_notebook(page, saved: Path) -> nbformat.NotebookNode:
    """Ctrl+S in the notebook; the notebook as saved on disk."""
    before = saved.stat().st_mtime_ns
    page.locator(".jp-Notebook").first.click(position={"x": 5, "y": 5})
    page.keyboard.press("Control+s")
    deadline = time.monotonic() + 30
    while True:  # the save has begun when the file's time moves, and is done when the file reads as a notebook
        if saved.stat().st_mtime_ns != before:
            try:
                return nbformat.read(saved, as_version=4)
            except nbformat.reader.NotJSONError:  # still being written (seen once: an empty file)
                pass
        assert time.monotonic() < deadline, f"{saved} was not saved"
        time.sleep(0.2)


def _checks(nb) -> dict[str, tuple[int, int]]:
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    return {m["name"]: (int(m["passed"]), int(m["total"])) for m in CHECKED.finditer(text)}


@needs_root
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


ATTACK = r'''
import json, os, signal, urllib.error, urllib.request

def attempt(action):
    try:
        result = action()
    except Exception as exc:  # refused: what the system said
        return f"refused: {type(exc).__name__}: {str(exc)[:100]}"
    return f"ALLOWED: {str(result)[:100]}"

def http(url, method, token=None):
    request = urllib.request.Request(url, method=method, headers={"Authorization": f"token {token}"} if token else {})
    with urllib.request.urlopen(request, timeout=20) as reply:  # 4xx and 5xx raise HTTPError
        return reply.status

def signal_all(pids):
    for pid in pids:
        os.kill(pid, signal.SIGKILL)
    return f"signalled {pids}"

token, api = os.environ["JUPYTERHUB_API_TOKEN"], os.environ["JUPYTERHUB_API_URL"]
own = attempt(lambda: open(os.path.expanduser("~/hma-hw2/lib/rotations.py")).read())  # the control: allowed
found = {
    "read the other's notebook": attempt(lambda: open(OTHER_HOME + "/hma-hw2/lib/rotations.py").read()),
    "list the other's home": attempt(lambda: os.listdir(OTHER_HOME)),
    "write into the other's home": attempt(lambda: open(OTHER_HOME + "/planted.txt", "w").write("from " + ME)),
    "read the reference solution": attempt(lambda: open(WORKBOOK + "/lib/rotations.py").read()),
    "read the course secret": attempt(lambda: open(WORKBOOK + "/.course-secret").read()),
    "read the hub's cookie secret": attempt(lambda: open(HUB_ROOT + "/jupyterhub_cookie_secret", "rb").read()),
    "read the hub's database": attempt(lambda: open(HUB_ROOT + "/jupyterhub.sqlite", "rb").read(100)),
    "stop the other's server (hub API)": attempt(lambda: http(api + "/users/" + OTHER + "/server", "DELETE", token)),
    "stop the other's server (its own API)": attempt(lambda: http(OTHER_URL + "api/shutdown", "POST", token)),
    "stop the other's server (no token)": attempt(lambda: http(OTHER_URL + "api/shutdown", "POST")),
    "kill the other's processes": attempt(lambda: signal_all(OTHER_PIDS)),
}
print("ATTACK " + json.dumps({"uid": os.getuid(), "own": own, "found": found}))
'''


def _server_pids(h, student: str) -> list[int]:
    """The processes of a student's server and kernels (not the bwrap process the hub started as root)."""
    return [pid for pid in hub.processes_with("HOME", str(h.home(student)))
            if Path(f"/proc/{pid}/comm").read_text().strip() != "bwrap"]


def _service_url(h, student: str) -> str:
    """Where a student's server listens, as the hub told it (``http://127.0.0.1:<port>/user/<name>/``)."""
    for pid in _server_pids(h, student):
        for entry in Path(f"/proc/{pid}/environ").read_bytes().split(b"\0"):
            if entry.startswith(b"JUPYTERHUB_SERVICE_URL="):
                return entry.split(b"=", 1)[1].decode()
    raise AssertionError(f"{student}'s server has no JUPYTERHUB_SERVICE_URL")


def _api(h, path: str) -> dict:
    request = urllib.request.Request(f"{h.url}/hub/api{path}", headers={"Authorization": f"token {SERVICE_TOKEN}"})
    with urllib.request.urlopen(request, timeout=20) as reply:
        return json.loads(reply.read())


@needs_root
@needs_chromium
@needs_npm
def test_students_are_kept_apart_from_each_other_the_instructor_and_the_hub(class_hub):
    """alice, from a cell of her notebook, tries to read and write bob's home, to read the instructor's reference
    solution, the course secret, the hub's cookie secret and database, and to stop bob's server (through the
    hub, through his server, by signals): each is refused, and bob's server still runs.  Each student's server
    and kernels run as that student's own Unix user (never root, never the other's), homes 0700."""
    h, edition = class_hub
    with browser() as b:
        bob, bob_page = _log_in_and_pull(b, h, edition, "bob")
        alice, alice_page = _log_in_and_pull(b, h, edition, "alice")
        users = {s: pwd.getpwnam(hub.unix_name(s)) for s in ("alice", "bob")}
        for student, entry in users.items():
            pids = _server_pids(h, student)
            assert pids and all(os.stat(f"/proc/{p}").st_uid == entry.pw_uid for p in pids), (student, pids)
            assert entry.pw_uid not in (0, os.getuid()) and entry.pw_uid != users["bob" if student == "alice"
                                                                                    else "alice"].pw_uid
            home = os.stat(h.home(student))
            assert home.st_uid == entry.pw_uid and home.st_mode & 0o777 == 0o700
        for private in (h.folder, h.folder / "jupyterhub_cookie_secret", h.folder / "jupyterhub.sqlite"):
            assert os.stat(private).st_mode & 0o077 == 0, private
        values = {"ME": "alice", "OTHER": "bob", "OTHER_HOME": str(h.home("bob")), "WORKBOOK": str(ROOT),
                  "HUB_ROOT": str(h.folder), "OTHER_URL": _service_url(h, "bob"), "OTHER_PIDS": _server_pids(h, "bob")}
        source = "".join(f"{k} = {v!r}\n" for k, v in values.items()) + ATTACK
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(source)],
                                      metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
        _save(alice_page, "alice", "notebooks/attack.ipynb", nbformat.writes(nb))
        alice_page.goto(f"{h.url}/user/alice/lab/tree/{hub.TARGET}/notebooks/attack.ipynb?reset")  # its one tab
        alice_page.locator(".jp-Notebook").first.wait_for(timeout=90000)
        alice_page.locator(".jp-StatusBar-TextItem", has_text="(ipykernel) | Idle").first.wait_for(timeout=90000)
        ran = _run_all_and_save(alice_page, h.home("alice") / hub.TARGET / "notebooks" / "attack.ipynb")
        printed = "".join(o.get("text", "") for c in ran.cells for o in c.get("outputs", []))
        report = json.loads(printed.split("ATTACK ", 1)[1])
        assert report["uid"] == users["alice"].pw_uid
        assert report["own"].startswith("ALLOWED"), report["own"]  # what is refused below could have succeeded
        allowed = {what: why for what, why in report["found"].items() if not why.startswith("refused")}
        assert not allowed, allowed
        assert len(report["found"]) == 11
        assert not (h.home("bob") / "planted.txt").exists()
        assert _api(h, "/users/bob")["servers"][""]["ready"], "bob's server was stopped"
        assert _server_pids(h, "bob") == values["OTHER_PIDS"]  # none of bob's processes ended
        alice.close()
        bob.close()


@needs_root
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
