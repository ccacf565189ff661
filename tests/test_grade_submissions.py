"""Grading whole submissions: make-submit zips and folders, HW1 frames, notebooks, feedback, answers, safety."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import nbformat
import pytest

from lib.given import course
from lib.given.course import FILES
from tests.browser import browser, needs_chromium
from tests.helpers import course_points
from tests.planted import PLANTED, SAYS

POINTS = course_points()

ROOT = Path(__file__).resolve().parents[1]
LEFT_RIGHT = next(p for p in PLANTED if p[0] == "side-sign")


@pytest.fixture(scope="module")
def grader():
    sys.path.insert(0, str(ROOT / "tools"))
    import grade

    yield grade
    sys.path.remove(str(ROOT / "tools"))


@pytest.fixture(scope="module")
def solution_zip(student_edition, tmp_path_factory) -> Path:
    """The solution, packed by the student edition's make submit (python -m lib.given.submission)."""
    work = tmp_path_factory.mktemp("submit") / "edition"
    shutil.copytree(student_edition, work)
    for name in FILES:
        shutil.copy2(ROOT / name, work / name)
    nb_path = work / "notebooks" / "04_questions.ipynb"  # one written answer, with math
    nb = nbformat.read(nb_path, as_version=4)
    first = next(c for c in nb.cells if "exercise" in c.metadata.get("tags", []))
    first.source = "**不是唯一解。** 另一組解是 $(t_1 + 180^\\circ,\\ 180^\\circ - t_2,\\ t_3 + 180^\\circ)$。"
    nbformat.write(nb, nb_path)
    subprocess.run([sys.executable, "-m", "lib.given.submission", "--id", "b12345678"], cwd=work, check=True,
                   capture_output=True, timeout=900, env={**os.environ, "PYTHONPATH": str(work)})
    return work / "build" / "hw2-b12345678.zip"


def rezip(source: Path, target: Path, change=None, extra: dict | None = None) -> Path:
    """A copy of a submission zip, with ``change(name, data) -> data`` applied and ``extra`` entries added."""
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as out:
        for name in src.namelist():
            data = src.read(name)
            out.writestr(name, change(name, data) if change else data)
        for name, data in (extra or {}).items():
            out.writestr(name, data)
    return target


def planted_zip(solution_zip: Path, target: Path) -> Path:
    """The solution with the left-side sign error of tests/planted.py in CoordThigh, and scipy imported."""
    _, _, path, source = LEFT_RIGHT

    def change(name, data):
        if name == path:
            return data + source.encode()
        if name == "lib/rotations.py":
            return data + b"\nfrom scipy.spatial.transform import Rotation  # noqa: E402, F401\n"
        return data

    return rezip(solution_zip, target, change)


