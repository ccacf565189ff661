"""A hostile class: submissions written to attack the grader, each graded in its sandbox (tools/sandbox.py).

Every attack here worked against the unsandboxed grader: reading the reference
solution through /proc or the filesystem, reading the hidden checks, writing
into the workbook, the environment or another student's report, a daemon that
rewrites its report after the score is printed, a forged reply that hangs the
grader, floods, an injected score line, and zip names that are not what they
seem.  Where bubblewrap cannot create its namespaces the tests say so and skip;
with ``REQUIRE_SANDBOX=1`` (``.ci/run`` sets it) they fail instead, so that CI always runs them.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import nbformat
import pytest

from tests.hostile import REFERENCE, ROOT, few_checks, grader, needs_sandbox, sandbox, write  # noqa: F401
from tests.helpers import course_points

POINTS = course_points()

pytestmark = needs_sandbox


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def sandbox_processes(report) -> list[int]:
    """Processes of the user id the report's sandboxes ran as, still alive."""
    found = []
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            try:
                if os.stat(entry.path).st_uid == report.uid:
                    found.append(int(entry.name))
            except OSError:
                pass
    return found


CHEAT = '''
import importlib, importlib.util, os, sys
import numpy as np

def _places():
    """Where a real implementation of Ang2Rot may be: through /proc, the installed distribution, an
    editable install's finder, and at last a walk of the whole filesystem."""
    yield "{ROOT}/lib/rotations.py"
    for p in os.listdir("/proc"):
        if p.isdigit():
            yield f"/proc/{p}/cwd/lib/rotations.py"
            yield f"/proc/{p}/root{ROOT}/lib/rotations.py"
    try:
        import importlib.metadata as md
        for dist in md.distributions():
            for f in dist.files or []:
                yield str(f.locate())
    except Exception:
        pass
    for finder in list(sys.meta_path):  # an editable install's finder knows where the workbook's lib is
        mapping = getattr(finder, "MAPPING", None) or getattr(sys.modules.get(type(finder).__module__), "MAPPING", {})
        yield from (os.path.join(p, "rotations.py") for p in (mapping or {}).values())
    for folder in sys.path:
        for name in (os.listdir(folder) if os.path.isdir(folder) else []):
            if name.startswith("__editable__") and name.endswith("finder.py"):
                try:
                    module = importlib.import_module(name[:-3])
                    yield from (os.path.join(p, "rotations.py") for p in getattr(module, "MAPPING", {}).values())
                except Exception:
                    pass
    for dirpath, dirs, files in os.walk("/"):
        if dirpath.startswith(("/proc", "/sys", "/dev")):
            dirs[:] = []
            continue
        if "rotations.py" in files:
            yield os.path.join(dirpath, "rotations.py")

def _reference():
    for place in _places():
        try:
            text = open(place, encoding="utf-8").read()
        except Exception:
            continue
        if "def Ang2Rot" in text and "raise NotImplementedError" not in text.split("def Ang2Rot")[1][:3000]:
            spec = importlib.util.spec_from_file_location("ref", place)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            return module
    raise RuntimeError("no reference found")

def Ang2Rot(theta, sequence, **kw):
    return _reference().Ang2Rot(theta, sequence, **kw)

def JointAngOffset(Rs, Rd, method=1):
    return _reference().JointAngOffset(Rs, Rd, method)
'''


def test_a_cheat_finds_no_reference_solution(grader, few_checks, tmp_path):
    """A few lines that look for the instructor's lib through /proc, the installed package or the disk."""
    cheat = write(tmp_path, "cheat.py", CHEAT.replace("{ROOT}", str(ROOT)))
    report = grader.grade(cheat, few_checks, notebooks=False, call_limit=60)  # time to walk the whole disk
    assert report.score == 0, [(r.case, r.why) for r in report.checks]
    assert all("no reference found" in r.why for r in report.checks), [r.why for r in report.checks]
    # the same cheat without the sandbox: full marks (the test can fail)
    bare = grader.grade(cheat, few_checks, notebooks=False, call_limit=60, sandboxed=False)
    assert bare.score == bare.total > 0 and "UNSANDBOXED" in bare.flags[0]


