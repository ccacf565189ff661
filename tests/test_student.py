"""The student edition (tools/make_student.py): no solution left, and it runs to the first exercise."""

from __future__ import annotations

import ast
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np

import jupytext
import nbformat
import pytest

from lib.given import messages
from lib.given.course import FILES
from lib.given.messages import read, say, t
from lib.given.nbrun import execute
from tests.conftest import _built_once
from tests.planted import PLANTED

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def edition(student_edition) -> Path:
    return student_edition


@pytest.fixture(scope="session")
def solution_run(student_edition, tmp_path_factory, worker_id) -> Path:
    """The edition with the solution's files copied in (``work/``, :func:`_working_copy`), each notebook executed
    once per test run by the students' own tool, ``jupyter nbconvert --execute`` (kernel in ``notebooks/``, the
    copy's lib on PYTHONPATH): ``work/notebooks/<stem>.out.ipynb``, and ``nbconvert.json`` (each notebook's
    return code and the tail of its stderr). Read by the two tests that ran it each before."""
    def build(folder):
        work = _working_copy(student_edition, folder)
        runs = {}
        for path in sorted((work / "notebooks").glob("*.ipynb")):
            run = subprocess.run([sys.executable, "-m", "jupyter", "nbconvert", "--to", "notebook", "--execute",
                                  "--output", f"{path.stem}.out", str(path)], cwd=work / "notebooks",
                                 capture_output=True, text=True, timeout=600,
                                 env={**os.environ, "PYTHONPATH": str(work)})
            runs[path.stem] = {"returncode": run.returncode, "stderr": run.stderr[-1500:]}
        (folder / "nbconvert.json").write_text(json.dumps(runs), encoding="utf-8")

    return _built_once(tmp_path_factory, worker_id, "solution-run", build)


#: appended to each stub notebook run by :func:`stub_run`: where the kernel's lib came from
_WHERE_FROM = "import lib, lib.rotations\nprint(lib.__file__, lib.rotations.__file__)"


@pytest.fixture(scope="session")
def stub_run(student_edition, tmp_path_factory, worker_id) -> Path:
    """Each notebook of the edition as handed out (stubs), executed once per test run as on a hub: a copy of the
    edition in ``edition/``, a kernel started in its ``notebooks/`` with no PYTHONPATH, raising at a failing cell
    not tagged ``raises-exception``; with one last cell (:data:`_WHERE_FROM`) printing where ``lib`` and
    ``lib.rotations`` came from. The executed notebooks: ``<stem>.ipynb``."""
    def build(folder):
        edition = folder / "edition"
        shutil.copytree(student_edition, edition, symlinks=True)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        for path in sorted((edition / "notebooks").glob("*.ipynb")):
            nb = nbformat.read(path, as_version=4)
            nb.cells.append(nbformat.v4.new_code_cell(_WHERE_FROM))
            nbformat.write(execute(nb, path.parent, env=env), folder / path.name)  # raises at an untagged error

    return _built_once(tmp_path_factory, worker_id, "stub-run", build)


def split_lines(source: str, names) -> tuple[set[str], set[str]]:
    """Stripped, non-trivial lines inside the bodies of the named functions, and all other lines."""
    tree = ast.parse(source)
    lines = source.splitlines()
    inside = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name in names:
            start = node.body[1].lineno if isinstance(node.body[0], ast.Expr) else node.body[0].lineno
            inside |= set(range(start - 1, node.end_lineno))
    secret = {lines[k].strip() for k in inside if len(lines[k].strip()) > 12}
    other = {ln.strip() for k, ln in enumerate(lines) if k not in inside}
    return secret, other


def test_make_student_is_quiet(edition):
    """One line per notebook, the answer scan, the folder with its zip, the git repository: no kernel noise (TCP
    warning, ZMQ traceback)."""
    log = (edition.parent / "make_student.log").read_text(encoding="utf-8")
    assert "encryption" not in log and "Traceback" not in log and "WARNING" not in log, log
    assert len(log.splitlines()) == len(list((ROOT / "notebooks").glob("*.py"))) + 3, log


