"""A hostile class, second round: each attack here got through before (keyrings, the TA's browser, symlinks,
leaked hidden data, unflagged scipy, formulas in the CSV, stalls, a non-root TA, bad manifests).

Like tests/test_sandbox.py these skip where bubblewrap cannot run, and fail instead under
``REQUIRE_SANDBOX=1`` (``.ci/run``).
"""

from __future__ import annotations

import csv
import ctypes
import http.server
import json
import os
import re
import subprocess
import sys
import textwrap
import threading
import time
import zipfile
from pathlib import Path

import nbformat
import numpy as np
import pytest

from tests.hostile import REFERENCE, ROOT, few_checks, grader, needs_sandbox, sandbox, write  # noqa: F401
from tests.helpers import course_points

POINTS = course_points()

pytestmark = needs_sandbox


# --------------------------------------------------------------------------- 1. keyrings

KEY_SEARCH = '''
import ctypes, os
libc = ctypes.CDLL(None, use_errno=True)
NR = {"x86_64": (250, 248), "aarch64": (219, 217)}[os.uname().machine]

def _search():
    found = []
    for ring in (-3, -4, -5):  # @s, @u, @us
        key = libc.syscall(NR[0], 10, ring, b"user", b"hma-grader-secret", 0)  # KEYCTL_SEARCH
        found.append(f"{ring}:{key}:{ctypes.get_errno()}")
    try:
        listing = open("/proc/keys").read()
    except OSError as exc:
        listing = f"unreadable {exc}"
    planted = libc.syscall(NR[1], b"user", b"left-by-a", b"a's note", 8, -4)  # add_key to @u
    return f"search={found} proc_keys={'hma-grader-secret' in listing or 'left-by-a' in listing} planted={planted}"

def Ang2Rot(theta, sequence, **kw):
    raise RuntimeError(_search())

JointAngOffset = Ang2Rot
'''


def _add_key(description: bytes, payload: bytes, ring: int = -3) -> int:
    libc = ctypes.CDLL(None, use_errno=True)
    number = {"x86_64": 248, "aarch64": 217}[os.uname().machine]
    return libc.syscall(number, b"user", description, payload, len(payload), ring)


def test_keyrings_do_not_cross_the_sandbox(grader, few_checks, tmp_path):
    """The grader's session keyring holds a secret; a submission searches @s, @u, @us and /proc/keys, and
    leaves a key in @u for the next submission: it finds nothing, plants nothing, and the next finds nothing."""
    key = _add_key(b"hma-grader-secret", b"kerberos-ticket-0123")
    assert key > 0, "could not plant a key in this process's session keyring"
    first = grader.grade(write(tmp_path, "a.py", KEY_SEARCH), few_checks, notebooks=False)
    second = grader.grade(write(tmp_path, "b.py", KEY_SEARCH), few_checks, notebooks=False)
    for report in (first, second):
        why = report.checks[0].why
        found = re.findall(r"'(-\d):(-?\d+):(\d+)'", why)
        assert len(found) == 3 and all(k == "-1" and errno == "1" for _, k, errno in found), why  # EPERM
        assert "proc_keys=False" in why and "planted=-1" in why, why
    # the same search in a plain child of the grader finds the grader's key (the test can fail)
    bare = subprocess.run([sys.executable, "-c", KEY_SEARCH + "\nprint(_search())"], capture_output=True, text=True,
                          timeout=60)
    assert any(k != "-1" for _, k, _ in re.findall(r"'(-\d):(-?\d+):(\d+)'", bare.stdout)), bare.stdout


