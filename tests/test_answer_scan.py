"""The answer scan (tools/answer_scan.py) and the public checks' data: nothing the student edition ships holds an
answer of the homework, and an answer planted in any kind of file stops the build."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import answer_scan  # noqa: E402  (tools/ is not a package)
from lib.given import catalogue  # noqa: E402


@pytest.fixture(scope="module")
def answers() -> answer_scan.Answers:
    return answer_scan.handout_answers()


def test_the_edition_holds_no_answer_and_the_build_said_so(student_edition, answers):
    findings, count = answer_scan.scan(student_edition, answers)
    assert count > 40 and findings == [], [str(f) for f in findings]
    log = (student_edition.parent / "make_student.log").read_text(encoding="utf-8")
    assert f"answer scan: {count} files of the edition, none holds an answer of the homework" in log


def test_the_scan_finds_the_answers_in_the_instructors_notebooks(answers):
    """Its teeth, on the real thing: the solution notebooks' stored outputs print answers the edition must not."""
    findings, _ = answer_scan.scan(ROOT / "notebooks", answers)
    found = {(f.path, f.answer) for f in findings}
    assert ("02_joint_angles.ipynb", "lRt2s angle 1 clinical max (value, %)") in found  # "59.4 deg at 73%"
    assert ("04_questions.ipynb", "問答題一: a second Euler solution beside the first") in found
    assert any(path == "04_questions.ipynb" and "(問答題三)" in answer for path, answer in found)


def test_the_many_candidates_shortcut_finds_what_the_plain_walk_finds(answers, monkeypatch):
    """Index._survivors (numpy, for a token with many candidates) drops only candidates the plain walk would drop:
    the instructor's notebooks (answers printed in every form) give the same findings either way."""
    fast, _ = answer_scan.scan(ROOT / "notebooks", answers)
    monkeypatch.setattr(answer_scan.Index, "VECTOR_FROM", 10**9)
    plain, _ = answer_scan.scan(ROOT / "notebooks", answers)
    assert len(fast) > 20 and [str(f) for f in fast] == [str(f) for f in plain]


def _frame_text(values, fmt="{:.1f}") -> str:
    return ", ".join(fmt.format(v) for v in values)


def _plant(edition: Path, answers: answer_scan.Answers) -> dict[str, str]:
    """One answer written into a copy of the edition in each kind of file, as a leak would print it; returns
    file -> the answer the scan must name there."""
    a, t = answers.arrays, answers.tuples
    planted = {}
    # arrays in the public check data (.npz) and a loose .npy
    data = edition / "lib/given/checkdata/public.npz"
    with np.load(data) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["joints-course/0/expected"] = a["rRp2t"][5:12]
    np.savez_compressed(data, **arrays)
    planted["lib/given/checkdata/public.npz"] = "rRp2t"
    np.save(edition / "data/angles.npy", a["lRt2s ZXY angles"][40:50])
    planted["data/angles.npy"] = "lRt2s ZXY angles"
    # numbers of a .json, at full precision
    meta = json.loads((edition / "lib/given/checkdata/public.json").read_text(encoding="utf-8"))
    meta["notes"] = {"Rs": a["Rs of rRs2f"].ravel().tolist()}
    (edition / "lib/given/checkdata/public.json").write_text(json.dumps(meta), encoding="utf-8")
    planted["lib/given/checkdata/public.json"] = "Rs of rRs2f"
    # text and code: an f-string in a given docstring, a README table, a marker set's comment
    value, pct = t["lRt2s angle 1 clinical max (value, %)"]
    path = edition / "lib/given/plots.py"
    path.write_text(path.read_text(encoding="utf-8").replace('"""', f'"""Peak knee flexion {value:.1f} deg at '
                                                            f'{pct:.0f}% of the cycle.\n', 1), encoding="utf-8")
    planted["lib/given/plots.py"] = "lRt2s angle 1 clinical max (value, %)"
    rows = "\n".join(f"| {k} | " + " | ".join(f"{v:.2f}" for v in a["rRs2f ZXY angles"][k]) + " |" for k in (30, 31))
    with open(edition / "README.md", "a", encoding="utf-8") as f:
        f.write(f"\n| frame | z | x | y |\n|---|---|---|---|\n{rows}\n")
    planted["README.md"] = "rRs2f ZXY angles"
    toml = edition / "lib/given/markersets/course.toml"
    R = a["rRt2s"][60]
    toml.write_text(toml.read_text(encoding="utf-8") + "\n# knee at 60: " + np.array2string(R, precision=3) + "\n",
                    encoding="utf-8")
    planted["lib/given/markersets/course.toml"] = "rRt2s"
    # a notebook: a stream, an HTML table, an image's alt text, a figure's drawn texts, a markdown cell
    path = edition / "notebooks/03_static_offset.ipynb"
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    code[0].outputs = [nbformat.v4.new_output("stream", name="stdout",
                                              text=np.array2string(a["Rc1 of lRp2t"][10], precision=4) + "\n")]
    html = "<table>" + "".join("<tr>" + "".join(f"<td>{v:.1f}</td>" for v in row) + "</tr>"
                               for row in a["rRt2s clinical angles"][90:93]) + "</table>"
    code[1].outputs = [nbformat.v4.new_output("display_data", data={"text/html": html, "text/plain": "<table>"})]
    knee = t["rRt2s angle 1 clinical max (value, %)"]
    code[2].outputs = [nbformat.v4.new_output(
        "display_data", data={"image/png": "iVBORw0KGgo=", "text/plain": "<Figure>"},
        metadata={"image/png": {"alt": f"right knee flexion peaks at {knee[0]:.1f} deg at {knee[1]:.0f}% of the "
                                       "cycle"}})]
    code[3].outputs = [nbformat.v4.new_output(
        "display_data", data={"image/png": "iVBORw0KGgo=", "text/plain": "<Figure>"},
        metadata={"image/png": {"layout": {"texts": ["Rot2Ang solution 1: (  30.0,  48.0,  20.0)",
                                                      "        solution 2: (-150.0, 132.0, -160.0)"]}}})]
    nb.cells.append(nbformat.v4.new_markdown_cell("At gimbal lock only $t_1 + t_3 = 50^\\circ$ is left."))
    nbformat.write(nb, path)
    planted["notebooks/03_static_offset.ipynb"] = "問答題一"
    # a phrase of the earlier reviews in a given module
    path = edition / "lib/given/events.py"
    path.write_text(path.read_text(encoding="utf-8") + "\n# at lock only t1 ± t3 is determined\n", encoding="utf-8")
    planted["lib/given/events.py"] = "a phrase that answers a question"
    return planted