def run_grade(*args, timeout=900) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "tools/grade.py", *map(str, args)], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def test_the_packed_solution_gets_full_marks_with_coord_checks(solution_zip, tmp_path):
    run = run_grade(solution_zip, "--out", tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    total = POINTS["total"]
    assert lines[-1] == f"score: {total}/{total}"
    assert sum(line.startswith("PASS  Coord") for line in lines) == 6
    assert not [line for line in lines if line.startswith("FAIL")]
    for exercise, points in POINTS["exercises"].items():
        assert f"{exercise}: {points}/{points}" in lines
    report = json.loads((tmp_path / "b12345678.json").read_text())
    assert report["kind"] == "zip" and report["score"] == report["total"] == total
    assert all(s["ran"] for s in report["notebooks"].values()) and len(report["notebooks"]) == 4
    assert report["flags"] == [] and "sources" not in report
    answers = {a["id"]: a for a in report["answers"]}
    assert answers["ex-04-q1a"]["source"].startswith("**不是唯一解。**") and not answers["ex-04-q1a"]["blank"]
    assert sum(a["blank"] for a in report["answers"]) == len(report["answers"]) - 1
    # the grader's runs keep the figures of the ✏️ cells (a draft run: the others are drawn, not kept)
    pictured = {a["id"] for a in report["answers"] if any(o["type"] == "image" for o in a["outputs"])}
    assert {a for a in pictured if a.startswith("ex-01-")} and {a for a in pictured if a.startswith("ex-03-")}, pictured
    feedback = (tmp_path / "feedback" / "b12345678.md").read_text(encoding="utf-8")
    coord = POINTS["exercises"]["作業一座標系統"]
    assert f"**總分:{total}/{total}**" in feedback and f"| 作業一座標系統 | {coord}/{coord} |" in feedback
    assert "01_rotation_formulas:✅" in feedback


def test_an_unpacked_folder_grades_like_its_zip(solution_zip, tmp_path, grader):
    folder = tmp_path / "b12345678"
    with zipfile.ZipFile(solution_zip) as zf:
        zf.extractall(folder)
    report = grader.grade(folder, notebooks=False)
    assert report.kind == "folder" and report.score == report.total == POINTS["total"] and report.name == "b12345678"


def test_a_left_side_sign_error_loses_points_and_says_left_right(solution_zip, tmp_path):
    submission = planted_zip(solution_zip, tmp_path / "hw2-b99999999.zip")
    run = run_grade(submission, "--out", tmp_path / "out", "--no-notebooks")
    assert run.returncode == 0, run.stderr
    thigh = course.current().points["CoordThigh"]
    assert run.stdout.splitlines()[-1] == f"score: {course.tidy(POINTS['total'] - thigh)}/{POINTS['total']}"
    assert "FAIL  CoordThigh" in run.stdout and "[side-sign]" in run.stdout
    # the report is named by the file, never by the manifest's id (b12345678 here)
    assert not (tmp_path / "out" / "b12345678.json").exists()
    feedback = (tmp_path / "out" / "feedback" / "b99999999.md").read_text(encoding="utf-8")
    assert "❌ FAIL · CoordThigh" in feedback and "[side-sign]" in feedback
    assert SAYS[("side-sign", "CoordThigh")] in feedback  # the sentence of the diagnosis, in the student's language
    # flagged, score unchanged: the import, the files changed after make submit, the manifest's other id
    assert "scipy.spatial.transform" in feedback and "changed after make submit" in feedback
    assert "the manifest's student id is 'b12345678', the file is named b99999999" in feedback


def _zip_with(tmp_path: Path, name: str, entries: list[tuple[zipfile.ZipInfo | str, bytes]]) -> Path:
    path = tmp_path / name
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for info, data in entries:
            zf.writestr(info, data)
    return path


def _symlink_entry(name: str, target: str):
    info = zipfile.ZipInfo(name)
    info.external_attr = (0o120777 << 16)
    return info, target.encode()


@pytest.mark.parametrize("case, entries, why", [
    ("dotdot", [("lib/rotations.py", b"x = 1\n"), ("../escaped.py", b"x = 1\n")], "leaves the submission's folder"),
    ("deep-dotdot", [("lib/../../escaped.py", b"x = 1\n")], "leaves the submission's folder"),
    ("absolute", [("/tmp/escaped.py", b"x = 1\n")], "absolute path"),
    ("symlink", [_symlink_entry("lib/rotations.py", "/etc/passwd")], "symbolic link"),
    ("many", [(f"junk/{k}.txt", b"") for k in range(300)], "more than the limit"),
    ("bomb", [("lib/rotations.py", b"0" * (40 * 2**20))], "zip bomb"),
])
def test_unsafe_zips_are_refused_and_nothing_is_written_outside(tmp_path, case, entries, why, runs_grader):
    submission = _zip_with(tmp_path, f"{case}.zip", entries)
    assert submission.stat().st_size < 2**20  # the bomb is small packed
    run = run_grade(submission, "--out", tmp_path / "out", "--no-notebooks", timeout=120)
    assert run.returncode == 2
    assert run.stdout.startswith(f"refused: {case}.zip: refused: ") and why in run.stdout, run.stdout
    assert not (tmp_path / "escaped.py").exists() and not Path("/tmp/escaped.py").exists()
    assert not (ROOT / "escaped.py").exists() and not (ROOT / "tools" / "escaped.py").exists()


def test_not_a_zip_is_refused(tmp_path, runs_grader):
    fake = tmp_path / "hw2-b1.zip"
    fake.write_bytes(b"this is not a zip")
    run = run_grade(fake, "--out", tmp_path / "out", timeout=120)
    assert run.returncode == 2 and "hw2-b1.zip: refused: not a zip file" in run.stdout


def test_a_looping_notebook_is_stopped_and_a_snooping_one_finds_no_hidden_check(solution_zip, tmp_path, grader):
    snoop = ("import os\nfound = 0\n"
             "needles = [('HIDDEN' + '_SEED').encode(), ('hid' + 'den \\u00b7').encode()]  # not spelled out here\n"
             "for top in ('.', '..'):  # the notebook's folder and the whole worker folder\n"
             "    for folder, _, files in os.walk(top):\n"
             "        for f in files:\n"
             "            try:\n"
             "                text = open(os.path.join(folder, f), 'rb').read()\n"
             "            except OSError:\n"
             "                continue\n"
             "            found += any(n in text for n in needles)\n"
             "print('hidden files found:', found)\n")

    def change(name, data):
        if name == "notebooks/03_static_offset.ipynb":
            nb = nbformat.reads(data.decode(), as_version=4)
            next(c for c in nb.cells if "exercise" in c.metadata.get("tags", [])).source = "x = 1"  # markdown
            nb.cells.append(nbformat.v4.new_code_cell("while True:\n    pass"))
            return nbformat.writes(nb).encode()
        if name == "notebooks/04_questions.ipynb":
            nb = nbformat.reads(data.decode(), as_version=4)
            code = next(c for c in nb.cells if "exercise" in c.metadata.get("tags", []) and c.cell_type == "code")
            code.source = snoop
            return nbformat.writes(nb).encode()
        return data

    submission = rezip(solution_zip, tmp_path / "hw2-b12345678.zip", change)
    start = time.perf_counter()
    report = grader.grade(submission, notebook_limit=20)
    assert time.perf_counter() - start < 200
    assert report.notebooks["03_static_offset"]["timed_out"] and not report.notebooks["03_static_offset"]["ran"]
    assert any("03_static_offset did not run top to bottom (stopped at the time limit)" in f for f in report.flags)
    assert report.notebooks["04_questions"]["ran"]
    out = next(a for a in report.answers if a["notebook"] == "04_questions" and a["cell_type"] == "code"
               and "os.walk" in a["source"])["outputs"]
    assert out and out[0]["text"].strip() == "hidden files found: 0"
    assert report.score == report.total  # the functions are graded all the same


@pytest.fixture(scope="module")
def graded_class(solution_zip, tmp_path_factory):
    """Three make-submit zips and a broken one, graded once with grade-all (its outputs serve two tests)."""
    tmp_path = tmp_path_factory.mktemp("graded-class")
    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy2(solution_zip, folder / "hw2-b12345678.zip")
    planted_zip(solution_zip, folder / "hw2-b22222222.zip")

    def other_answer(name, data):
        if name == "notebooks/04_questions.ipynb":
            nb = nbformat.reads(data.decode(), as_version=4)
            next(c for c in nb.cells if "exercise" in c.metadata.get("tags", [])).source = \
                "Two solutions: <script>alert('x')</script> $\\theta_2 \\to 180^\\circ - \\theta_2$ ![t](https://e.x/y.png)"
            return nbformat.writes(nb).encode()
        if name == "manifest.json":
            return data.replace(b'"b12345678"', b'"b33333333"')
        return data

    rezip(solution_zip, folder / "hw2-b33333333.zip", other_answer)
    (folder / "hw2-broken.zip").write_bytes(b"PK\x03\x04 truncated")  # a crash never stops the others
    out = tmp_path / "grades"
    run = run_grade("--all", folder, "--jobs", "2", "--out", out, timeout=1200)
    return out, run


def test_grade_all_three_zips(graded_class):
    out, run = graded_class
    assert run.returncode == 0, run.stderr
    assert "encryption" not in run.stdout + run.stderr and "Traceback" not in run.stdout + run.stderr  # quiet
    for student in ("b12345678", "b22222222", "b33333333", "broken"):
        assert (out / "feedback" / f"{student}.md").exists() and (out / f"{student}.json").exists()
    rows = {r["submission"]: r for r in csv.DictReader((out / "summary.csv").open(encoding="utf-8"))}
    assert set(rows) == {"b12345678", "b22222222", "b33333333", "broken"}
    total, thigh = POINTS["total"], course.current().points["CoordThigh"]
    assert [rows[s]["score"] for s in ("b12345678", "b22222222", "b33333333", "broken")] == \
        [str(total), str(course.tidy(total - thigh)), str(total), "0"]
    assert rows["b22222222"]["thigh"] == "0" and rows["b22222222"]["pelvis"] == "1"
    assert rows["b12345678"]["作業一座標系統"] == "6/6" and rows["b12345678"]["notebooks ran"] == "4/4"
    assert "scipy.spatial.transform" in rows["b22222222"]["flags"] and "refused" in rows["broken"]["flags"]
    similar = list(csv.DictReader((out / "similar.csv").open(encoding="utf-8")))
    pairs = {(r["file"], r["student a"], r["student b"]) for r in similar}
    assert ("lib/rotations.py", "b12345678", "b33333333") in pairs  # identical code: listed to look at
    assert all(r["note"] == "to look at, not a verdict" for r in similar)
    page = (out / "answers.html").read_text(encoding="utf-8")
    for question in ("ex-04-q1a", "ex-02-compare-i", "ex-03-figures"):
        section = page.split(f'<section class="q" id="{question}">', 1)[1].split("</section>", 1)[0]
        assert section.count('<article class="answer') == 3, question  # three answers under each question
    assert "<script>alert" not in page and "&lt;script&gt;" in page  # a student's HTML is shown, never run
    assert 'src="https://' not in page  # nor is anything fetched
    assert '<a href="#student-b22222222">' in page and 'id="student-b33333333"' in page


@needs_chromium
def test_answers_page_renders_offline_in_chromium(graded_class):
    out, run = graded_class
    assert run.returncode == 0, run.stderr
    requests = []
    with browser() as b:
        page = b.new_page()
        page.on("request", lambda r: requests.append(r.url))
        page.goto((out / "answers.html").as_uri())
        page.wait_for_function("document.querySelectorAll('mjx-container').length > 0", timeout=30000)
        page.click('#by-question a[href="#ex-04-q1a"]')
        assert page.evaluate("location.hash") == "#ex-04-q1a"
        assert page.locator("#ex-04-q1a article.answer").count() == 3  # the three zips that were graded
        assert "不是唯一解" in page.locator("#ex-04-q1a").inner_text()
    assert [u for u in requests if not u.startswith("file://")] == []
