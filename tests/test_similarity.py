"""The grader's helpers: the similarity measure (tools/similarity.py) and the rotation-library flag."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from tests.test_grade import OTHER_BRANCH

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tools():
    sys.path.insert(0, str(ROOT / "tools"))
    import make_student
    import similarity
    import submissions

    yield similarity, submissions, make_student
    sys.path.remove(str(ROOT / "tools"))


def test_renaming_and_comments_do_not_hide_a_copy(tools):
    similarity, _, make_student = tools
    reference = (ROOT / "lib" / "rotations.py").read_text(encoding="utf-8")
    disguised = re.sub(r"\btheta\b", "angles", reference)
    disguised = re.sub(r"\bsequence\b", "order", disguised)
    disguised = re.sub(r"#[^\n]*", "# my own comment", disguised)
    template = make_student.stub_module(reference)
    pairs = similarity.similar_pairs({"a": reference, "b": disguised, "c": OTHER_BRANCH}, template)
    assert [(a, b) for _, a, b in pairs] == [("a", "b")]
    assert pairs[0][0] >= 0.95
    common = similarity.fingerprints(template)
    independent = similarity.similarity(similarity.fingerprints(reference) - common,
                                        similarity.fingerprints(OTHER_BRANCH) - common)
    assert independent < 0.1


def test_the_template_alone_is_not_similarity(tools):
    similarity, _, make_student = tools
    template = make_student.stub_module((ROOT / "lib" / "rotations.py").read_text(encoding="utf-8"))
    # two students who only filled one function differently share the template, which does not count
    stub = make_student.stub_line("JointAngOffset")
    assert stub in template
    a = template.replace(stub, "return Rs.T @ Rd if method == 1 else Rd @ Rs.T")
    b = template.replace(stub,
                         "if method == 1:\n        return np.transpose(Rs) @ Rd\n    return Rd @ np.transpose(Rs)")
    assert similarity.similar_pairs({"a": a, "b": b}, template) == []


def test_rotation_library_imports_are_found(tools, tmp_path):
    _, submissions, _ = tools
    found = submissions.imported_modules(
        "import numpy as np\nfrom scipy.spatial import transform\nimport transforms3d.euler as t3d\n"
        "from scipy.spatial.transform import Rotation as R\nfrom . import local\n")
    assert {"scipy.spatial.transform", "transforms3d.euler", "numpy"} <= found and "local" not in found
    assert submissions.imported_modules("def broken(:\n") == set()
    path = tmp_path / "Function.py"
    path.write_text(OTHER_BRANCH)
    sub = submissions.open_submission(path)
    try:
        assert submissions.rotation_imports(sub) == ([("Function.py", "scipy.spatial.transform")], [])
    finally:
        sub.close()


def _report(sources=None, written=None):
    sys.path.insert(0, str(ROOT / "tools"))
    import grade

    answers = [{"id": ex, "notebook": "04_questions", "cell": 1, "cell_type": "markdown", "source": text,
                "outputs": [], "blank": False} for ex, text in (written or {}).items()]
    return grade.Report(submission="x", sources=sources or {}, answers=answers)


def test_three_who_share_one_source_are_one_cluster_and_written_answers_count(tools, tmp_path):
    import grade_reports

    reference = (ROOT / "lib" / "rotations.py").read_text(encoding="utf-8")
    own = {"g": _report({"lib/rotations.py": OTHER_BRANCH})}  # an independent solution: like none of them
    shared_answer = "兩組解:t2 與 180° − t2,t1、t3 跟著加 180°;矩陣相同,所以答案不唯一。"
    named = {"a": _report({"lib/rotations.py": reference}), "b": _report({"lib/rotations.py": reference}),
             "c": _report({"lib/rotations.py": re.sub(r"\btheta\b", "angles", reference)}),
             "d": _report(written={"ex-04-q1a": shared_answer}),
             "e": _report(written={"ex-04-q1a": shared_answer.replace("。", ".") + " "}),  # punctuation, spaces
             "f": _report(written={"ex-04-q1a": "只有一組解。" * 3})} | own
    path = grade_reports.write_similar(named, tmp_path)
    import csv

    rows = list(csv.DictReader(path.open(encoding="utf-8")))
    pairs = {(r["student a"], r["student b"]): r for r in rows}
    assert {("a", "b"), ("a", "c"), ("b", "c")} <= set(pairs)
    assert len({pairs[p]["cluster"] for p in (("a", "b"), ("a", "c"), ("b", "c"))}) == 1  # one group of three
    assert pairs[("d", "e")]["file"] == "ex-04-q1a"  # identical written answers, once normalised
    assert not [p for p in pairs if "f" in p or any(s in p for s in own)]
    assert grade_reports.clusters([("a", "b"), ("b", "c"), ("d", "e")]) == [["a", "b", "c"], ["d", "e"]]
    page = (tmp_path / "similar.html").read_text(encoding="utf-8")
    assert "Cluster 1: a, b, c" in page and "shared line(s)" in page and "Cluster 2: d, e" in page