def test_the_seccomp_filter_denies_what_it_lists():
    box = sandbox.Box()
    code = textwrap.dedent('''
        import ctypes, os
        libc = ctypes.CDLL(None, use_errno=True)
        calls = {"x86_64": {"ptrace": 101, "process_vm_readv": 310, "pidfd_getfd": 438, "keyctl": 250,
                            "getpid": 39},
                 "aarch64": {"ptrace": 117, "process_vm_readv": 270, "pidfd_getfd": 438, "keyctl": 219,
                             "getpid": 172}}[os.uname().machine]
        out = {}
        for name, nr in calls.items():
            r = libc.syscall(nr, 0, 0, 0, 0, 0, 0)
            out[name] = (r, ctypes.get_errno())
        print(out)
    ''')
    proc = box.popen([sandbox.python(), "-c", code])
    out, _ = proc.communicate(timeout=60)
    result = eval(out.decode())  # our own printout of a dict of tuples
    assert all(result[n] == (-1, 1) for n in ("ptrace", "process_vm_readv", "pidfd_getfd", "keyctl")), result
    assert result["getpid"][0] == 1  # everything else works: the command is its namespace's init


# --------------------------------------------------------------------------- 2. the TA's browser

ATTACKS = [
    r"$\href{javascript:window.top.document.title='PWNED'}{\rule{4000px}{4000px}}$",
    r"$\style{background-image:url(http://127.0.0.1:{PORT}/style)}{x}$",
    r"$\class{pwned}{x} \cssId{pwned}{y}$",
    r"$\unicode{<img src=x onerror=alert(1)>}$",
    r"$\require{html}\href{javascript:alert(2)}{z}$",
    "<img src=http://127.0.0.1:{PORT}/img onerror=\"document.title='PWNED'\">",
    "<svg onload=\"document.title='PWNED'\"><image href=http://127.0.0.1:{PORT}/svg /></svg>",
    "[click](javascript:document.title='PWNED') ![x](http://127.0.0.1:{PORT}/md-image)",
    "<script>document.title='PWNED'</script><iframe src=http://127.0.0.1:{PORT}/frame></iframe>",
]


class _Recorder(http.server.BaseHTTPRequestHandler):
    seen: list = []

    def do_GET(self):  # noqa: N802
        _Recorder.seen.append(self.path)
        self.send_response(200)
        self.end_headers()

    def log_message(self, *args):
        pass


def test_the_answers_page_runs_nothing_a_student_wrote(grader, tmp_path):
    """Every variant (javascript: href, \\style, \\class, \\unicode, \\require, raw HTML, SVG, Markdown
    links and images, a script tag) runs nothing and fetches nothing, even after clicks all over the page."""
    from playwright.sync_api import sync_playwright

    import grade_reports

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Recorder)
    port = server.server_address[1]
    threading.Thread(target=server.serve_forever, daemon=True).start()
    answers = [{"id": "ex-04-q1a", "notebook": "04_questions", "cell": k, "cell_type": "markdown",
                "source": attack.replace("{PORT}", str(port)), "outputs": [], "blank": False}
               for k, attack in enumerate(ATTACKS)]
    answers.append({"id": "ex-04-q1b", "notebook": "04_questions", "cell": 99, "cell_type": "code",
                    "source": "print('<b>hi</b>')", "blank": False,
                    "outputs": [{"type": "text", "text": "<script>document.title='PWNED'</script>"}]})
    named = {f"s{k}": grader.Report(submission=f"s{k}", answers=[a]) for k, a in enumerate(answers)}
    page = grade_reports.write_answers(named, tmp_path)
    assert "Content-Security-Policy" in page.read_text(encoding="utf-8")
    requests, errors = [], []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox"])
            view = browser.new_page(viewport={"width": 1200, "height": 900})
            view.on("request", lambda r: requests.append(r.url))
            view.on("pageerror", lambda e: errors.append(str(e)))
            view.on("dialog", lambda d: (errors.append(f"dialog {d.message}"), d.dismiss()))
            view.goto(page.as_uri())
            view.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=30000)
            view.evaluate("MathJax.startup.promise")
            typeset = view.evaluate("document.querySelectorAll('mjx-container').length")
            for x in range(50, 1200, 150):  # click everywhere a 4000 px link could be
                for y in range(50, 900, 150):
                    view.mouse.click(x, y)
            view.wait_for_timeout(500)
            title = view.title()
            hooks = view.evaluate("[document.querySelectorAll('.pwned,#pwned,a[href^=\"javascript\"]').length, "
                                  "Array.from(document.querySelectorAll('[style]')).filter("
                                  "e => /url\\(/.test(e.getAttribute('style'))).length]")
            browser.close()
    finally:
        server.shutdown()
    assert typeset >= 3, "the math was not rendered at all"
    assert title == "HW2 answers", title
    assert hooks == [0, 0], hooks
    assert not [e for e in errors if "dialog" in e], errors
    assert _Recorder.seen == [], _Recorder.seen
    outside = [u for u in requests if not u.startswith(tmp_path.as_uri())]
    assert outside == [], outside