def test_make_check_takes_function_names(edition):
    """make check Rot2Ang CoordThigh: the self-check of those two (the names are no make targets); make check:
    of every function (make -n: what it would run, nothing installed)."""
    def dry(*goals):
        run = subprocess.run(["make", "-n", *goals], cwd=edition, capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, run.stderr
        return [ln for ln in run.stdout.splitlines() if "lib.given.selfcheck" in ln]

    assert [ln.split("lib.given.selfcheck")[1].split() for ln in dry("check", "Rot2Ang", "CoordThigh")] == \
        [["Rot2Ang", "CoordThigh"]]
    assert [ln.split("lib.given.selfcheck")[1].split() for ln in dry("check")] == [[]]


def test_layout(edition):
    for name in ("README.md", "Makefile", "env.mk", "requirements.txt", "environment.yml", "data/walking.c3d",
                 *FILES, "lib/given/__init__.py", "tests/test_rotations.py", "notebooks/01_rotation_formulas.py",
                 "lib/given/selfcheck.py", "lib/given/submission.py", "lib/given/checkdata/public.json", "lib/given/checkdata/public.npz"):
        assert (edition / name).exists(), name
    makefile = (edition / "Makefile").read_text()
    # the student's targets run the plain Python commands the README gives for Windows
    assert "\t@$(BIN)/python -m lib.given.selfcheck $(CHECKED)\n" in makefile and \
        "\t@$(BIN)/python -m lib.given.submission\n" in makefile
    readme = (edition / "README.md").read_text(encoding="utf-8")
    for command in ("make check", "make submit", "check(", "python -m lib.given.selfcheck", "python -m lib.given.submission"):
        assert command in readme, command


@pytest.mark.parametrize("module", ["rotations", "segments"])
def test_no_solution_code_remains(edition, module):
    solution = (ROOT / "lib" / f"{module}.py").read_text(encoding="utf-8")
    student = (edition / "lib" / f"{module}.py").read_text(encoding="utf-8")
    tree = ast.parse(solution)
    marked = {n.targets[0].id: ast.literal_eval(n.value) for n in tree.body
              if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") in ("__exercises__", "__solution_only__")}
    exercises, helpers = marked["__exercises__"], marked["__solution_only__"]
    assert exercises
    # every exercise keeps its signature and docstring and only raises
    student_tree = ast.parse(student)
    defs = {n.name: n for n in student_tree.body if isinstance(n, ast.FunctionDef)}
    for name in exercises:
        node = defs[name]
        assert ast.get_docstring(node), name
        assert len(node.body) == 2 and isinstance(node.body[1], ast.Raise), name
        original = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == name)
        assert ast.dump(node.args) == ast.dump(original.args), f"{name}: signature changed"
    assert not set(helpers) & set(defs), "solution-only helpers were kept"
    # no line of a solution body survives (unless the same line also stands outside the solution)
    secret, elsewhere = split_lines(solution, set(exercises) | set(helpers))
    kept = (secret - elsewhere) & {ln.strip() for ln in student.splitlines()}
    assert not kept, kept


def _regions(source: str) -> list[str]:
    """The lines inside the ``# BEGIN SOLUTION`` ... ``# END SOLUTION`` regions of a cell's source."""
    inside, lines = False, []
    for line in source.splitlines():
        if line.strip().startswith("# BEGIN SOLUTION"):
            inside = True
        elif line.strip().startswith("# END SOLUTION"):
            inside = False
        elif inside and not line.strip().startswith("# starter:"):
            lines.append(line.strip())
    return lines


def _solution_parts(source: Path):
    """(answer texts and lines, the other lines) of a solution notebook: solution cells, regions,
    instructor-only cells; and every line of the rest."""
    secret, other = set(), set()
    for cell in jupytext.read(source).cells:
        tags = cell.metadata.get("tags", [])
        if "solution" in tags or "instructor-only" in tags:
            secret |= {ln.strip() for ln in cell.source.splitlines()}
        else:
            region = set(_regions(cell.source))
            secret |= region
            other |= {ln.strip() for ln in cell.source.splitlines()} - region
    significant = {ln for ln in secret - other if len(ln) > 12 and not ln.startswith("# %%")}
    return significant, other


def test_notebooks_hold_no_solution_source(edition):
    """No line of a solution cell, a solution region or an instructor-only cell is in the student notebooks."""
    for source in sorted((ROOT / "notebooks").glob("*.py")):
        secret, _ = _solution_parts(source)
        nb = nbformat.read(edition / "notebooks" / f"{source.stem}.ipynb", as_version=4)
        lines = {ln.strip() for c in nb.cells for ln in c.source.splitlines()}
        assert not secret & lines, (source.name, sorted(secret & lines)[:5])
        assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"
                   and not {"illustration", "prose"} & set(c.metadata.get("tags", []))), "outputs beyond the illustrations"
        pair = jupytext.read(edition / "notebooks" / source.name)
        assert [c.source.strip() for c in pair.cells] == [c.source.strip() for c in nb.cells]


def _prose(cells) -> list[tuple[list, str]]:
    """(tags, the Markdown shown) of each ``prose`` cell the edition has (instructor-only ones are not in it)."""
    return [(c.metadata.get("tags", []), "".join(o.get("data", {}).get("text/markdown", "") for o in c.get("outputs", [])))
            for c in cells if c.cell_type == "code" and "prose" in c.metadata.get("tags", [])
            and "instructor-only" not in c.metadata.get("tags", [])]


