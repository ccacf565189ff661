"""The TA's semester: LMS downloads in (Canvas, Moodle), a roster, lateness, the TA's marks, the gradebooks out.

The fixtures are built from the documented formats: Canvas's "Download Submissions" zip
(``<name>_[LATE_]<user id>_<submission id>_<file>``) and gradebook export, Moodle's
"Download all submissions" folders (``<Full name>_<participant id>_assignsubmission_file_``)
and grading worksheet.  Each submission is the reference solution packed as make submit
packs it (without notebooks: graded with ``--no-notebooks``), or a broken one.
"""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from lib.given import course
from lib.given.course import FILES
from tests.helpers import course_points
from tests.hostile import ROOT, needs_sandbox

sys.path.insert(0, str(ROOT / "tools"))
import lms  # noqa: E402
import semester  # noqa: E402

POINTS = course_points()
BROKEN = "def Ang2Rot(theta, sequence, **kw):\n    raise ValueError('not yet')\n"


def packed(student_id: str, created: str, broken: bool = False) -> bytes:
    """A submission zip as make submit writes it (the solution's files and a manifest; no notebooks)."""
    contents = {name: (ROOT / name).read_bytes() for name in FILES}
    if broken:
        contents["lib/rotations.py"] = BROKEN.encode()
    manifest = {"student_id": student_id, "created": created, "public_checks": None, "notebooks": {},
                "files": {n: hashlib.sha256(d).hexdigest() for n, d in contents.items()}}
    contents["manifest.json"] = json.dumps(manifest).encode()
    import io

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, data in contents.items():
            zf.writestr(name, data)
    return buffer.getvalue()


CANVAS_ROSTER = """Student,ID,SIS User ID,SIS Login ID,Section,HW2: 3-D rotations and joint angles (777)
    Points Possible,,,,,32
"Chen, Mei",10001,s001,s001,Section 1,
"Lin, Wei",10002,s002,s002,Section 1,
"Wang, Fang",10003,s003,s003,Section 1,
"Huang, Li",10004,s004,s004,Section 2,
"Wu, Jie",10005,s005,s005,Section 2,
"Zhao, Yu",10006,s006,s006,Section 2,
"Student, Test",99998,,,Section 1,
"""


GRADED_AT = "2027-02-01T09:00:00+08:00"  # the term's grading, after every submission time of these fixtures


def grade_all(folder: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "tools/grade.py", "--all", str(folder), "--out", str(out),
                           "--no-notebooks", "--jobs", "2", "--graded-at", GRADED_AT, *extra], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def canvas(tmp_path_factory):
    """A Canvas download zip, its roster, and the grade-all run over them."""
    tmp = tmp_path_factory.mktemp("canvas")
    download = tmp / "submissions.zip"
    with zipfile.ZipFile(download, "w") as zf:
        zf.writestr("chenmei_10001_5551_hw2-s001.zip", packed("s001", "2026-12-30T10:00:00+08:00"))
        zf.writestr("linwei_LATE_10002_5560_hw2-s002.zip", packed("s002", "2027-01-02T12:00:00+08:00"))
        zf.writestr("wangfang_10003_5570_hw2-s003.zip", packed("s003", "2026-12-29T09:00:00+08:00", broken=True))
        zf.writestr("wangfang_10003_5571_hw2-s003-1.zip", packed("s003", "2026-12-30T09:00:00+08:00"))
        zf.writestr("huangli_10004_5580_hw2-s004.zip", packed("s999", "2026-12-30T11:00:00+08:00"))
        zf.writestr("zhaoyu_LATE_10006_5600_hw2-s006.zip", packed("s006", "2026-12-31T20:00:00+08:00"))
        zf.writestr("stranger_99999_5590_hw2-x01.zip", packed("x01", "2026-12-30T12:00:00+08:00"))
        zf.writestr("../escape.zip", b"not taken")
    roster = tmp / "canvas_export.csv"
    roster.write_text(CANVAS_ROSTER, encoding="utf-8")
    out = tmp / "grades"
    return {"download": download, "roster": roster, "out": out, "tmp": tmp,
            "run": grade_all(download, out, "--roster", str(roster))}