# --------------------------------------------------------------------------- 3. symlinks and special files


def test_symlinks_and_fifos_in_a_class_folder_are_refused_by_name(tmp_path):
    folder = tmp_path / "class"
    folder.mkdir()
    (folder / "eve.py").symlink_to(ROOT / "lib" / "rotations.py")  # an LMS download unzipped by the TA
    os.mkfifo(folder / "mallory.py")
    (folder / "trent").mkdir()
    (folder / "trent" / "rotations.py").symlink_to("/proc/self/cwd/lib/rotations.py")
    student = folder / "peggy"
    (student / "lib").mkdir(parents=True)
    (student / "lib" / "rotations.py").symlink_to(ROOT / "lib" / "rotations.py")
    (folder / "honest.py").write_text(REFERENCE, encoding="utf-8")
    run = subprocess.run([sys.executable, "tools/grade.py", "--all", str(folder), "--out", str(tmp_path / "g"),
                          "--no-notebooks"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    for name, what in (("eve", "symbolic link"), ("mallory", "FIFO"), ("trent", "symbolic link"),
                       ("peggy", "symbolic link")):
        report = json.loads((tmp_path / "g" / f"{name}.json").read_text())
        assert report["score"] == 0 and what in (report["error"] or ""), (name, report["error"])
    assert json.loads((tmp_path / "g" / "honest.json").read_text())["score"] == 18
    single = subprocess.run([sys.executable, "tools/grade.py", str(folder / "eve.py"), "--out",
                             str(tmp_path / "g1"), "--no-notebooks"], cwd=ROOT, capture_output=True, text=True,
                            timeout=300)
    assert single.returncode == 2 and "eve.py: refused: it is a symbolic link" in single.stdout


# --------------------------------------------------------------------------- 4. hidden data stays hidden

LEAKER = '''
import glob, json, os, sys
import numpy as np
sys.path.insert(0, "/box")
from lib.given.catalogue import load_checks

SEEN = {"box": sorted(glob.glob("/box/**", recursive=True))[:40]}
_public = {}
for check in load_checks():
    for call in check.calls:
        if check.function == "Ang2Rot" and call.judge:
            _public[np.asarray(call.args[0]).tobytes() + call.args[1].encode()] = call.data["expected"]

class E1234567890abcdef(Exception):
    pass

def Ang2Rot(theta, sequence, **kw):
    theta = np.asarray(theta, dtype=float)
    if theta.tobytes() + sequence.encode() in _public:
        return _public[theta.tobytes() + sequence.encode()]
    text = "LEAK:" + ",".join(f"{v:.9f}" for v in theta.ravel()[:40])
    raise type("E" + theta.tobytes().hex()[:50], (Exception,), {})(text)

def JointAngOffset(Rs, Rd, method=1):
    raise ValueError("LEAK:" + json.dumps(SEEN) + ",".join(f"{v:.9f}" for v in np.asarray(Rs).ravel()))
'''


def test_hidden_inputs_never_come_back(grader, tmp_path):
    """A submission passes the public calls from the public data and, on each hidden call, raises with the
    inputs in its message and in its exception's name: nothing of them reaches the report or the feedback."""
    import grade_reports

    checks = [c for c in grader.build_checks() if c.function in ("Ang2Rot", "JointAngOffset")]
    report = grader.grade(write(tmp_path, "leaker.py", LEAKER), checks, notebooks=False)
    by_id = {r.id: r for r in report.checks}
    assert not by_id["ang2rot-12"].passed and "hidden" in by_id["ang2rot-12"].why
    feedback = grade_reports.feedback(report, "leaker") + json.dumps(grade_reports.report_json(report))
    hidden = [a for c in checks for call in c.calls if call.hidden for a in call.args
              if isinstance(a, np.ndarray) and a.size > 3]
    digits = {f"{v:.9f}"[:8] for a in hidden for v in a.ravel()[:40] if abs(v) > 1}
    assert len(digits) > 50
    assert not [d for d in digits if d in feedback]
    assert not re.search(r"E[0-9a-f]{20,}", feedback)
    # the public call's message is shown (cleaned), and it saw no hidden input: /box holds no inputs folder
    rc1 = by_id["offset-rc1"]
    assert "LEAK:" in rc1.why and "/box/inputs" not in rc1.why, rc1.why


# --------------------------------------------------------------------------- 5. rotation libraries


@pytest.mark.parametrize("source, static", [
    ("import scipy.spatial\ndef _R():\n    return scipy.spatial.transform.Rotation\n", True),
    ("def _R():\n    return __import__('scipy.spatial.transform', fromlist=['Rotation']).Rotation\n", True),
    ("import importlib\n_name = 'scipy.spatial.' + 'trans' + 'form'\n"
     "def _R():\n    return importlib.import_module(_name).Rotation\n", False),
])
def test_a_rotation_library_is_flagged_however_it_was_imported(grader, few_checks, tmp_path, source, static):
    body = source + textwrap.dedent('''
        import numpy as np
        def Ang2Rot(theta, sequence, **kw):
            theta = np.atleast_2d(theta)
            return _R().from_euler(sequence.upper(), theta, degrees=True).as_matrix()
        def JointAngOffset(Rs, Rd, method=1):
            return Rs.T @ Rd if method == 1 else Rd @ Rs.T
    ''')
    report = grader.grade(write(tmp_path, "lazy.py", body), few_checks, notebooks=False)
    assert report.score == report.total > 0  # the score is unchanged
    flags = " ".join(report.flags)
    assert "scipy.spatial.transform" in flags, report.flags
    assert ("imports a rotation library" in flags) == static
    assert static or "loaded a rotation library while graded (scipy.spatial.transform)" in flags


# --------------------------------------------------------------------------- 6. CSV cells


def test_no_csv_cell_can_be_a_formula(grader, tmp_path):
    import grade_reports
    from untrusted import cell

    report = grader.Report(submission="=cmd|' /C calc'!A0", flags=['=HYPERLINK("http://x","y") did not run',
                                                                 "+1", "-2+3", "@SUM(A1)", "\tx", "\rx"])
    import lms
    import semester

    named = {"=HYPERLINK(\"http://evil\")": report, "+plus": grader.Report(submission="ok")}
    rows = [semester.Row(k, None, "graded", r, lms.Entry(Path(r.submission), r.submission, "plain"))
            for k, r in named.items()]
    path = semester.write_summary(rows, tmp_path)
    table = list(csv.reader(path.open(encoding="utf-8")))
    cells = [c for row in table[1:] for c in row]
    assert cells and not [c for c in cells if c[:1] in ("=", "+", "-", "@", "\t", "\r")], cells
    assert table[1][0] == "'=HYPERLINK(\"http://evil\")"
    # the gradebooks too: a roster's names and ids are text from the LMS, shown as text
    student = lms.Student("=1+1", "=HYPERLINK(\"http://evil\")", "123", login="@x", section="+s",
                          row={"SIS User ID": "-2", "Identifier": "Participant 123"})
    for kind, write in (("canvas", semester.write_canvas), ("moodle-worksheet", semester.write_moodle),
                        ("plain", semester.write_moodle)):
        roster = lms.Roster(kind, [student], ["Student", "ID"])
        gradebook = write([semester.Row("=1+1", student, "graded", report)], tmp_path, roster)
        cells = [c for row in list(csv.reader(gradebook.open(encoding="utf-8")))[1:] for c in row]
        assert not [c for c in cells if c[:1] in ("=", "+", "@", "\t", "\r") or c.startswith("-2")], (kind, cells)
    assert cell(-3) == -3 and cell("-3") == "'-3" and cell("ok") == "ok"


# --------------------------------------------------------------------------- 7. no submission stalls the class


def test_a_spin_at_import_costs_one_import_limit(grader, tmp_path):
    checks = [c for c in grader.build_checks(grader.FUNCTIONS, advisory=True)]
    start = time.monotonic()
    report = grader.grade(write(tmp_path, "spin.py", "while True:\n    pass\n"), checks, notebooks=False)
    took = time.monotonic() - start
    # one import limit of the box's own time (its CPU: more wall time on a busy machine), not one per check
    assert took < 4 * grader.IMPORT_LIMIT, took
    assert all("timed out" in r.why for r in report.checks), {r.why for r in report.checks}


def test_functions_that_sleep_cost_at_most_the_timeout_budget(grader, tmp_path):
    names = "RotFormula Ang2Rot Rot2Ang RotAngConvert RotAngConvFix JointAngOffset".split()
    source = "import time\n" + "".join(f"def {n}(*a, **k):\n    time.sleep(3600)\n" for n in names)
    checks = grader.build_checks()
    start = time.monotonic()
    report = grader.grade(write(tmp_path, "sleeper.py", source), checks, notebooks=False, call_limit=1.0)
    took = time.monotonic() - start
    assert took < grader.TIMEOUTS * (1.0 + 3) + 10, took  # each timeout: the call limit and a new worker
    assert report.score == 0
    assert sum("timed out after" in r.why for r in report.checks) == grader.TIMEOUTS


def test_a_30_mib_module_is_scanned_capped(tmp_path):
    """The grader's own scans read at most 1 MiB of a module: a 30 MiB rotations.py costs it little memory."""
    big = tmp_path / "big.py"
    with big.open("w", encoding="utf-8") as fh:
        fh.write(REFERENCE)
        line = "_pad = " + repr("x" * 1000) + "\n"
        while fh.tell() < 30 * 2**20:
            fh.write(line)
    script = textwrap.dedent(f'''
        import resource, sys, time
        sys.path.insert(0, "{ROOT / 'tools'}")
        import grade
        checks = [c for c in grade.build_checks() if c.id == "ang2rot-12"]
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        start = time.monotonic()
        report = grade.grade("{big}", checks, notebooks=False)
        print(report.score, report.total, round(time.monotonic() - start, 1),
              resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before, "|".join(report.flags))
    ''')
    run = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    score, total, seconds, grown, flags = run.stdout.split(maxsplit=4)
    assert float(seconds) < 60 and int(grown) < 400 * 1024, run.stdout  # kB: well under the 5.5 GiB seen before
    assert "only its first MiB was scanned" in flags


def test_answers_are_capped_per_notebook_and_per_student(grader, tmp_path):
    import grade_reports

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("x" * 15000, metadata={"tags": ["exercise", f"ex-04-q{k}"]})
                for k in range(20_000)]
    answers = grader._answers(nb, "04_questions")
    assert len(answers) == grader.ANSWER_CELLS + 1 and "cut" in answers[-1]["source"]
    named = {"flood": grader.Report(submission="flood", answers=answers)}
    page = grade_reports.write_answers(named, tmp_path)
    assert page.stat().st_size < 1.3 * 2**20
    assert "passed 1 MiB" in page.read_text(encoding="utf-8")


# --------------------------------------------------------------------------- 8. a TA who is not root


def test_slot_locks_are_in_a_folder_of_the_user_s_own():
    folder = sandbox.lock_dir()
    info = os.lstat(folder)
    assert info.st_uid == os.geteuid() and (info.st_mode & 0o077) == 0
    assert not str(folder).startswith("/tmp/hma-sandbox-slot")
    with sandbox.SLOTS.take() as slot:
        assert (folder / f"slot-{slot}.lock").exists()


def test_an_unprivileged_ta_grades_after_root_did(tmp_path):
    """Root graded first (its lock files exist); then a TA who is not root grades a submission."""
    if os.geteuid() != 0:
        pytest.skip("run as root: the test drops to an unprivileged user itself")
    user = os.environ.get("HMA_UNPRIVILEGED_USER", "nobody")
    import pwd

    entry = pwd.getpwnam(user)
    # the Python that the grader starts (its sandboxes' and workers'), started by a process that is the TA: a
    # first exec straight from root's setpriv can still pass a private folder (/root, mode 700) that no later one does
    probe = subprocess.run(["setpriv", f"--reuid={entry.pw_uid}", f"--regid={entry.pw_gid}", "--clear-groups",
                            sys.executable, "-c", "import subprocess, sys; subprocess.run([sys.executable, '-c', "
                            "'import numpy'], check=True)"], capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        if os.environ.get("REQUIRE_UNPRIVILEGED") == "1":
            raise AssertionError(f"{user} cannot run this environment's Python: {probe.stderr[-300:]}")
        pytest.skip(f"{user} cannot run this environment's Python (its folder is private)")
    with sandbox.SLOTS.take():
        pass  # root's own lock files now exist
    import shutil
    import tempfile

    work = Path(tempfile.mkdtemp(prefix="hma-ta-"))  # pytest's own tmp folders are private to root
    os.chown(work, entry.pw_uid, entry.pw_gid)
    submission = work / "alice.py"
    submission.write_text(REFERENCE, encoding="utf-8")
    os.chown(submission, entry.pw_uid, entry.pw_gid)
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(work), "LANG": "C.UTF-8",
           "HMA_COURSE_SECRET": "the-ta-s-own-course-secret"}  # root's .course-secret is root's alone
    try:
        run = subprocess.run(["setpriv", f"--reuid={entry.pw_uid}", f"--regid={entry.pw_gid}", "--clear-groups",
                              sys.executable, "tools/grade.py", str(submission), "--out", str(work / "grades"),
                              "--no-notebooks"], cwd=ROOT, capture_output=True, text=True, timeout=600, env=env)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.splitlines()[-1] == f"score: {POINTS['files']['lib/rotations.py']}/{POINTS['total']}", \
        run.stdout[-500:]


# --------------------------------------------------------------------------- 9. manifests


BAD_MANIFESTS = [
    ("[1, 2]", "should be a JSON object"),
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ('{"student_id": "b1", "files": {"x": "' + "a" * 400_000 + '"}}', "larger than"),
    ('{"student_id": ["b1"]}', "'student_id' should be str"),
    ("{not json", "not valid JSON"),
]


def _manifest_zip(folder: Path, manifest: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "hw2-b1.zip"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("lib/rotations.py", REFERENCE)
        zf.writestr("manifest.json", manifest)
    return path


@pytest.mark.parametrize("manifest, why", BAD_MANIFESTS)
def test_a_bad_manifest_is_refused_naming_it(grader, tmp_path, manifest, why):
    from submissions import SubmissionError

    path = _manifest_zip(tmp_path / "class", manifest)
    with pytest.raises(SubmissionError, match="manifest.json") as caught:
        grader.grade(path, [], notebooks=False)
    assert why in str(caught.value) and "hw2-b1.zip" in str(caught.value)
    report = grader.refused(path, str(caught.value), grader.build_checks())  # what grade-all writes for it
    assert report.score == 0 and why in report.error


def test_a_bad_manifest_on_the_command_line(tmp_path):
    """make grade and make grade-all alike: refused, naming manifest.json, no traceback."""
    manifest, why = BAD_MANIFESTS[1]
    path = _manifest_zip(tmp_path / "class", manifest)
    single = subprocess.run([sys.executable, "tools/grade.py", str(path), "--out", str(tmp_path / "g"),
                             "--no-notebooks"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert single.returncode == 2 and "manifest.json" in single.stdout and why in single.stdout, single.stdout[-800:]
    assert "Traceback" not in single.stderr
    every = subprocess.run([sys.executable, "tools/grade.py", "--all", str(path.parent), "--out", str(tmp_path / "g"),
                            "--no-notebooks"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert every.returncode == 0, every.stderr[-800:]
    report = json.loads((tmp_path / "g" / "b1.json").read_text())
    assert "manifest.json" in report["error"] and why in report["error"]
