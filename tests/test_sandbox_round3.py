"""A hostile class, third round: what is around the sandbox (issue 35).

A neighbour in the same grading run cannot change a score (each box is judged on its own time and has its own
CPU share, :mod:`boxtime`); the box's ``/dev`` holds no writable tmpfs beyond the capped ones; who a submission
belongs to and when it was handed in come from the LMS; no entry of a download stops the class; the hidden
checks' data follow the course's secret.  Like tests/test_sandbox.py these skip where bubblewrap cannot run,
and fail instead under ``REQUIRE_SANDBOX=1`` (``.ci/run``).
"""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from tests.hostile import REFERENCE, ROOT, grader, needs_sandbox, sandbox, write  # noqa: F401

# --------------------------------------------------------------------------- 1. neighbours

NAMES = ("RotFormula", "Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset")
CALL_LIMIT = 2.0  # seconds of box time per call, for everyone (the honest calls need a fraction of it)
SPINNERS = 100
#: the red team's neighbour: at import, children that leave the session (their own scheduling group without
#: cgroups) and spin; the import and every call sleep just under their limits, so the box stays up as long as
#: it can (about 20 s: the honest one's import and calls are all graded beside it)
SETSID_SPINNERS = f'''
import os, time
for _ in range({SPINNERS}):
    if os.fork() == 0:
        os.setsid()
        while True:
            pass
time.sleep(8)  # the import limit is 10 s

def _under_the_limit(*args, **kwargs):
    time.sleep({0.9 * CALL_LIMIT})
    raise ValueError("slow on purpose")
''' + "".join(f"{name} = _under_the_limit\n" for name in NAMES)
#: every process forks until it cannot, and keeps trying
FORK_STORM = '''
import os
from pathlib import Path
while True:
    try:
        os.fork()
    except OSError:
        pass
'''
SLEEPERS = "import time\n" + "".join(f"def {name}(*a, **k):\n    time.sleep(3600)\n" for name in NAMES)


@pytest.fixture(scope="module")
def neighbourhood(tmp_path_factory):
    folder = tmp_path_factory.mktemp("neighbours")
    return {name: write(folder, f"{name}.py", source) for name, source in
            (("spinners", SETSID_SPINNERS), ("honest", REFERENCE), ("storm", FORK_STORM), ("sleepers", SLEEPERS))}


def _together(grader, neighbourhood, checks, jobs: int) -> dict:
    """Every submission of the neighbourhood graded at once, ``jobs`` at a time (as ``grade-all --jobs``); the
    honest one second, and once the first has started its children (at --jobs 2 it is graded beside them)."""
    def one(name):
        if name == "honest":
            time.sleep(2)
        return grader.grade(neighbourhood[name], checks, notebooks=False, call_limit=CALL_LIMIT)

    names = list(neighbourhood)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return dict(zip(names, pool.map(one, names)))


def _one_check_each(grader) -> list:
    """The first scored check of each rotation function (the test's time goes to the neighbours, not to them)."""
    return list({c.function: c for c in reversed(grader.build_checks())}.values())


def _verdicts(report) -> list:
    return [(r.id, r.passed) for r in report.checks]


@needs_sandbox
def test_an_honest_score_is_the_same_alone_and_beside_hostile_neighbours(grader, neighbourhood):
    """Setsid spinners, a fork storm and sleepers beside an honest submission, at --jobs 1, 2 and 4: the honest
    one's every check is judged as when it is graded alone; the neighbours get nothing."""
    checks = _one_check_each(grader)
    alone = grader.grade(neighbourhood["honest"], checks, notebooks=False, call_limit=CALL_LIMIT)
    assert alone.score == alone.total > 0, [(r.case, r.why) for r in alone.checks if not r.passed]
    for jobs in (1, 2, 4):
        start = time.monotonic()
        reports = _together(grader, neighbourhood, checks, jobs)
        took = time.monotonic() - start
        assert _verdicts(reports["honest"]) == _verdicts(alone), (jobs, [(r.case, r.why) for r in
                                                                          reports["honest"].checks if not r.passed])
        assert reports["honest"].score == alone.score
        for name in ("spinners", "storm", "sleepers"):
            assert reports[name].score == 0, (jobs, name)
        assert took < 240, (jobs, took)