WORKSHEET_HEADER = ("Identifier,Full name,Email address,Status,Grade,Maximum Grade,Grade can be changed,"
                    "Last modified (submission),Last modified (grade),Feedback comments\n")  # Moodle's worksheet


def graded_with_roster(download: Path, roster_text: str, tmp_path: Path) -> tuple:
    """grade-all of ``download`` with the roster ``roster_text``: the run (it succeeded) and its output folder."""
    roster = tmp_path / "roster.csv"
    roster.write_text(roster_text, encoding="utf-8")
    out = tmp_path / "grades"
    run = grade_all(download, out, "--roster", str(roster))
    assert run.returncode == 0, run.stderr[-2000:]
    return run, out


def rows_of(path: Path) -> dict:
    return {r["submission"]: r for r in csv.DictReader(path.open(encoding="utf-8"))}


def test_names_of_both_lms_are_read():
    assert lms.parse_name("chenmei_LATE_10001_5551_hw2-s001-2.zip") == {
        "lms": "canvas", "lms_id": "10001", "person": "chenmei", "late": True, "file": "hw2-s001-2.zip",
        "order": (5551, 2)}
    assert lms.parse_name("Chen Mei_501_assignsubmission_file_")["lms_id"] == "501"
    assert lms.parse_name("Chen Mei_501_assignsubmission_file_hw2-s001.zip")["file"] == "hw2-s001.zip"
    assert lms.parse_name("hw2-s001.zip") is None


@needs_sandbox
def test_a_canvas_download_gives_one_row_per_roster_student(canvas):
    run = canvas["run"]
    assert run.returncode == 0, run.stderr[-2000:]
    rows = rows_of(canvas["out"] / "summary.csv")
    # every roster student exactly once (the test student is not one), and the stranger listed, never dropped,
    # under its LMS account (its file's name is its own claim)
    assert list(rows) == ["s001", "s002", "s003", "s004", "s005", "s006", "canvas-99999"]
    total = POINTS["total"]
    assert rows["s005"]["status"] == "no submission" and rows["s005"]["final"] == ""
    stranger = rows["canvas-99999"]
    assert stranger["status"] == "not on the roster" and "matches no roster student" in stranger["flags"]
    assert rows["s001"]["status"] == "graded" and rows["s001"]["score"] == str(total)
    assert rows["s001"]["late"] == "on time" and rows["s001"]["lms_id"] == "10001"
    # a Canvas file name is not a manifest mismatch; a real mismatch against the roster is
    assert "manifest" not in rows["s001"]["flags"]
    assert "the manifest's student id is 's999', the roster's student is s004" in rows["s004"]["flags"]
    # two submissions: the latest graded (the earlier one is broken), the other listed
    assert rows["s003"]["score"] == str(total) and rows["s003"]["other submissions"] == \
        "wangfang_10003_5570_hw2-s003.zip"
    assert "2 submissions: graded the latest" in rows["s003"]["flags"]
    assert "../escape.zip: not taken from the download" in run.stdout


@needs_sandbox
def test_lateness_follows_course_toml(canvas):
    rows = rows_of(canvas["out"] / "summary.csv")
    late = course.current().late
    total = POINTS["total"]
    # s002: 2027-01-02 12:00 against 2026-12-31 23:59 + grace: two started days late
    assert rows["s002"]["late"].startswith("late 1 d 11 h")
    assert float(rows["s002"]["penalty %"]) == pytest.approx(2 * late.penalty_per_day)
    assert float(rows["s002"]["final"]) == pytest.approx(total * (1 - 2 * late.penalty_per_day / 100))
    # s006: Canvas says LATE, the manifest's time says on time: one started day, flagged
    assert float(rows["s006"]["penalty %"]) == pytest.approx(late.penalty_per_day)
    assert "the LMS marked it late" in rows["s006"]["flags"]
    feedback = (canvas["out"] / "feedback" / "s002.md").read_text(encoding="utf-8")
    assert "遲交 1 d 11 h" in feedback and f"扣 {course.tidy(2 * late.penalty_per_day)}%" in feedback