def test_prose_that_states_the_students_results_is_theirs_to_write(edition, solution_run):
    """A prose cell keeps the instructor's sentence only when it needs no graded function (it ran on the unfinished
    lib: given data alone); one that states what the student computes (the course trial's are the homework's
    answers) shows the note, and the student's own run writes it: with the solution in, the instructor's sentence."""
    sys.path.insert(0, str(ROOT / "tools"))
    from make_student import PROSE_UNSHOWN

    kept, left = [], []
    for stem, cells in _student_cells(edition):
        instructor = nbformat.read(ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
        for (tags, shown), (_, theirs) in zip(_prose(cells), _prose(instructor.cells), strict=True):
            if shown == PROSE_UNSHOWN:
                left.append((stem, theirs))
            else:
                assert "raises-exception" not in tags and shown == theirs, (stem, shown[:200])
                kept.append((stem, shown))
    said = " ".join(text for stem, text in left if stem.startswith("02"))
    assert "膝屈曲到約" in said and "索引" in said  # the knee's peaks; the gait cycle (from the student's CoordPelvis)
    assert any("力板" in text for stem, text in kept if stem.startswith("02"))  # the plates: given data
    nb = nbformat.read(solution_run / "work" / "notebooks" / "02_joint_angles.out.ipynb", as_version=4)
    assert [shown for _, shown in _prose(nb.cells)] == \
        [shown for _, shown in _prose(nbformat.read(ROOT / "notebooks" / "02_joint_angles.ipynb", as_version=4).cells)]


def test_a_prose_cell_whose_sentence_changes_without_the_solution_is_emptied():
    sys.path.insert(0, str(ROOT / "tools"))
    from make_student import PROSE_UNSHOWN, keep_given_prose

    def notebook(*texts):
        cells = [nbformat.v4.new_code_cell("say(...)", metadata={"tags": ["prose"]}) for _ in texts]
        for cell, text in zip(cells, texts):
            cell.outputs = [nbformat.v4.new_output("display_data", data={"text/markdown": text})] if text else \
                [nbformat.v4.new_output("error", ename="NameError", evalue="x", traceback=[])]
        return nbformat.v4.new_notebook(cells=cells)

    nb = notebook("2 plates", "knee 68 deg", "cycle 0-110")
    assert keep_given_prose(nb, notebook("2 plates", "knee nan deg", None)) == [1, 2]
    assert nb.cells[0].outputs[0].data["text/markdown"] == "2 plates"
    assert [c.outputs[0].data["text/markdown"] for c in nb.cells[1:]] == [PROSE_UNSHOWN] * 2


def test_no_answer_reaches_the_student_edition_even_run_with_the_solution(solution_run):
    """Run the student notebooks with the reference lib: no output of a solution cell or region of the
    instructor's stored run appears, and every notebook runs without an error (no scaffolding needs an answer)."""
    ran = json.loads((solution_run / "nbconvert.json").read_text(encoding="utf-8"))
    for source in sorted((ROOT / "notebooks").glob("*.py")):
        instructor = nbformat.read(ROOT / "notebooks" / f"{source.stem}.ipynb", as_version=4)
        answer_out, other_out = set(), set()
        for cell in instructor.cells:
            if cell.cell_type != "code":
                continue
            tags = cell.metadata.get("tags", [])
            texts = {ln.strip() for o in cell.outputs for ln in
                     (o.get("text", "") + str(o.get("data", {}).get("text/plain", ""))).splitlines()}
            if "solution" in tags or "instructor-only" in tags or "# BEGIN SOLUTION" in cell.source:
                answer_out |= texts
            else:
                other_out |= texts
        answer_out = {t for t in answer_out - other_out if len(t) > 12 and not t.startswith("<Figure size")}
        if "tags=[\"prompt\"" in source.read_text(encoding="utf-8"):  # a notebook with exercises
            assert answer_out, source.name  # the instructor's answers print something to look for
        assert ran[source.stem]["returncode"] == 0, (source.name, ran[source.stem]["stderr"])
        nb = nbformat.read(solution_run / "work" / "notebooks" / f"{source.stem}.out.ipynb", as_version=4)
        errors = [(k, o.ename) for k, c in enumerate(nb.cells) if c.cell_type == "code" for o in c.outputs
                  if o.output_type == "error"]
        assert not errors, (source.name, errors)
        shown = {ln.strip() for c in nb.cells if c.cell_type == "code" for o in c.outputs
                 for ln in (o.get("text", "") + str(o.get("data", {}).get("text/plain", ""))).splitlines()}
        assert not answer_out & shown, (source.name, sorted(answer_out & shown)[:5])


def _student_cells(edition):
    for path in sorted((edition / "notebooks").glob("*.ipynb")):
        yield path.stem, nbformat.read(path, as_version=4).cells


def test_every_prompt_is_distinct_and_says_what_to_do(edition):
    prompts = [c.source.strip() for _, cells in _student_cells(edition) for c in cells
               if "prompt" in c.metadata.get("tags", [])]
    assert len(prompts) >= 20 and len(set(prompts)) == len(prompts)
    assert all(p.startswith("**✏️") and len(p) > 60 for p in prompts), [p[:40] for p in prompts if len(p) <= 60]
    # every ✏️ answer cell follows its own exercise's prompt, and carries that exercise's id
    for stem, cells in _student_cells(edition):
        current = None
        for cell in cells:
            tags = cell.metadata.get("tags", [])
            if "prompt" in tags:
                current = next(t for t in tags if t.startswith("ex-"))
            elif "exercise" in tags:
                ident = next(t for t in tags if t.startswith("ex-"))
                assert current and re.fullmatch(re.escape(current) + r"(-\d+)?", ident), (stem, ident, current)


#: Each part of the handout the student does, and the exercise (prompt id) that asks for it.
HANDOUT_PARTS = {
    "習題一 RotFormula": "ex-01-rotformula",
    "習題一 derive the inverse formulas (zxy)": "ex-01-inverse-zxy",
    "習題一 derive the inverse formulas (yxy)": "ex-01-inverse-yxy",
    "習題二 Ang2Rot": "ex-01-ang2rot",
    "習題二 Rot2Ang": "ex-01-rot2ang",
    "習題二 RotAngConvert": "ex-02-convert",
    "習題二 RotAngConvFix": "ex-02-convfix",
    "習題二 comparison (i)": "ex-02-compare-i",
    "習題二 comparison (ii)": "ex-02-compare-ii",
    "習題二 comparison (iii)": "ex-02-compare-iii",
    "作業一 Coord*": "ex-02-coord",
    "習題三 JointAngOffset": "ex-03-offset",
    "習題三 the figures": "ex-03-figures",
    "問答題一": "ex-04-q1a",
    "問答題一 the other solution": "ex-04-q1b",
    "問答題二": "ex-04-q2a",
    "問答題三": "ex-04-q3a",
}


def test_each_part_of_the_handout_has_an_exercise(edition):
    ids = {t for _, cells in _student_cells(edition) for c in cells if "prompt" in c.metadata.get("tags", [])
           for t in c.metadata["tags"] if t.startswith("ex-")}
    assert not [part for part, ident in HANDOUT_PARTS.items() if ident not in ids]
    # the three comparisons ask the handout's question, and the student's computation answers it
    for ident in ("ex-02-compare-i", "ex-02-compare-ii", "ex-02-compare-iii"):
        cells = dict(_student_cells(edition))["02_joint_angles"]
        prompt = next(c for c in cells if ident in c.metadata.get("tags", []) and "prompt" in c.metadata["tags"])
        assert "是否一致" in prompt.source and "為什麼" in prompt.source
        answers = [c for c in cells if any(t == ident or t.startswith(ident + "-") for t in c.metadata.get("tags", []))
                   and "exercise" in c.metadata["tags"]]
        assert {c.cell_type for c in answers} == {"code", "markdown"}, ident




def test_no_student_page_refers_to_a_figure_it_lacks(edition):
    """Prose (not a prompt or hint: those ask for figures) that speaks of a figure or a player is followed by a
    code cell that shows one, or says that the edition keeps no output of it (a figure of a homework result):
    the student site is not executed, only its illustrations keep their outputs."""
    sys.path.insert(0, str(ROOT / "tools"))
    from exercises import FIGURE_WORDS, UNSHOWN

    for stem, cells in _student_cells(edition):
        for k, cell in enumerate(cells):
            tags = cell.metadata.get("tags", [])
            if cell.cell_type != "markdown" or "prompt" in tags or "exercise" in tags or \
                    cell.source.startswith("<details>"):
                continue
            if not any(w in cell.source for w in FIGURE_WORDS):
                continue
            following = next((c for c in cells[k + 1:] if c.cell_type == "code"), None)
            shown = following is not None and any(
                "image/png" in o.get("data", {}) or "text/html" in o.get("data", {}) for o in following.outputs)
            widget = following is not None and "nbval-ignore-output" in following.metadata.get("tags", [])
            assert shown or widget or cell.source.endswith(UNSHOWN), (stem, k, cell.source[:120])
            assert not (shown and UNSHOWN in cell.source), (stem, k)


def test_the_student_lib_gives_no_algorithm_away(edition):
    student = (edition / "lib" / "rotations.py").read_text(encoding="utf-8")
    for secret in ("Levi-Civita", "R_i(t1)ᵀ R", "180° - t2", "t1 and t3 shifted"):
        assert secret not in student, secret


def test_the_generator_refuses_an_exercise_without_its_own_prompt():
    sys.path.insert(0, str(ROOT / "tools"))
    from exercises import ExerciseError, student_cells

    md, code = nbformat.v4.new_markdown_cell, nbformat.v4.new_code_cell

    def tagged(cell, *tags):
        cell.metadata["tags"] = list(tags)
        return cell

    prompt = tagged(md("**✏️ 練習**:推導 t2 的兩個解,並用 sympy 驗證你的式子。"), "prompt", "ex-a")
    answer = tagged(md("t2 = asin R(3,2)"), "solution")
    region = code("x = 1\n# BEGIN SOLUTION\ny = 2\n# END SOLUTION\n")
    cases = {
        "outside any exercise": [md("## 1. heading"), answer],
        "no answer": [prompt, md("## next section")],
        "is empty": [tagged(md("**✏️ 練習**:"), "prompt", "ex-b"), answer],
        "given twice": [prompt, answer, prompt, answer],
        "without": [prompt, code("# BEGIN SOLUTION\ny = 2\n")],
        "no check": [tagged(md("**✏️ 練習**:在 lib 裡完成 RotFormula,回傳 sympy 的矩陣。"), "prompt", "ex-c", "in-lib")],
    }
    for why, cells in cases.items():
        with pytest.raises(ExerciseError, match=why):
            student_cells(cells, "09_test")
    out = student_cells([prompt, answer, region], "09_test")
    assert [c.metadata.get("tags", [])[:2] for c in out] == [["prompt", "ex-09-a"], ["exercise", "ex-09-a"],
                                                            ["exercise", "ex-09-a-2"]]
    assert "y = 2" not in out[2].source and "x = 1" in out[2].source and "# ✏️" in out[2].source


def test_notebooks_run_to_the_first_unfinished_exercise(stub_run):
    """With the student's lib (the stubs), not the solution: a kernel started in the edition's notebooks/ imports
    the edition's lib with nothing set up (no PYTHONPATH: as on a hub, on Binder or in nbconvert; this test's own
    environment has the instructor's workbook installed), and each notebook runs to its first exercise."""
    edition = stub_run / "edition"
    for path in sorted((edition / "notebooks").glob("*.ipynb")):
        nb = nbformat.read(stub_run / path.name, as_version=4)  # run by stub_run (raised if an untagged cell failed)
        where = nb.cells.pop()
        assert where.source == _WHERE_FROM
        paths = [Path(p) for p in where.outputs[0]["text"].split()]
        assert [p.resolve() for p in paths] == [(edition / "lib" / n).resolve() for n in ("__init__.py",
                                                                                          "rotations.py")], path.name
        errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
        assert errors and errors[0].ename == "NotImplementedError", path.name
        first = next(k for k, c in enumerate(nb.cells) if c.cell_type == "code" and
                     any(o.output_type == "error" for o in c.outputs))
        assert all(not any(o.output_type == "error" for o in c.outputs) for c in nb.cells[:first]
                   if c.cell_type == "code")


def test_student_lib_is_the_one_imported(edition):
    run = subprocess.run([sys.executable, "-c", "import lib.rotations as r, lib.given.checks as c, numpy as np;"
                          "print(r.__file__); print(c.is_rotation_matrix(np.eye(3)))"],
                         env={**os.environ, "PYTHONPATH": str(edition)}, cwd=edition / "notebooks",
                         capture_output=True, text=True, check=True)
    path, ok = run.stdout.split()
    assert Path(path).resolve().is_relative_to(edition.resolve()) and ok == "True"


def test_import_lib_needs_no_install(edition):
    """A kernel started in the edition's root imports the edition's lib, with nothing set up (in its notebooks/:
    test_notebooks_run_to_the_first_unfinished_exercise).

    As on a hub (nbgitpuller), on Binder or in nbconvert: no PYTHONPATH, and this test's own environment has
    the instructor's workbook installed, whose lib must not be the one a student's notebook gets."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import lib, lib.rotations, lib.given.checks\nprint(lib.__file__, lib.rotations.__file__)")])
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    execute(nb, edition, env=env)
    paths = [Path(p) for p in nb.cells[0].outputs[0]["text"].split()]
    assert [p.resolve() for p in paths] == [(edition / "lib" / n).resolve() for n in ("__init__.py", "rotations.py")]


def test_notebooks_lib_without_the_workbook_says_where_it_looked(tmp_path):
    """notebooks/ copied out alone (a student who took only the notebooks): the error names the missing lib/."""
    shutil.copytree(ROOT / "notebooks" / "lib", tmp_path / "notebooks" / "lib")
    run = subprocess.run([sys.executable, "-c", "import lib"], cwd=tmp_path / "notebooks", capture_output=True,
                         text=True, env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert run.returncode == 1
    assert f"the workbook's lib/ was expected at {tmp_path.resolve() / 'lib'}" in run.stderr


def test_edition_environment_builds_before_its_files_are_there(edition):
    """repo2docker (Binder) installs environment.yml before it copies the repository: no install of '.' in it."""
    import yaml

    env = yaml.safe_load((edition / "environment.yml").read_text())
    entries = [d for d in env["dependencies"] if isinstance(d, str)]
    entries += [p for d in env["dependencies"] if isinstance(d, dict) for p in d.get("pip", [])]
    assert "jupyterlab==4.6.7" in entries and not [e for e in entries if e.startswith("-e") or e.startswith(".")]
    assert (edition / "notebooks" / "lib" / "__init__.py").is_file()


def test_a_rebuilt_edition_is_one_more_commit(tmp_path):
    """make student again keeps the edition's history: the class repository takes a plain push, nbgitpuller merges."""
    sys.path.insert(0, str(ROOT / "tools"))
    import make_student

    out = tmp_path / "student"
    out.mkdir()
    (out / "README.md").write_text("first\n")
    make_student.commit_edition(out)
    first = subprocess.run(["git", "rev-parse", "HEAD"], cwd=out, capture_output=True, text=True).stdout.strip()
    for text in ("fixed\n", "fixed\n"):  # a fix, then a rebuild with nothing changed
        history = make_student.set_history_aside(out)
        assert make_student.set_history_aside(out) == history  # a build that stopped there: still found
        (out / "README.md").write_text(text)
        make_student.commit_edition(out, history)
    log = subprocess.run(["git", "log", "--format=%H %s"], cwd=out, capture_output=True, text=True).stdout.split("\n")
    assert len([line for line in log if line]) == 2 and log[1].startswith(first)
    assert subprocess.run(["git", "merge-base", "--is-ancestor", first, "HEAD"], cwd=out).returncode == 0
    assert subprocess.run(["git", "status", "--porcelain"], cwd=out, capture_output=True, text=True).stdout == ""


def test_no_hidden_check_is_in_the_edition(edition):
    """The hidden part of the checks (tools/check_cases.py) leaves nothing in the student edition."""
    sys.path.insert(0, str(ROOT / "tools"))
    import check_cases

    files = [p for p in edition.rglob("*") if p.is_file()]
    assert not [p for p in files if p.name == "check_cases.py"]
    import course_secret

    markers = [course_secret.secret(), "hidden ·", "HIDDEN_SEED", "course_secret"]
    for path in files:
        data = path.read_bytes()
        assert not [m for m in markers if m.encode() in data], path
    public = {c.id: c for c in check_cases.build(hidden=False)}
    hidden_arrays = []
    for check in check_cases.build(hidden=True):
        assert [c.hidden for c in check.calls[len(public[check.id].calls):]] == \
            [True] * (len(check.calls) - len(public[check.id].calls))
        for call in check.calls[len(public[check.id].calls):]:
            hidden_arrays += [a for a in call.args if isinstance(a, np.ndarray) and a.size > 3]
            hidden_arrays.append(np.asarray(call.data.get("expected", [])))
    assert len(hidden_arrays) > 50
    with np.load(edition / "lib" / "given" / "checkdata" / "public.npz") as npz:
        stored = [npz[k] for k in npz.files if npz[k].dtype.kind in "biuf"]  # not the names ('rad', 'deg')
    # random values of the hidden inputs and results (round ones such as 90.0 or 1.0 are everywhere)
    samples = {float(v) for a in hidden_arrays if a.dtype.kind in "biuf"
               for v in np.ravel(a)[:2] if np.isfinite(v) and v != round(v, 4)}
    stored_values = {float(v) for a in stored for v in np.ravel(a)}
    assert not samples & stored_values


def _working_copy(edition: Path, tmp: Path) -> Path:
    """A copy of the edition with the solution's files (lib/rotations.py, …), as a student would have them."""
    work = tmp / "work"
    shutil.copytree(edition, work)
    for name in FILES:
        shutil.copy2(ROOT / name, work / name)
    return work


def _selfcheck(work: Path, *functions) -> str:
    """``make check`` in the edition: its recipe, run with this environment's Python."""
    run = subprocess.run([sys.executable, "-m", "lib.given.selfcheck", *functions], cwd=work, capture_output=True,
                         text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(work)})
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_the_solution_passes_every_public_check_and_each_planted_mistake_is_named(edition, tmp_path):
    work = _working_copy(edition, tmp_path)
    out = _selfcheck(work)
    total = len(json.loads((edition / "lib/given/checkdata/public.json").read_text(encoding="utf-8"))["checks"])
    assert read("selfcheck.summary", out) == {"passed": str(total), "total": str(total)}
    assert out.splitlines()[-1] == t("selfcheck.all_passed")  # and that the hidden checks are still to come
    for tag, function, path, source in PLANTED:
        module = work / path
        original = module.read_text(encoding="utf-8")
        module.write_text(original + source, encoding="utf-8")
        try:
            out = _selfcheck(work, function)
        finally:
            module.write_text(original, encoding="utf-8")
        assert f"[{tag}]" in out, (tag, function, out)
        score = read("selfcheck.summary", out)
        assert score and score["passed"] != str(total), (tag, out)