#: a neighbour box that only spins: 40 setsid children (without a share each one weighs as much as the honest
#: box: it gets 1/20 of a CPU, its import alone then takes longer than its limit), for as long as the test keeps it
SPIN_BOX = ("import os, time\nfor _ in range(40):\n    if os.fork() == 0:\n        os.setsid()\n"
            "        while True:\n            pass\ntime.sleep(600)\n")


@needs_sandbox
@pytest.mark.parametrize("meter", ["wall", ""])
def test_beside_a_spinning_box_the_score_changes_only_without_the_box_meters(grader, neighbourhood, monkeypatch,
                                                                                  meter):
    """The control: a box of 40 setsid spinners kept up for the whole grading of the honest submission.  Judged
    by the wall clock and without a CPU share per box (``HMA_BOX_METER=wall``, as before) the honest submission
    loses points (so the test above can fail); with the meters, none."""
    monkeypatch.setenv("HMA_BOX_METER", meter)
    spin = sandbox.Box().popen([sandbox.python(), "-c", SPIN_BOX])
    try:
        time.sleep(2)  # the spinners are up
        report = grader.grade(neighbourhood["honest"], _one_check_each(grader), notebooks=False,
                              call_limit=CALL_LIMIT)
    finally:
        sandbox.stop(spin)
    lost = [(r.case, r.why) for r in report.checks if not r.passed]
    assert bool(lost) == (meter == "wall"), lost


@needs_sandbox
def test_a_box_is_charged_its_whole_tree_and_not_its_waiting(tmp_path):
    """The meter of one box: the CPU of children that left its session counts; a box that only waits for a CPU
    held by a neighbour is charged (nearly) nothing for the wait; the groups are gone after it."""
    import boxtime

    box = sandbox.Box()
    spin = box.popen([sandbox.python(), "-c", "import os, time\nfor _ in range(3):\n    if os.fork() == 0:\n"
                      "        os.setsid()\n        while True:\n            pass\ntime.sleep(60)\n"])
    watch = sandbox.stopwatch(spin)
    time.sleep(3)
    used, kind, groups = watch.elapsed(), spin.meter.kind, spin.meter.pids()
    sandbox.stop(spin)
    assert used > 1.0, (used, kind)  # the parent slept: the time is its setsid children's CPU (at most 1 CPU)
    assert spin.meter.kind == "process tree"  # closed: its groups are removed
    if os.geteuid() == 0:
        assert kind != "process tree" and len(groups) >= 4, (kind, groups)
    # the process tree alone (as a TA who is not root measures) sees the same children
    tree = boxtime.Meter(cgroups=False)
    spin = box.popen([sandbox.python(), "-c", "import os, time\nif os.fork() == 0:\n    os.setsid()\n"
                      "    while True:\n        pass\ntime.sleep(60)\n"])
    tree.root = spin.pid
    cpu0, waited0 = tree.usage()
    time.sleep(2)
    cpu, waited = tree.usage()
    sandbox.stop(spin)
    # the child spun all the while, on a CPU or waiting for one (the shared machine's load decides how much of
    # each); the parent only slept: only a meter that sees the child counts the two seconds
    assert cpu - cpu0 > 0.05 and (cpu - cpu0) + (waited - waited0) > 1.0, (cpu - cpu0, waited - waited0)


# --------------------------------------------------------------------------- 2. /dev and every other mount