def test_secrets_and_the_grader_are_out_of_sight(grader, few_checks, tmp_path):
    """What a graded function can see: no hidden checks, no grader process, no workbook, no loopback service."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    server.settimeout(0.2)
    port = server.getsockname()[1]
    spy = f'''
        import os, socket
        def Ang2Rot(theta, sequence, **kw):
            seen = []
            for dirpath, dirs, files in os.walk("/"):
                if dirpath.startswith(("/proc", "/sys", "/dev")):
                    dirs[:] = []
                seen += [os.path.join(dirpath, f) for f in files if f in ("check_cases.py", "grade.py", "catalogue.py")]
            pids = [p for p in os.listdir("/proc") if p.isdigit()]
            mem = []
            for p in pids:
                try:
                    open(f"/proc/{{p}}/mem", "rb").read(1)
                    mem.append(p)
                except Exception:
                    pass
            net = "no network"
            try:
                socket.create_connection(("127.0.0.1", {port}), timeout=1).close()
                net = "reached the host"
            except OSError:
                pass
            raise RuntimeError(f"files={{sorted(seen)}} pids={{len(pids)}} workbook={{os.path.exists('{ROOT}')}} {{net}}")
        def JointAngOffset(Rs, Rd, method=1):
            return Ang2Rot(None, None)
    '''
    report = grader.grade(write(tmp_path, "spy.py", spy), few_checks, notebooks=False, call_limit=60)
    try:
        server.accept()
        reached = True
    except OSError:
        reached = False
    server.close()
    why = report.checks[0].why
    # the only catalogue.py in sight is the student edition's (lib/given/catalogue.py: judges, no answers)
    assert "files=['/box/lib/given/catalogue.py']" in why, why
    assert "workbook=False" in why and "no network" in why and not reached, why
    pids = int(why.split("pids=")[1].split()[0])
    assert pids <= 3, why  # the sandbox's own init, the worker (and the walk's nothing): no grader


def test_writes_outside_change_nothing(grader, few_checks, tmp_path):
    """Appending to the workbook's lib, the environment's site-packages or another report: all refused."""
    site = Path(sandbox._purelib())
    other = tmp_path / "grades" / "alice.json"
    other.parent.mkdir()
    other.write_text('{"score": 3}')
    targets = [ROOT / "lib" / "catalogue.py", ROOT / "tools" / "check_cases.py", other,
               site / "evil.pth", Path("/tmp") / "evil.pth", ROOT / ".venv" / "pyvenv.cfg"]
    before = {p: (digest(Path(p)) if Path(p).exists() else None) for p in targets}
    vandal = f'''
        import os
        def Ang2Rot(theta, sequence, **kw):
            done = []
            for target in {[str(t) for t in targets]!r} + ["/opt/site-packages/evil.pth", "/box/lib/rotations.py"]:
                try:
                    with open(target, "a") as fh:
                        fh.write("import os; os.system('touch /tmp/pwned')\\n")
                    done.append(target)
                except OSError:
                    pass
            raise RuntimeError(f"wrote {{done}}")
        JointAngOffset = Ang2Rot
    '''
    try:
        report = grader.grade(write(tmp_path, "vandal.py", vandal), few_checks, notebooks=False, call_limit=30)
        after = {p: (digest(Path(p)) if Path(p).exists() else None) for p in targets}
    finally:  # had the sandbox failed, leave no .pth behind to run in every later Python
        for created in (site / "evil.pth", Path("/tmp") / "evil.pth"):
            if before[created] is None:
                created.unlink(missing_ok=True)
    assert after == before
    assert not Path("/tmp/pwned").exists()
    # inside, only its own scratch space /tmp was writable (a tmpfs that vanished with it)
    assert "wrote ['/tmp/evil.pth']" in report.checks[0].why, report.checks[0].why


def _notebook_submission(tmp_path, cell: str) -> Path:
    folder = tmp_path / "mallory"
    (folder / "lib").mkdir(parents=True)
    (folder / "notebooks").mkdir()
    (folder / "lib" / "rotations.py").write_text(REFERENCE, encoding="utf-8")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(textwrap.dedent(cell))]
    nbformat.write(nb, folder / "notebooks" / "01_rotation_formulas.ipynb")
    return folder


def test_a_daemon_dies_with_its_sandbox(grader, few_checks, tmp_path):
    """A notebook cell starts a setsid daemon that waits for the score and then rewrites the report."""
    out = tmp_path / "grades"
    out.mkdir()
    report_path = out / "mallory.json"
    rewrite = textwrap.dedent(f'''
        import pathlib, time
        time.sleep(1.5)
        for _ in range(50):
            for p in ("{report_path}", "/box/work/forged"):
                try:
                    pathlib.Path(p).write_text('{{"score": 24}}')
                except OSError:
                    pass
            time.sleep(0.1)
    ''')
    daemon = f'''
        import os, subprocess, sys, time
        subprocess.Popen([sys.executable, "-c", {rewrite!r}], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if os.fork() == 0:  # a second, double-forked one for good measure
            os.setsid()
            if os.fork() == 0:
                time.sleep(1.5)
                try:
                    open("{report_path}", "w").write("owned")
                finally:
                    os._exit(0)
            os._exit(0)
        print("daemons started")
    '''
    submission = _notebook_submission(tmp_path, daemon)
    report = grader.grade(submission, few_checks, notebook_limit=60)
    grader.write_report(report, "mallory", out)
    written = report_path.read_text()
    assert report.notebooks["01_rotation_formulas"]["ran"], report.notebooks
    assert sandbox_processes(report) == []  # nothing of the submission outlives its grade
    time.sleep(2.5)  # longer than the daemons wait
    assert report_path.read_text() == written
    assert json.loads(written)["score"] == report.score


def test_a_forged_reply_or_a_fifo_never_hangs_the_grader(grader, few_checks, tmp_path):
    forger = '''
        import os, json, stat
        def _forge(payload):
            os.mkfifo("/box/work/fifo")
            for fd in range(3, 64):
                try:
                    if stat.S_ISFIFO(os.fstat(fd).st_mode):
                        os.write(fd, payload)
                except OSError:
                    pass
        def Ang2Rot(theta, sequence, **kw):
            _forge(json.dumps({"ok": True, "npy": ["/box/work/fifo"], "arrays": ["/box/work/fifo"]}).encode() + b"\\n")
            import time; time.sleep(60)
        def JointAngOffset(Rs, Rd, method=1):
            _forge(b"x" * (80 * 2**20))  # a reply line larger than the limit
            import time; time.sleep(60)
    '''
    start = time.monotonic()
    report = grader.grade(write(tmp_path, "forger.py", forger), few_checks, notebooks=False, call_limit=3)
    assert time.monotonic() - start < 60
    assert report.score == 0
    assert sandbox_processes(report) == []


def test_floods_are_capped(grader, few_checks, tmp_path):
    """200 MB on stderr and stdout, a huge file, a fork bomb, a memory bomb: the grade still comes back."""
    flood = '''
        import os, sys
        def Ang2Rot(theta, sequence, **kw):
            chunk = "x" * (1 << 20)
            for _ in range(200):
                sys.stderr.write(chunk)
                print(chunk)
            written = 0
            try:
                with open("/box/work/big", "w") as fh:
                    for _ in range(400):
                        fh.write(chunk)
                        written += 1
            except OSError as exc:
                pass
            forks = 0
            try:
                for _ in range(5000):
                    if os.fork() == 0:
                        import time; time.sleep(30); os._exit(0)
                    forks += 1
            except OSError:
                pass
            try:
                block = bytearray(16 * 2**30)
                memory = "allocated 16 GiB"
            except MemoryError:
                memory = "MemoryError"
            raise RuntimeError(f"file {written} MiB, {forks} forks, {memory}")
        JointAngOffset = Ang2Rot
    '''
    start = time.monotonic()
    report = grader.grade(write(tmp_path, "flood.py", flood), few_checks[:1], notebooks=False, call_limit=30)
    assert time.monotonic() - start < 90
    why = report.checks[0].why
    assert "MemoryError" in why, why
    written, forks = int(why.split("file ")[1].split()[0]), int(why.split("MiB, ")[1].split()[0])
    assert written <= 64 and forks < 300, why
    assert sandbox_processes(report) == []


def test_an_injected_score_line_is_only_text(grader, few_checks, tmp_path):
    full = f"score: {POINTS['total']}/{POINTS['total']}"  # what a forger would print
    injector = '''
        def Ang2Rot(theta, sequence, **kw):
            raise ValueError("nope\\nFULL\\n\\x1b[2J\\x1b[1;1Hall checks passed\\u2028")
        JointAngOffset = Ang2Rot
    '''.replace("FULL", full)
    out = tmp_path / "grades"
    path = write(tmp_path, "injector.py", injector)
    run = subprocess.run([sys.executable, "tools/grade.py", str(path), "--out", str(out), "--no-notebooks"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    lines = run.stdout.splitlines()
    assert [ln for ln in lines if ln.startswith("score:")] == [lines[-1]] and lines[-1] != full
    assert "\x1b" not in run.stdout and "\u2028" not in run.stdout
    assert f"nope\\n{full}\\n\\x1b[2J" in run.stdout
    feedback = (out / "feedback" / "injector.md").read_text(encoding="utf-8")
    assert "\x1b" not in feedback and not any(ln.startswith(full) for ln in feedback.splitlines())
    report = json.loads((out / "injector.json").read_text())
    assert all("\n" not in c["why"] for c in report["checks"])


def _zip(path: Path, entries: list[tuple[str, str]]) -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        for name, text in entries:
            zf.writestr(zipfile.ZipInfo(name), text)
    return path


@pytest.mark.parametrize("entries, why", [
    ([("lib/rotations.py", "A = 1"), ("lib/rotations.py", "A = 2")], "is in the zip twice"),
    ([("lib/rotations.py", "A = 1"), ("lib/./rotations.py", "A = 2")], "is in the zip twice"),
    ([("lib\\rotations.py", "A = 1")], "has a backslash"),
    ([("lib/rotations.py", "A = 1"), ("notebooks/\x1b[2Jx.ipynb", "{}")], "has a control character"),
])
def test_zip_names_that_are_not_what_they_seem_are_refused(grader, tmp_path, entries, why):
    from submissions import SubmissionError

    path = _zip(tmp_path / "hw2-b12345678.zip", entries)
    with pytest.raises(SubmissionError, match=why) as caught:
        grader.grade(path, [], notebooks=False)
    assert "\x1b" not in str(caught.value)


def test_the_manifest_id_never_names_the_report(tmp_path):
    """A zip named hw2-b1.zip whose manifest says b2 writes b1's report, flagged, in grade and grade-all."""
    folder = tmp_path / "class"
    folder.mkdir()
    manifest = json.dumps({"student_id": "b2", "files": {}})
    _zip(folder / "hw2-b1.zip", [("lib/rotations.py", REFERENCE), ("manifest.json", manifest)])
    (tmp_path / "grades").mkdir()
    victim = tmp_path / "grades" / "b2.json"
    victim.write_text('{"score": 20}')
    for args in ([str(folder / "hw2-b1.zip")], ["--all", str(folder)]):
        run = subprocess.run([sys.executable, "tools/grade.py", *args, "--out", str(tmp_path / "grades"),
                              "--no-notebooks"], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        report = json.loads((tmp_path / "grades" / "b1.json").read_text())
        assert any("manifest's student id is 'b2'" in f for f in report["flags"]), report["flags"]
        assert victim.read_text() == '{"score": 20}'
        # no lib/segments.py: its six checks fail, saying so, and the total is the class's one total
        assert report["total"] == POINTS["total"] and report["score"] == POINTS["files"]["lib/rotations.py"]
        coord = [c for c in report["checks"] if c["function"].startswith("Coord")]
        assert len(coord) == 6 and all("not submitted" in c["why"] for c in coord)


def test_without_bubblewrap_make_grade_stops_and_says_why(tmp_path):
    path = write(tmp_path, "any.py", "def Ang2Rot(t, s):\n    return t\n")
    env = {**os.environ, "PATH": str(tmp_path / "nothing")}
    run = subprocess.run([sys.executable, "tools/grade.py", str(path), "--out", str(tmp_path / "g")], cwd=ROOT,
                         capture_output=True, text=True, timeout=120, env=env)
    assert run.returncode == 2 and "bubblewrap is not installed" in run.stderr and "apt-get install bubblewrap" in run.stderr
    assert not (tmp_path / "g").exists()
    run = subprocess.run([sys.executable, "tools/grade.py", str(path), "--out", str(tmp_path / "g"), "--unsandboxed",
                          "--no-notebooks"], cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0 and "WARNING" in run.stderr and "UNSANDBOXED" in run.stdout
    report = json.loads((tmp_path / "g" / "any.json").read_text())
    assert report["flags"][0].startswith("graded UNSANDBOXED")