def test_the_stub_edition_checks_say_not_implemented(edition):
    out = _selfcheck(edition)
    assert read("selfcheck.summary", out)["passed"] == "0"
    assert out.count("[not-implemented]") >= 20
    # the README's example starts with the line make check prints (and check(...) too: one header)
    example = re.search(r"```text\n\s*(.+)\n", (edition / "README.md").read_text(encoding="utf-8")).group(1)
    assert example in out.splitlines(), example


def test_submit_writes_the_zip_with_the_files_listed(edition, tmp_path):
    work = _working_copy(edition, tmp_path)
    answered = work / "notebooks" / "03_static_offset.ipynb"  # every ✏️ answer of 03 written
    nb = nbformat.read(answered, as_version=4)
    for cell in (c for c in nb.cells if "exercise" in c.metadata.get("tags", [])):
        cell.source = "Rc1 與 Rc2 不同:旋轉軸不同。" if cell.cell_type == "markdown" else "print('my answer')"
    nbformat.write(nb, answered)
    as_saved = answered.read_text(encoding="utf-8")
    broken = work / "notebooks" / "04_questions.ipynb"  # an answer that raises
    nb = nbformat.read(broken, as_version=4)
    next(c for c in nb.cells if "exercise" in c.metadata.get("tags", []) and c.cell_type == "code").source = \
        "raise RuntimeError('unfinished answer')"
    nbformat.write(nb, broken)
    typed = work / "notebooks" / "01_rotation_formulas.py"  # answers typed in the .py only, as in an editor
    text = typed.read_text(encoding="utf-8")
    box = "# **✏️ 你的答案**:(在這裡寫下你的推導、說明與結論,可以用 $\\LaTeX$)"
    assert text.count(box) >= 2, "the answer boxes of 01 as the .py writes them"
    typed.write_text(text.replace(box, "# 在 .py 裡寫的答案 (typed in the .py)"), encoding="utf-8")
    later = (work / "notebooks" / "01_rotation_formulas.ipynb").stat().st_mtime + 5
    os.utime(typed, (later, later))
    run = subprocess.run([sys.executable, "-m", "lib.given.submission"], cwd=work, capture_output=True, text=True,
                         timeout=900, env={**os.environ, "PYTHONPATH": str(work), "STUDENT_ID": "b12345678"})
    assert run.returncode == 0, run.stderr
    zip_path = work / "build" / "hw2-b12345678.zip"
    with zipfile.ZipFile(zip_path) as zf:
        names = set(zf.namelist())
        manifest = json.loads(zf.read("manifest.json"))
        executed = nbformat.reads(zf.read("notebooks/03_static_offset.ipynb").decode(), as_version=4)
        packed_01 = nbformat.reads(zf.read("notebooks/01_rotation_formulas.ipynb").decode(), as_version=4)
    expected = {*FILES, "manifest.json"} | {
        f"notebooks/{n}.ipynb" for n in ("01_rotation_formulas", "02_joint_angles", "03_static_offset", "04_questions")}
    assert names == expected
    for name in expected - {"manifest.json"}:
        assert t("submit.file").split("{kib")[0].format(name=name) in run.stdout  # listed
    assert manifest["student_id"] == "b12345678" and manifest["created"]
    assert manifest["public_checks"]["passed"] == manifest["public_checks"]["total"] > 20
    assert manifest["notebooks"]["01_rotation_formulas"]["ran"]  # its ✏️ cells as given run: nothing depends on them
    assert not manifest["notebooks"]["04_questions"]["ran"] and manifest["notebooks"]["04_questions"]["errors"]
    raised = say("submit.warning", text=say("submit.stopped", name="04_questions", state=say("submit.raised", n=1)))
    warned = [line for line in run.stdout.splitlines() if line.startswith(raised)]
    assert warned and messages.pattern("submit.untouched", whole=False).search(run.stdout)  # ✏️ cells as given
    # cells as JupyterLab numbers them (from 1), under the title of their exercise
    nb04 = nbformat.read(broken, as_version=4)
    first = next(k for k, c in enumerate(nb04.cells) if "exercise" in c.metadata.get("tags", []) and c.cell_type == "code")
    assert "✏️" in warned[0] and say("submit.cells", numbers=first + 1) in warned[0], run.stdout
    # the answers typed in 01's .py are in the zip, the .ipynb was brought in line first and kept as it was
    assert sum("在 .py 裡寫的答案" in c.source for c in packed_01.cells) == text.count(box)
    assert "同步筆記本:notebooks/01_rotation_formulas.py 比 notebooks/01_rotation_formulas.ipynb 新" in run.stdout
    assert list((work / "build" / "sync-backup").glob("*/01_rotation_formulas.ipynb"))
    assert len(manifest["notebooks"]["01_rotation_formulas"]["untouched_answers"]) < len(
        [c for c in packed_01.cells if "exercise" in c.metadata.get("tags", [])])
    assert manifest["notebooks"]["03_static_offset"]["untouched_answers"] == []
    assert any(c.get("outputs") for c in executed.cells if c.cell_type == "code")  # the executed copy
    assert answered.read_text(encoding="utf-8") == as_saved  # the student's own notebook is untouched