def test_an_answer_planted_in_each_kind_of_file_stops_the_build(student_edition, answers, tmp_path):
    edition = tmp_path / "edition"
    shutil.copytree(student_edition, edition, ignore=shutil.ignore_patterns(".git"))
    planted = _plant(edition, answers)
    with pytest.raises(SystemExit) as stop:
        answer_scan.refuse_answers(edition, answers)
    message = str(stop.value)
    assert "the edition is not handed out" in message
    findings, _ = answer_scan.scan(edition, answers)
    for path, answer in planted.items():
        assert any(f.path == path and answer in f.answer for f in findings), (path, answer, message)
        assert path in message
    in_notebook = {f.where.split(" output")[0] for f in findings if f.path == "notebooks/03_static_offset.ipynb"}
    assert len(in_notebook) == 5, in_notebook  # the stream, the table, the alt text, the figure's text, the prose
    assert {f.path for f in findings} == set(planted), sorted({f.path for f in findings} - set(planted))


def test_public_checks_of_the_handouts_quantities_run_on_another_subject(answers):
    """No array of the public data (inputs, expected results, the usual mistakes' results) is one of the
    homework's answers, and every public check of a quantity the handout asks for says which data it uses."""
    with np.load(catalogue.PUBLIC.with_suffix(".npz")) as npz:
        arrays = {k: npz[k] for k in npz.files}
    assert answer_scan.scan_arrays(arrays, answer_scan.Index(answers), "public.npz") == []
    text = catalogue.PUBLIC.with_suffix(".json").read_text(encoding="utf-8")
    assert answer_scan.scan_text(text, answer_scan.Index(answers), "public.json", "") == []
    subject = {"joint_rotations", "static_joint_rotations", "JointAngOffset", "CoordPelvis", "CoordThigh",
               "CoordShank", "CoordFoot"}
    for check in catalogue.load_checks():
        if check.function in subject or check.id in ("rot2ang-course", "convert-twice"):
            assert "synthetic" in check.what or all("synthetic" in c.label for c in check.calls), check.id


def test_returning_the_public_results_passes_no_hidden_check_on_the_course_trial(monkeypatch):
    """A submission that hands back the stored expected result of whichever public call it recognises passes the
    public checks of the handout's quantities and none of their hidden parts (on the course trial)."""
    import check_cases

    ids = ["rot2ang-course", "convert-twice", "joints-course", "static-course", "offset-rc1", "offset-rc2",
           "pelvis", "thigh", "shank", "foot"]
    public = {c.id: c for c in catalogue.load_checks()}
    # only these checks built: a check's data follows its id, not the others (tests/test_catalogue.py)
    monkeypatch.setattr(check_cases.lib_course, "CHECKS", [c for c in check_cases.lib_course.CHECKS if c.id in ids])
    built = {c.id: c for c in check_cases.build(hidden=True, secret="a course secret for this test")}
    for check_id in ids:
        calls = public[check_id].calls

        def same(x, y):
            if isinstance(x, dict) and isinstance(y, dict):
                return x.keys() == y.keys() and all(same(x[k], y[k]) for k in x)
            if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
                return np.shape(x) == np.shape(y) and np.array_equal(x, y, equal_nan=True)
            return x == y

        def replay(*args, **kwargs):
            matched = [call for call in calls if len(call.args) == len(args) and all(
                same(a, b) for a, b in zip(call.args, args) if not isinstance(a, catalogue.ResultOf))]
            if not matched:
                return calls[0].data["expected"]
            call = matched[0]
            if call.output == "frames":
                return call.data["expected"], call.data["origin"], {}
            if call.output.startswith(("joint:", "static:")):
                return {c.output.split(":")[1]: c.data["expected"][0] if c.output.startswith("static:")
                        else c.data["expected"] for c in matched}
            return call.data["expected"]

        assert catalogue.run_check(public[check_id], replay).passed, check_id
        hidden = built[check_id]
        hidden = catalogue.Check(hidden.id, hidden.function, hidden.exercise, hidden.points, hidden.what,
                                 [c for c in hidden.calls if c.hidden])
        assert hidden.calls and not catalogue.run_check(hidden, replay).passed, check_id