#: Run in a box: every mount, whether a file can be made at its top (and in /dev/shm), and how much /dev/shm holds.
MOUNT_PROBE = r'''
import json, os
mounts = {}
for line in open("/proc/self/mountinfo"):
    left, _, right = line.partition(" - ")
    point, fstype, options = left.split()[4], right.split()[0], right.split()[2]
    try:
        with open(os.path.join(point, ".probe"), "wb") as fh:
            fh.write(b"x")
        os.unlink(os.path.join(point, ".probe"))
        writable = True
    except OSError:
        writable = False
    mounts[point] = {"fstype": fstype, "options": options, "writable": writable}
written = 0
try:
    with open("/dev/shm/fill", "wb") as fh:
        while written < 2**30:
            fh.write(b"\0" * 2**20)
            fh.flush()
            written += 2**20
except OSError:
    pass
print(json.dumps({"mounts": mounts, "shm": written, "uid": os.getuid()}))
'''
#: Run by the grader's user: one box, the probe in it, its JSON printed.
MOUNT_GRADER = '''
import sys
sys.path.insert(0, {tools!r})
import sandbox
box = sandbox.Box(ro={{"probe.py": {probe!r}}})
proc = box.popen([sandbox.python(), box.path("probe.py")])
out, _ = proc.communicate(timeout=120)
sandbox.stop(proc)
print(out.decode())
'''


def _size(options: str) -> int | None:
    """A tmpfs's ``size=`` (bytes) from its super options."""
    for option in options.split(","):
        if option.startswith("size="):
            value = option[5:]
            scale = {"k": 2**10, "m": 2**20, "g": 2**30}.get(value[-1:].lower(), 1)
            return int(value.rstrip("kKmMgG")) * scale
    return None


def _check_mounts(found: dict) -> None:
    limits = sandbox.Limits()
    allowed = {"/box": limits.box_size, "/tmp": limits.box_size, "/dev/shm": limits.shm_size}
    writable = {p: m for p, m in found["mounts"].items() if m["writable"]}
    assert set(writable) <= set(allowed), writable  # nothing else: not /, not /dev, not a mask
    for point, cap in allowed.items():
        mount = found["mounts"][point]
        assert mount["fstype"] == "tmpfs" and _size(mount["options"]) == cap, (point, mount)
    # the other tmpfs (the root, /dev, the masks) are read-only mounts
    others = [p for p, m in found["mounts"].items() if m["fstype"] == "tmpfs" and p not in allowed]
    assert others and all(not found["mounts"][p]["writable"] for p in others), others
    assert found["shm"] <= limits.shm_size, found["shm"]  # /dev/shm fills at its cap


@needs_sandbox
def test_nothing_in_the_box_is_writable_beyond_its_capped_tmpfs(tmp_path):
    probe = write(tmp_path, "probe.py", MOUNT_PROBE)
    box = sandbox.Box(ro={"probe.py": probe})
    proc = box.popen([sandbox.python(), box.path("probe.py")])
    out, _ = proc.communicate(timeout=120)
    sandbox.stop(proc)
    import json

    found = json.loads(out)
    _check_mounts(found)
    assert found["uid"] != 0