def test_submit_refuses_a_bad_id(edition, tmp_path):
    run = subprocess.run([sys.executable, "-m", "lib.given.submission", "--id", "../b1"], cwd=edition, capture_output=True,
                         text=True, timeout=60, env={**os.environ, "PYTHONPATH": str(edition)})
    assert run.returncode == 2 and "student id" in run.stderr
    run = subprocess.run([sys.executable, "-m", "lib.given.submission"], cwd=edition, capture_output=True, text=True,
                         timeout=60, stdin=subprocess.DEVNULL,
                         env={k: v for k, v in {**os.environ, "PYTHONPATH": str(edition)}.items() if k != "STUDENT_ID"})
    assert run.returncode == 2 and "STUDENT_ID=" in run.stderr


def test_a_saved_change_in_lib_is_seen_without_a_kernel_restart(edition, tmp_path):
    """The notebooks' set-up cell loads autoreload: edit lib/, re-run a cell, see the new behaviour."""
    from jupyter_client.manager import start_new_kernel

    work = tmp_path / "edition"
    shutil.copytree(edition, work)
    setup = next(c.source for c in nbformat.read(work / "notebooks" / "03_static_offset.ipynb", as_version=4).cells
                 if c.cell_type == "code" and "prose" not in c.metadata.get("tags", []))  # after the course's header
    assert setup.startswith("%load_ext autoreload\n%autoreload 2\n")
    km, kc = start_new_kernel(kernel_name="python3", cwd=str(work / "notebooks"),
                              env={**os.environ, "PYTHONPATH": str(work)})

    def run(code):
        out = []
        reply = kc.execute_interactive(code, timeout=120, output_hook=lambda m: out.append(m["content"].get("text", "")
                                       or str(m["content"].get("data", {}).get("text/plain", ""))))
        return reply["content"]["status"], "".join(out)

    try:
        assert run(setup)[0] == "ok"
        assert run("from lib.rotations import JointAngOffset")[0] == "ok"
        status, out = run('check("JointAngOffset")')
        assert status == "ok" and say("selfcheck.header", name="JointAngOffset", passed=0, total=3) in out
        assert "[not-implemented]" in out
        assert run("JointAngOffset(np.eye(3), np.eye(3)[None])")[0] == "error"
        # the student writes the function and saves the file
        module = work / "lib" / "rotations.py"
        source = module.read_text(encoding="utf-8")
        sys.path.insert(0, str(ROOT / "tools"))
        import make_student

        stub = make_student.stub_line("JointAngOffset")
        assert stub in source
        module.write_text(source.replace(stub, "return Rs.T @ Rd if method == 1 else Rd @ Rs.T"), encoding="utf-8")
        status, out = run("print(JointAngOffset(np.eye(3), np.eye(3)[None]).shape)")
        assert status == "ok" and "(1, 3, 3)" in out  # the name imported before the edit runs the new code
        status, out = run('check("JointAngOffset")')
        assert say("selfcheck.header", name="JointAngOffset", passed=3, total=3) in out
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def test_every_student_notebook_opens_in_jupyterlab(edition):
    """The edition's pairs as JupyterLab's jupytext reads them when a notebook is newer than its .py (a clone's
    times are arbitrary): no File Load Error."""
    from tests.jupytext_pairs import load_error

    for path in sorted((edition / "notebooks").glob("*.ipynb")):
        assert load_error(edition, path) is None, path.name