@needs_sandbox
def test_the_canvas_gradebook_import(canvas):
    with (canvas["out"] / "canvas.csv").open(encoding="utf-8") as fh:
        table = list(csv.reader(fh))
    assert table[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section",
                        "HW2: 3-D rotations and joint angles (777)"]  # the export's own column: Canvas matches it
    assert table[1][0] == "Points Possible" and float(table[1][5]) == POINTS["total"] + course.current().written_total
    by_id = {r[1]: r for r in table[2:]}
    assert set(by_id) == {"10001", "10002", "10003", "10004", "10005", "10006"}
    assert by_id["10005"][5] == "" and by_id["10001"][5] == str(POINTS["total"])


@needs_sandbox
def test_marks_merge_into_totals_and_feedback_and_survive_a_regrade(canvas):
    marks = canvas["tmp"] / "marks.csv"
    marks.write_text("student_id,exercise,points,comment\ns001,ex-04-q1a,2,兩組解都找到了\n"
                     "s001,ex-04-q2a,1.5,\"第三軸對了, 第一軸沒說明\"\ns003,ex-04-q1a,,not yet\n", encoding="utf-8")
    out = canvas["tmp"] / "graded-with-marks"
    run = grade_all(canvas["download"], out, "--roster", str(canvas["roster"]), "--marks", str(marks))
    assert run.returncode == 0, run.stderr[-2000:]
    assert "marks: 2 written answers marked" in run.stdout
    rows = rows_of(out / "summary.csv")
    assert rows["s001"]["written"] == "3.5" and float(rows["s001"]["final"]) == POINTS["total"] + 3.5
    assert rows["s001"]["ex-04-q2a"] == "1.5" and rows["s003"]["written"] == "0"
    feedback = (out / "feedback" / "s001.md").read_text(encoding="utf-8")
    assert "ex-04-q2a:1.5/2 — 第三軸對了, 第一軸沒說明" in feedback and f"**{POINTS['total'] + 3.5}/" in feedback
    # a wrong line is refused, naming it
    bad = canvas["tmp"] / "bad-marks.csv"
    bad.write_text("student_id,exercise,points,comment\ns001,ex-04-q1a,5,too many\n", encoding="utf-8")
    run = grade_all(canvas["download"], canvas["tmp"] / "bad", "--roster", str(canvas["roster"]), "--marks", str(bad))
    assert run.returncode != 0 and "line 2: 5 points for ex-04-q1a, expected 0 to 2" in run.stderr


@needs_sandbox
def test_a_moodle_download_and_worksheet(tmp_path):
    download = tmp_path / "moodle"
    one = download / "Chen Mei_501_assignsubmission_file_"
    one.mkdir(parents=True)
    (one / "hw2-s001.zip").write_bytes(packed("chen.mei", "2026-12-30T10:00:00+08:00", broken=True))
    (one / "hw2-s001 (1).zip").write_bytes(packed("chen.mei", "2026-12-30T18:00:00+08:00"))
    (one / "notes.pdf").write_bytes(b"%PDF")
    flat = download / "Lin Wei_502_assignsubmission_file_hw2-s002.zip"
    flat.write_bytes(packed("lin.wei", "2026-12-30T10:00:00+08:00"))
    run, out = graded_with_roster(download, WORKSHEET_HEADER +
                                  "Participant 501,Chen Mei,chen.mei@example.edu,Submitted for grading,,32.00,Yes,,,\n"
                                  "Participant 502,Lin Wei,lin.wei@example.edu,Submitted for grading,,32.00,Yes,,,\n"
                                  "Participant 503,Wu Jie,wu.jie@example.edu,No submission,,32.00,Yes,,,\n", tmp_path)
    rows = rows_of(out / "summary.csv")
    assert list(rows) == ["chen.mei", "lin.wei", "wu.jie"]  # the worksheet's rows, keyed by the email's name
    assert rows["chen.mei"]["score"] == str(POINTS["total"])  # the later of the folder's two zips
    assert "not graded" in rows["chen.mei"]["flags"] and rows["wu.jie"]["status"] == "no submission"
    assert "notes.pdf: not a submission" in run.stdout  # nothing skipped without a line
    with (out / "moodle.csv").open(encoding="utf-8") as fh:
        table = list(csv.DictReader(fh))
    assert [r["Identifier"] for r in table] == ["Participant 501", "Participant 502", "Participant 503"]
    assert table[0]["Grade"] == str(POINTS["total"]) and table[2]["Grade"] == ""