@needs_sandbox
def test_nothing_in_the_box_is_writable_beyond_its_capped_tmpfs_for_a_ta_who_is_not_root():
    """The same as a TA who is not root (bwrap makes its tmpfs owned by that user: they must be read-only)."""
    if os.geteuid() != 0:
        pytest.skip("run as root: the test drops to an unprivileged user itself")
    import json
    import pwd
    import shutil
    import tempfile

    entry = pwd.getpwnam(os.environ.get("HMA_UNPRIVILEGED_USER", "nobody"))
    drop = ["setpriv", f"--reuid={entry.pw_uid}", f"--regid={entry.pw_gid}", "--clear-groups"]
    # the system's interpreter (the sandbox needs only the standard library here), else the environment's
    pythons = [p for p in ("/usr/bin/python3", sys.executable) if Path(p).exists() and subprocess.run(
        [*drop, p, "-c", "pass"], capture_output=True, timeout=60).returncode == 0]
    if not pythons:
        pytest.skip(f"{entry.pw_name} can run no Python here")
    work = Path(tempfile.mkdtemp(prefix="hma-ta-"))
    os.chmod(work, 0o755)
    try:
        probe = work / "probe.py"
        probe.write_text(MOUNT_PROBE, encoding="utf-8")
        script = MOUNT_GRADER.format(tools=str(ROOT / "tools"), probe=str(probe))
        run = subprocess.run([*drop, pythons[0], "-c", script], cwd=work, capture_output=True, text=True,
                             timeout=300, env={"PATH": "/usr/bin:/bin", "HOME": str(work), "LANG": "C.UTF-8"})
    finally:
        shutil.rmtree(work, ignore_errors=True)
    assert run.returncode == 0, run.stderr[-2000:]
    found = json.loads(run.stdout)
    assert found["uid"] == entry.pw_uid
    _check_mounts(found)


# --------------------------------------------------------------------------- 3. who and when: the LMS

def _grade_all(folder: Path, out: Path, *extra: str):
    from tests.test_lms import grade_all

    return grade_all(folder, out, *extra)


def _rows(out: Path) -> dict:
    from tests.test_lms import rows_of

    return rows_of(out / "summary.csv")


def _packed(student_id, created, broken=False):
    from tests.test_lms import packed

    return packed(student_id, created, broken)


@needs_sandbox
def test_moodle_s_worksheet_time_decides_lateness_and_a_name_cannot_take_another_s_id(tmp_path):
    """Moodle: the worksheet says both submitted 12 days late (past late_max_days): both get 0, whatever their
    manifests say.  B's full name holds A's participant id and B's zip a '-9' resubmission suffix: B's upload is
    still B's, A's own zip is A's and graded.  A flat name that reads as two participants is settled by the
    roster's names."""
    from lib.given import course

    total = course.current().graded_total
    download = tmp_path / "moodle"
    a = download / "A Chen_20001_assignsubmission_file_"
    b = download / "A Chen_20001_assignsubmission_file__20002_assignsubmission_file_"  # B's own name field
    for folder in (a, b):
        folder.mkdir(parents=True)
    (a / "hw2-a.zip").write_bytes(_packed("a.chen", "2026-12-30T10:00:00+08:00"))
    (b / "hw2-a-9.zip").write_bytes(_packed("a.chen", "2026-12-30T11:00:00+08:00", broken=True))
    flat = download / "C Wu_20003_assignsubmission_file__20001_assignsubmission_file_hw2.zip"  # reads two ways
    flat.write_bytes(_packed("c.wu", "2026-12-30T10:00:00+08:00"))
    from tests.test_lms import WORKSHEET_HEADER, graded_with_roster

    _, out = graded_with_roster(download, WORKSHEET_HEADER +
                                "Participant 20001,A Chen,a.chen@example.edu,Submitted,,32.00,Yes,"
                                "\"Tuesday, 12 January 2027, 10:00 AM\",,\n"
                                "Participant 20002,B Lin,b.lin@example.edu,Submitted,,32.00,Yes,"
                                "\"Tuesday, 12 January 2027, 11:00 AM\",,\n"
                                "Participant 20003,C Wu,c.wu@example.edu,Submitted,,32.00,Yes,"
                                "\"Wednesday, 30 December 2026, 10:00 AM\",,\n", tmp_path)
    rows = _rows(out)
    assert list(rows) == ["a.chen", "b.lin", "c.wu"], list(rows)
    assert rows["a.chen"]["score"] == str(course.tidy(total)) and rows["a.chen"]["other submissions"] == ""
    assert float(rows["b.lin"]["score"]) < total  # B's own (broken) upload, on B's row
    for who in ("a.chen", "b.lin"):  # 12 days late by the LMS, past late_max_days: nothing kept
        assert rows[who]["time from"] == "LMS" and rows[who]["late"].startswith("late 11 d"), rows[who]
        assert rows[who]["final"] == "0", rows[who]
    assert rows["c.wu"]["score"] == str(course.tidy(total)) and rows["c.wu"]["late"] == "on time"
    assert "the roster's name of account 20003 decided" in rows["c.wu"]["flags"]
    import csv

    grades = {r["Identifier"]: r["Grade"] for r in csv.DictReader((out / "moodle.csv").open(encoding="utf-8"))}
    assert grades["Participant 20001"] == grades["Participant 20002"] == "0"