def test_every_student_notebook_is_valid_nbformat(edition):
    for path in sorted((edition / "notebooks").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)  # raises ValidationError, naming the cell


def test_the_edition_runs_with_nbconvert_once_the_solution_is_in(edition, solution_run):
    """The students' own tool: jupyter nbconvert --execute, on each notebook, with the reference lib copied in
    (run by :func:`solution_run`)."""
    ran = json.loads((solution_run / "nbconvert.json").read_text(encoding="utf-8"))
    assert sorted(ran) == sorted(p.stem for p in (edition / "notebooks").glob("*.ipynb"))
    for stem, run in ran.items():
        assert run["returncode"] == 0, f"{stem}.ipynb: {run['stderr']}"


def test_no_answer_is_handed_out(edition):
    """The phrase list of the earlier reviews (answers in words; the answer scan's second net, which the build
    also applies): none is in the edition's notebooks, library or README."""
    sys.path.insert(0, str(ROOT / "tools"))
    from answer_scan import PHRASES

    found = []
    notebooks = [p for p in edition.glob("notebooks/**/*") if p.is_file() and "__pycache__" not in p.parts]
    for path in [*notebooks, *edition.glob("lib/**/*.py"), edition / "README.md"]:
        text = path.read_text(encoding="utf-8")
        found += [(path.name, phrase) for phrase in PHRASES if phrase in text]
    assert not found, found


