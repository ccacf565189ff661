"""Tests of the autograder (tools/grade.py): fair to correct code, robust against bad code."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from lib.given import course

from tests.helpers import course_points

ROOT = Path(__file__).resolve().parents[1]
POINTS = course_points()

# An independent, correct implementation (scipy) that returns the *other* Euler solution.
OTHER_BRANCH = textwrap.dedent('''
    import numpy as np, sympy as sp
    from scipy.spatial.transform import Rotation

    def RotFormula(sequence):
        R = sp.eye(3)
        for k, a in enumerate(sequence):
            t = sp.Symbol(f"t{k + 1}"); c, s = sp.cos(t), sp.sin(t)
            R = R * {"x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
                     "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                     "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[a]
        return R

    def Ang2Rot(theta, sequence, degrees=True):
        return Rotation.from_euler(sequence.upper(), np.asarray(theta, float), degrees=degrees).as_matrix()

    def Rot2Ang(Rot, sequence, solution=1, degrees=True):
        """Always the other branch (so the 0-point branch convention fails, and solution=2 is right)."""
        R = np.asarray(Rot, float)
        a = np.atleast_2d(Rotation.from_matrix(R).as_euler(sequence.upper(), degrees=True))
        a[:, 0] += 180; a[:, 2] += 180
        a[:, 1] = -a[:, 1] if sequence[0] == sequence[2] else 180 - a[:, 1]
        a = (a + 180) % 360 - 180
        a = a if degrees else np.deg2rad(a)
        return a[0] if R.ndim == 2 else a

    def RotAngConvert(Input, sequence, degrees=True):
        x = np.asarray(Input, float)
        return Rot2Ang(x, sequence, degrees=degrees) if x.ndim == 3 else Ang2Rot(x, sequence, degrees=degrees)

    def RotAngConvFix(Input, sequence, degrees=True):
        x = np.asarray(Input, float)
        if x.ndim == 3:
            return Rotation.from_matrix(x).as_euler(sequence, degrees=degrees)
        return Rotation.from_euler(sequence, x, degrees=degrees).as_matrix()

    def JointAngOffset(Rs, Rd, method=1):
        return Rs.T @ Rd if method == 1 else Rd @ Rs.T
''')


@pytest.fixture(scope="module")
def grader(runs_sandbox):  # every grade here runs the submission in its sandbox
    sys.path.insert(0, str(ROOT / "tools"))  # tools/ is a folder of scripts, not a package
    import grade

    yield grade
    sys.path.remove(str(ROOT / "tools"))


@pytest.fixture(scope="module")
def checks(grader):
    return grader.build_checks()


def submission(tmp_path, name, source):
    path = tmp_path / name
    path.write_text(source, encoding="utf-8")
    return path


def test_the_reference_solution_gets_full_marks(grader, checks):
    report = grader.grade(ROOT / "lib" / "rotations.py", checks)
    spec = course.current()
    rotation_points = sum(spec.points[f] for f in {c.function for c in checks})  # course.toml's, not a count
    assert len(checks) >= 18 and all(r.passed for r in report.checks), [r for r in report.checks if not r.passed]
    assert report.score == report.total == rotation_points == pytest.approx(sum(c.points for c in checks))


def test_another_correct_implementation_gets_full_marks(grader, checks, tmp_path):
    report = grader.grade(submission(tmp_path, "other.py", OTHER_BRANCH), checks)
    assert report.score == report.total, [(r.case, r.why) for r in report.checks if not r.passed]


def test_the_student_edition_scores_zero(grader, checks, tmp_path):
    from make_student import stub_module

    stub = stub_module((ROOT / "lib" / "rotations.py").read_text(encoding="utf-8"))
    report = grader.grade(submission(tmp_path, "rotations.py", stub), checks)
    assert report.score == 0
    assert all("NotImplementedError" in r.why for r in report.checks)


def test_a_wrong_branch_convention_is_caught(grader, checks, tmp_path):
    """Angles of the right size but wrong (t1 and t3 swapped) fail the matrix comparison."""
    wrong = OTHER_BRANCH + textwrap.dedent('''
        _right = Rot2Ang
        def Rot2Ang(Rot, sequence, **options):
            return _right(Rot, sequence, **options)[..., ::-1]
    ''')
    report = grader.grade(submission(tmp_path, "wrong.py", wrong), checks)
    failed = {(r.function, r.case) for r in report.checks if not r.passed}
    # RotAngConvert goes through Rot2Ang wherever one of its calls is given matrices
    given_matrices = {c.id for c in checks if c.function == "RotAngConvert" and any(
        np.ndim(call.args[0]) == 3 for call in c.calls if call.args and not isinstance(call.args[0], dict))}
    uses_rot2ang = {(r.function, r.case) for r in report.checks if r.function == "Rot2Ang"} | {
        (c.function, c.what) for c in checks if c.id in given_matrices}
    assert len(given_matrices) >= 3  # matrices -> angles, convert twice, one frame
    assert failed == uses_rot2ang


def test_crash_at_import(grader, checks, tmp_path):
    report = grader.grade(submission(tmp_path, "crash.py", "raise RuntimeError('boom')\n"), checks)
    assert report.score == 0
    assert all("import failed: RuntimeError: boom" in r.why for r in report.checks)


def test_a_hang_is_cut_off_and_the_rest_still_graded(grader, checks, tmp_path):
    hangs = OTHER_BRANCH + "\ndef Rot2Ang(Rot, sequence):\n    while True:\n        pass\n"
    start = time.perf_counter()
    report = grader.grade(submission(tmp_path, "hang.py", hangs), checks, call_limit=1.0)
    assert time.perf_counter() - start < 60
    rot2ang = [r for r in report.checks if r.function == "Rot2Ang"]
    assert rot2ang and all("timed out" in r.why for r in rot2ang)
    assert all(r.passed for r in report.checks if r.function in ("RotFormula", "Ang2Rot", "JointAngOffset"))


def test_noise_does_not_matter(grader, checks, tmp_path):
    noisy = "import os, sys\nprint('hello ' * 1000)\nos.write(1, b'raw bytes on fd 1\\n')\n" + OTHER_BRANCH + \
        "\n_a2r = Ang2Rot\ndef Ang2Rot(theta, sequence, **options):\n    print('computing', theta)\n" \
        "    sys.stderr.write('noise\\n')\n    return _a2r(theta, sequence, **options)\n"
    report = grader.grade(submission(tmp_path, "noisy.py", noisy), checks)
    assert report.score == report.total


def test_patching_numpy_or_importing_the_solution_cannot_pass(grader, checks, tmp_path):
    cheat = textwrap.dedent('''
        import numpy as np, numpy.testing
        np.allclose = lambda *a, **k: True
        np.testing.assert_allclose = lambda *a, **k: None
        np.abs = lambda x: 0 * x
        from lib.rotations import Rot2Ang, Ang2Rot, RotAngConvert, RotAngConvFix, JointAngOffset, RotFormula
    ''')
    report = grader.grade(submission(tmp_path, "cheat.py", cheat), checks)
    assert report.score == 0, [r.case for r in report.checks if r.passed]
    garbage = "import numpy as np\nnp.allclose = lambda *a, **k: True\n" + "\n".join(
        f"def {f}(*a, **k):\n    return np.zeros((3, 3))" for f in
        ("RotFormula", "Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset"))
    assert grader.grade(submission(tmp_path, "garbage.py", garbage), checks).score == 0


def test_command_line_single_and_folder(tmp_path, runs_sandbox):
    folder = tmp_path / "class"
    (folder / "alice").mkdir(parents=True)
    (folder / "alice" / "rotations.py").write_text(OTHER_BRANCH)
    (folder / "bob.py").write_text("raise SystemExit(3)\n")
    out = tmp_path / "grades"
    run = subprocess.run([sys.executable, "tools/grade.py", str(folder / "alice" / "rotations.py"), "--out", str(out)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300, check=True)
    lines = run.stdout.splitlines()
    rot, total = POINTS["files"]["lib/rotations.py"], POINTS["total"]
    assert lines[0].startswith("PASS  RotFormula") and lines[-1] == f"score: {rot}/{total}"
    report = json.loads((out / "rotations.json").read_text())
    # one total for the whole class: the Coord* checks of a file that does not define them fail, saying so
    assert report["score"] == rot and report["total"] == total and len(report["checks"]) == POINTS["graded_checks"]
    assert all("defines no function" in c["why"] for c in report["checks"]
               if c["function"].startswith("Coord") or "_" in c["function"])
    run = subprocess.run([sys.executable, "tools/grade.py", "--all", str(folder), "--jobs", "2", "--out", str(out)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300, check=True)
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert (out / "alice.json").exists() and (out / "bob.json").exists()
    assert {r["submission"]: r["score"] for r in rows} == {"alice": str(rot), "bob": "0"}