@needs_sandbox
def test_a_manifest_never_moves_a_submission_and_uploads_claiming_one_id_are_both_kept(tmp_path):
    """A plain folder with a roster: B's later zip whose manifest names A stays B's (flagged).  Canvas without a
    roster: C uploads a file named after A; A and C each keep a row of their own account, both flagged.  A
    manifest time that is missing or in the future is flagged and never "on time"."""
    from lib.given import course

    total = str(course.tidy(course.current().graded_total))
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / "hw2-a.zip").write_bytes(_packed("a", "2026-12-30T10:00:00+08:00"))
    (plain / "hw2-b.zip").write_bytes(_packed("b", "2026-12-30T10:00:00+08:00"))
    (plain / "hw2-b-2.zip").write_bytes(_packed("a", "2026-12-30T12:00:00+08:00", broken=True))  # names A
    (plain / "hw2-d.zip").write_bytes(_packed("d", "2027-06-01T10:00:00+08:00"))  # after the grading
    roster = tmp_path / "roster.csv"
    roster.write_text("student_id,name\na,A\nb,B\nd,D\n", encoding="utf-8")
    run = _grade_all(plain, tmp_path / "g1", "--roster", str(roster))
    assert run.returncode == 0, run.stderr[-2000:]
    rows = _rows(tmp_path / "g1")
    assert rows["a"]["score"] == total and rows["a"]["other submissions"] == ""
    assert rows["b"]["score"] != total and "the manifest's student id is 'a', the roster's student is b" in \
        rows["b"]["flags"]
    assert rows["d"]["late"] == "time unknown" and "in the future" in rows["d"]["flags"]

    download = tmp_path / "submissions.zip"
    import zipfile

    with zipfile.ZipFile(download, "w") as zf:
        zf.writestr("aye_10001_7001_hw2-a.zip", _packed("a", "2026-12-30T10:00:00+08:00"))
        zf.writestr("cee_10003_7003_hw2-a.zip", _packed("a", "2026-12-30T11:00:00+08:00", broken=True))
    run = _grade_all(download, tmp_path / "g2")
    assert run.returncode == 0, run.stderr[-2000:]
    rows = _rows(tmp_path / "g2")
    assert set(rows) == {"canvas-10001", "canvas-10003"}, list(rows)
    assert rows["canvas-10001"]["score"] == total and rows["canvas-10003"]["score"] != total
    for key in rows:
        assert "uploads of 2 LMS accounts claim the student id 'a'" in rows[key]["flags"], rows[key]["flags"]


# --------------------------------------------------------------------------- 4. no entry stops the class