def test_the_student_rotations_holds_only_the_handout_functions(edition):
    tree = ast.parse((edition / "lib" / "rotations.py").read_text(encoding="utf-8"))
    defined = [n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))]
    assert defined == ["RotFormula", "Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset"]
    # the student sees their three files, one package of given code and the given command python -m lib.labdata
    assert sorted(p.name for p in (edition / "lib").iterdir() if p.name != "__pycache__") == \
        sorted(["__init__.py", "given", "labdata.py", *(Path(f).name for f in FILES)])
    assert "from lib.given.labdata import compare, main" in (edition / "lib" / "labdata.py").read_text(encoding="utf-8")
    exercises = {}  # student module -> the functions the student writes in it
    for name in FILES:
        tree = ast.parse((edition / name).read_text(encoding="utf-8"))
        exercises[name[:-3].replace("/", ".")] = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)
                                                  and not n.name.startswith("_")}
    given = [*edition.glob("lib/given/*.py"), *edition.glob("notebooks/*.py"), *edition.glob("notebooks/*.ipynb")]
    assert len(given) > 15
    for path in given:  # nothing given imports a helper from a student's file: only the student's functions
        text = path.read_text(encoding="utf-8")
        sources = (["".join(c["source"]) for c in json.loads(text)["cells"] if c["cell_type"] == "code"]
                   if path.suffix == ".ipynb" else [text])
        for source in sources:
            source = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith(("%", "!")))
            for node in ast.walk(ast.parse(source)):
                if isinstance(node, ast.ImportFrom) and node.module in exercises:
                    names = {a.name for a in node.names}
                    assert names <= exercises[node.module], (path.name, node.module, names - exercises[node.module])