def test_rosters_are_recognised_or_refused(tmp_path):
    plain = tmp_path / "plain.csv"
    plain.write_text("student_id,name,extension_hours\nb1,A,48\nb2,B,\n", encoding="utf-8")
    roster = lms.read_roster(plain)
    assert roster.kind == "plain" and roster.students[0].extension_hours == 48
    export = tmp_path / "moodle_export.csv"
    export.write_text("First name,Last name,ID number,Institution,Department,Email address\n"
                      "Mei,Chen,s001,NTU,ME,chen.mei@example.edu\n", encoding="utf-8")
    assert lms.read_roster(export).students[0].student_id == "s001"
    odd = tmp_path / "odd.csv"
    odd.write_text("who,what\n1,2\n", encoding="utf-8")
    with pytest.raises(ValueError, match="not a roster this grader reads"):
        lms.read_roster(odd)
    twice = tmp_path / "twice.csv"
    twice.write_text("student_id\nb1\nb1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="'b1' is on the roster twice"):
        lms.read_roster(twice)


def test_an_extension_moves_the_deadline():
    spec = course.current()
    student = lms.Student("b1", extension_hours=48)
    entry = lms.Entry(Path("x.zip"), "x.zip", "plain")

    class Report:  # what semester needs of a report
        score, total, flags, manifest_id, error, checks, notebooks = 10, 28, [], "b1", None, [], {}
        created = (spec.late.due.replace(microsecond=0) + __import__("datetime").timedelta(hours=30)).isoformat()

    graded_at = spec.late.due + __import__("datetime").timedelta(days=30)
    late = semester.Row("b1", None, "graded", Report(), entry)
    semester._lateness(late, spec, graded_at)
    assert late.late is not None and late.factor < 1
    excused = semester.Row("b1", student, "graded", Report(), entry)
    semester._lateness(excused, spec, graded_at)
    assert excused.late is None and excused.factor == 1


@needs_sandbox
def test_a_plain_folder_of_two_zips_is_one_student_with_one_grade(tmp_path):
    folder = tmp_path / "class"
    (folder / "b1").mkdir(parents=True)
    (folder / "b1" / "hw2-b1.zip").write_bytes(packed("b1", "2026-12-30T18:00:00+08:00"))
    (folder / "b1" / "hw2-b1-old.zip").write_bytes(packed("b1", "2026-12-29T18:00:00+08:00", broken=True))
    (folder / "hw2-b2.zip").write_bytes(packed("b2", "2026-12-30T18:00:00+08:00"))
    run = grade_all(folder, tmp_path / "grades")
    assert run.returncode == 0, run.stderr[-2000:]
    rows = rows_of(tmp_path / "grades" / "summary.csv")
    assert list(rows) == ["b1", "b2"]  # in the folder's order
    assert rows["b1"]["score"] == str(POINTS["total"])  # the later zip
    assert rows["b1"]["other submissions"] == "b1/hw2-b1-old.zip" and "manifest" not in rows["b2"]["flags"]