@needs_sandbox
@pytest.mark.filterwarnings("ignore:Duplicate name")  # the download holding one member twice is the point
def test_no_entry_of_a_download_stops_the_class(tmp_path):
    """A Canvas download with an upload named in 80 CJK characters (263 bytes: too long for a file name), one
    member twice, a corrupt member and a link: every readable one is graded, the others are a line each, rc 0."""
    import zipfile

    from lib.given import course

    total = str(course.tidy(course.current().graded_total))
    good = _packed("s1", "2026-12-30T10:00:00+08:00")
    download = tmp_path / "submissions.zip"
    long_name = "陳" * 80 + "_10002_6002_hw2-s2.zip"
    with zipfile.ZipFile(download, "w") as zf:
        zf.writestr("one_10001_6001_hw2-s1.zip", good)
        zf.writestr(long_name, good)
        zf.writestr("twice_10003_6003_hw2-s3.zip", good)
        zf.writestr("twice_10003_6003_hw2-s3.zip", good)
        zf.writestr("corrupt_10004_6004_hw2-s4.zip", good)
        link = zipfile.ZipInfo("link_10005_6005_hw2-s5.zip")
        link.external_attr = (0o120777 << 16)
        zf.writestr(link, "/etc/passwd")
    data = bytearray(download.read_bytes())
    start = data.find(b"corrupt_10004")
    at = data.find(b"PK", start + 40)  # inside the corrupt member's data: the first inner header
    data[at + 40:at + 48] = b"\xff" * 8
    download.write_bytes(bytes(data))
    out = tmp_path / "grades"
    run = _grade_all(download, out)
    assert run.returncode == 0, run.stderr[-2000:]
    stdout = run.stdout
    rows = _rows(out)
    assert rows["canvas-10001"]["score"] == rows["canvas-10002"]["score"] == rows["canvas-10003"]["score"] == total
    assert "2 submissions: graded the latest" in rows["canvas-10003"]["flags"]  # the member given twice
    assert "corrupt_10004_6004_hw2-s4.zip: not taken from the download (it cannot be unpacked" in stdout, stdout
    assert "link_10005_6005_hw2-s5.zip: not taken from the download (a path or a link)" in stdout
    assert "陳" * 80 in rows["canvas-10002"]["file"]


@needs_sandbox
def test_names_reach_the_terminal_escaped(tmp_path):
    """A plain folder: a .py whose name forges a score line with ESC and CR, and one whose name is not UTF-8."""
    folder = tmp_path / "class"
    folder.mkdir()
    (folder / "mallory\x1b[2K\rbob: score 28\x1b[8m.py").write_text(REFERENCE, encoding="utf-8")
    fd = os.open(os.fsencode(folder) + b"/hw2-\xff\xfe.py", os.O_WRONLY | os.O_CREAT, 0o644)
    os.write(fd, REFERENCE.encode())
    os.close(fd)
    run = _grade_all(folder, tmp_path / "grades")
    assert run.returncode == 0, run.stderr[-2000:]
    assert "\x1b" not in run.stdout and "\r" not in run.stdout, run.stdout[-800:]
    lines = run.stdout.splitlines()
    assert not any(line.startswith("bob: score") for line in lines), lines
    assert sum(": score " in line for line in lines) == 2, lines  # both graded