def test_no_student_page_speaks_of_a_table_it_lacks(edition):
    """Prose that announces a table (下表) is followed by a code cell that prints one (05 included)."""
    for stem, cells in _student_cells(edition):
        for k, cell in enumerate(cells):
            if cell.cell_type != "markdown" or "prompt" in cell.metadata.get("tags", []) or "下表" not in cell.source:
                continue
            following = next((c for c in cells[k + 1:] if c.cell_type == "code"), None)
            assert following is not None and any(o.get("output_type") == "stream" or "text/html" in o.get("data", {})
                                                 for o in following.outputs), (stem, k, cell.source[:120])


#: Run inside the stub edition: every function of the given package (and every helper left in the student's
#: files) called on every public check's inputs; prints the (check, function) pairs that would pass.
_THROUGH_GIVEN = r'''
import importlib, inspect, json, os, pkgutil, signal, sys, tempfile, warnings
import matplotlib
matplotlib.use("Agg")
import lib.given
from lib.given import catalogue, course

candidates = {}
for info in pkgutil.iter_modules(lib.given.__path__):
    module = importlib.import_module(f"lib.given.{info.name}")
    for name, f in vars(module).items():
        # not a module's command line (main(argv): it parses its argument as options and returns no result)
        if inspect.isfunction(f) and f.__module__ == module.__name__ and name != "main":
            candidates[f"{module.__name__}.{name}"] = f
for path in course.FILES:
    module = importlib.import_module(path[:-3].replace("/", "."))
    exercises = set(getattr(module, "__exercises__", ()))
    for name, f in vars(module).items():
        if inspect.isfunction(f) and f.__module__ == module.__name__ and name not in exercises:
            candidates[f"{module.__name__}.{name}"] = f

def alarm(*_):
    raise TimeoutError

signal.signal(signal.SIGALRM, alarm)
os.chdir(tempfile.mkdtemp())
passed, tried = [], 0
for check in catalogue.load_checks():
    call = check.calls[0]
    for qualname, f in candidates.items():
        try:
            inspect.signature(f).bind(*call.args, **call.kwargs)
        except (TypeError, ValueError):
            continue
        tried += 1
        signal.alarm(5)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                outcome = catalogue.run_check(check, f)
        except BaseException as exc:  # a given function that cannot take these inputs at all
            outcome = None
        finally:
            signal.alarm(0)
        if outcome is not None and outcome.passed:
            passed.append([check.id, qualname])
print(json.dumps({"candidates": len(candidates), "tried": tried, "passed": passed}))
'''


def test_no_given_function_does_a_students_work(edition):
    """With the student's functions stubbed, no function of the edition's given code (nor a helper left in the
    student's files) passes any public check of any student function: the joint matrices, Rs, the arrow's frame
    and the Euler angles of a matrix are the student's to compute."""
    run = subprocess.run([sys.executable, "-c", _THROUGH_GIVEN], cwd=edition, capture_output=True, text=True,
                         timeout=600, env={**os.environ, "PYTHONPATH": str(edition), "MPLBACKEND": "Agg"})
    assert run.returncode == 0, run.stderr[-3000:]
    found = json.loads(run.stdout.strip().splitlines()[-1])
    assert found["candidates"] > 100 and found["tried"] > 200, found  # the search reached the given code
    assert found["passed"] == [], found["passed"]


def test_the_edition_is_clean_light_and_ready_to_hand_out(edition):
    """Only what a student needs: no build output, a .gitignore, the student's own environment (no Sphinx,
    Playwright or axe), a small first install for make check, a zip for an LMS and a git repository."""
    names = {p.name for p in edition.iterdir()}
    assert not names & {"html", "jupyter_execute", "build", ".venv"} and not [n for n in names if "egg-info" in n]
    assert ".venv/" in (edition / ".gitignore").read_text() and "*.egg-info/" in (edition / ".gitignore").read_text()
    wanted = (edition / "requirements.txt").read_text()
    for package in ("sphinx", "playwright", "axe-playwright-python", "myst-nb", "jieba", "nbval", "pytest-xdist"):
        assert f"\n{package}==" not in wanted and f"- {package}==" not in (edition / "environment.yml").read_text()
    for package in ("numpy", "sympy", "jupyterlab", "ipykernel", "nbclient", "pytest", "scipy"):
        assert f"\n{package}==" in "\n" + wanted, package
    first = [ln for ln in (edition / "requirements-check.txt").read_text().splitlines() if "==" in ln]
    assert [ln.split("==")[0] for ln in first] == ["numpy", "sympy"]
    makefile = (edition / "Makefile").read_text()
    assert "check: $(CHECK_STAMP)" in makefile and "lab: $(STAMP)" in makefile
    archive = edition.parent / f"{edition.name}.zip"
    with zipfile.ZipFile(archive) as zf:
        inside = zf.namelist()
    assert f"{edition.name}/lib/rotations.py" in inside and not [n for n in inside if "/.git/" in n]
    assert archive.stat().st_size < 4 * 2**20
    log = subprocess.run(["git", "-C", str(edition), "log", "--oneline"], capture_output=True, text=True)
    status = subprocess.run(["git", "-C", str(edition), "status", "--porcelain"], capture_output=True, text=True)
    assert log.returncode == 0 and len(log.stdout.splitlines()) == 1 and status.stdout == ""