def test_long_answers_never_block_the_pages(tmp_path):
    """Two (and then thirty) written answers of 20,000 characters ('abab…', within the cap): the similarity
    list, answers.html and marking.html are written in seconds (difflib needed more than 420 s for two)."""
    import grade
    import grade_reports
    import semester

    from lib.given import course

    exercises = list(course.current().written)
    for students in (2, 30):
        named = {f"s{k}": grade.Report(submission=f"s{k}", answers=[
            {"id": ex, "notebook": "04_questions", "cell": 1, "cell_type": "markdown",
             "source": "ab" * (grade.ANSWER_LIMIT // 2), "outputs": [], "blank": False} for ex in exercises])
            for k in range(students)}
        rows = [semester.Row(key, None, "graded", report) for key, report in named.items()]
        start = time.monotonic()
        similar = grade_reports.write_similar(named, tmp_path)
        grade_reports.write_answers(named, tmp_path)
        grade_reports.write_marking(named, rows, tmp_path)
        took = time.monotonic() - start
        assert took < 30, (students, took)
        text = similar.read_text(encoding="utf-8")
        assert text.count("ex-04-q1a,1.00") == students * (students - 1) // 2  # every pair, found


# --------------------------------------------------------------------------- 5. the hidden checks' data

SECRETS = ("first-installation-secret-0001", "second-installation-secret-0002")
#: the hidden checks whose inputs the red team saw unchanged under two secrets
SIX = ("ang2rot-gaps", "rot2ang-gaps", "offset-gaps", "thigh-gaps", "rot2ang-branch", "convert-twice")


def _digest(value) -> str | None:
    """A digest of what a call is sent (arrays by their bytes, shape and type); None for an earlier call's
    result (what that is depends on the submission, not on the check)."""
    import hashlib

    import numpy as np

    from lib.given.catalogue import ResultOf

    if isinstance(value, ResultOf):
        return None
    if isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value)
        return hashlib.sha256(f"{array.dtype}{array.shape}".encode() + array.tobytes()).hexdigest()
    if isinstance(value, dict):
        parts = [(k, _digest(v)) for k, v in sorted(value.items())]
        return None if all(d is None for _, d in parts) else repr(parts)
    return repr(value)


def _call_digest(call) -> str | None:
    """What a hidden call's inputs are: its arrays (and, for a formula, the points it is evaluated at); None
    when its only data are an earlier call's result."""
    arrays = [_digest(a) for a in call.args] + [_digest(v) for _, v in sorted(call.kwargs.items())]
    if call.output == "formula":
        arrays.append(_digest(call.data["points"]))
    own = [d for d, a in zip(arrays, [*call.args, *call.kwargs.values(), None]) if d is not None
           and not isinstance(a, str)]
    return repr(arrays) if own else None


def _hidden_inputs(checks) -> dict:
    return {c.id: [d for call in c.calls if call.hidden and (d := _call_digest(call))] for c in checks}


def test_every_hidden_input_follows_the_course_secret():
    """Built for two installations (two secrets): every check has a hidden part, and no hidden input of one
    is an input of the other's -- the course trial's hidden data included."""
    import check_cases
    from lib.given import course

    first, second = (_hidden_inputs(check_cases.build(hidden=True, secret=s)) for s in SECRETS)
    assert set(first) == {c.id for c in course.CHECKS}
    for check_id in first:
        assert first[check_id], f"{check_id} has no hidden input of its own"
        assert not set(first[check_id]) & set(second[check_id]), f"{check_id}: a hidden input under both secrets"
    again = _hidden_inputs(check_cases.build(hidden=True, secret=SECRETS[0]))
    assert again == first  # and the same secret gives the same hidden data (every regrade of a term)


@needs_sandbox
def test_a_spy_on_the_grader_sees_other_hidden_inputs_under_another_secret(grader, tmp_path, monkeypatch):
    """The six checks the red team named, graded on the reference solution by two installations: a spy on
    every hidden call's request sees no input twice; the reference passes every call under both."""
    import shutil

    import check_cases

    folder = tmp_path / "reference"
    (folder / "lib").mkdir(parents=True)
    for name in ("rotations.py", "segments.py"):
        shutil.copy2(ROOT / "lib" / name, folder / "lib" / name)
    seen = []
    request = grader.Inputs.request

    def spy(self, check, call, *args, **kwargs):
        if call.hidden:
            seen[-1].setdefault(check.function + ":" + check.id, []).append(_call_digest(call))
        return request(self, check, call, *args, **kwargs)

    monkeypatch.setattr(grader.Inputs, "request", spy)
    for secret in SECRETS:
        seen.append({})
        checks = [c for c in check_cases.build(hidden=True, secret=secret) if c.id in SIX]
        report = grader.grade(folder, checks, notebooks=False)
        results = report.checks + report.notes
        assert len(results) == len(SIX) and all(r.passed for r in results), [(r.id, r.why) for r in results]
    assert len(seen[0]) == len(SIX) == len(seen[1])
    for key, digests in seen[0].items():
        mine = {d for d in digests if d}
        assert mine and not mine & set(seen[1][key]), key
