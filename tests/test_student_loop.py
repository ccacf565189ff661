"""The student's loop around the homework: nothing typed is lost, one contract for the tests and the checks,
a JupyterLab link that works where Lab runs, a student's files without the solution's leftovers."""

from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import jupytext
import nbformat
import pytest

from lib.given import course, lab, pairs, submission
from lib.given.course import FILES

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # tools/ is a folder of scripts, not a package
import contract  # noqa: E402
import make_student  # noqa: E402


# --------------------------------------------------------------------------- a notebook and its .py


def _pair(tmp_path: Path) -> tuple[Path, Path]:
    """A workbook folder with one paired notebook: a markdown answer box and a code cell with an output."""
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("✏️ 你的答案", metadata={"tags": ["exercise", "ex-01-a"]}),
                nbformat.v4.new_code_cell("print(1)", metadata={"tags": ["illustration"]},
                                          outputs=[nbformat.v4.new_output("stream", text="1\n")])]
    folder = tmp_path / "notebooks"
    folder.mkdir()
    nbformat.write(nb, folder / "x.ipynb")
    jupytext.write(nb, folder / "x.py", fmt="py:percent")
    return folder / "x.ipynb", folder / "x.py"


def _later(path: Path, than: Path) -> None:
    t = than.stat().st_mtime + 5
    os.utime(path, (t, t))


def test_an_answer_typed_in_the_py_reaches_the_notebook_and_the_notebook_is_kept(tmp_path):
    ipynb, py = _pair(tmp_path)
    assert pairs.sync(tmp_path, log=lambda _: None) == []  # in line: nothing written, nothing kept
    assert not (tmp_path / "build" / "sync-backup").exists() and pairs.agreed(tmp_path, ipynb) == pairs.cells(
        nbformat.read(ipynb, as_version=4))  # what they agree on, recorded
    py.write_text(py.read_text(encoding="utf-8").replace("# ✏️ 你的答案", "# 不是唯一解"), encoding="utf-8")
    _later(py, ipynb)
    said = []
    changes = pairs.sync(tmp_path, log=said.append)
    assert [(c.source, c.target) for c in changes] == [(py.resolve(), ipynb.resolve())]
    assert said == [changes[0].line(tmp_path.resolve())] and "x.py 比 notebooks/x.ipynb 新" in said[0]
    nb = nbformat.read(ipynb, as_version=4)
    assert nb.cells[0].source == "不是唯一解" and nb.cells[0].metadata["tags"] == ["exercise", "ex-01-a"]
    assert nb.cells[1].outputs[0]["text"] == "1\n"  # the unchanged cell keeps its output
    kept = nbformat.read(changes[0].backup, as_version=4)
    assert kept.cells[0].source == "✏️ 你的答案"  # the notebook as it was
    assert py.stat().st_mtime >= ipynb.stat().st_mtime  # the .py stays the newer one (JupyterLab's pairing)
    assert pairs.sync(tmp_path, log=said.append) == []


def test_an_answer_typed_in_the_notebook_reaches_the_py(tmp_path):
    ipynb, py = _pair(tmp_path)
    nb = nbformat.read(ipynb, as_version=4)
    nb.cells[0].source = "在筆記本裡寫的"
    nbformat.write(nb, ipynb)
    _later(ipynb, py)
    (change,) = pairs.sync(tmp_path, log=lambda _: None)
    assert change.target == py.resolve() and "在筆記本裡寫的" in py.read_text(encoding="utf-8")
    assert "✏️ 你的答案" in change.backup.read_text(encoding="utf-8")


def _type_in_notebook(ipynb: Path, k: int, text: str) -> None:
    nb = nbformat.read(ipynb, as_version=4)
    nb.cells[k].source = text
    nbformat.write(nb, ipynb)


def _type_in_py(py: Path, old: str, new: str) -> None:
    text = py.read_text(encoding="utf-8")
    assert old in text
    py.write_text(text.replace(old, new), encoding="utf-8")


def test_what_changed_decides_not_the_clock(tmp_path):
    """An answer typed in the notebook, then the .py saved again unchanged (a newer file, the same cells): the
    answer reaches the .py; the clock would have written the old .py over it."""
    ipynb, py = _pair(tmp_path)
    pairs.sync(tmp_path, log=lambda _: None)
    _type_in_notebook(ipynb, 0, "在筆記本裡寫的答案")
    _later(py, ipynb)
    (change,) = pairs.sync(tmp_path, log=lambda _: None)
    assert change.target == py.resolve() and "在筆記本裡寫的答案" in py.read_text(encoding="utf-8")
    assert nbformat.read(ipynb, as_version=4).cells[0].source == "在筆記本裡寫的答案"


def test_answers_typed_in_both_files_are_both_kept(tmp_path):
    """One answer typed in the .py, another cell changed in the notebook (an editor that does not pair them):
    both reach both files; the notebook keeps its outputs; both files as they were are kept."""
    ipynb, py = _pair(tmp_path)
    pairs.sync(tmp_path, log=lambda _: None)
    _type_in_py(py, "# ✏️ 你的答案", "# 在 .py 寫的答案")
    _type_in_notebook(ipynb, 1, "print(2)")
    said = []
    (change,) = pairs.sync(tmp_path, log=said.append)
    assert change.merged and "都改過了" in said[0] and "不同的格子" in said[0]
    for nb in (nbformat.read(ipynb, as_version=4), jupytext.read(py)):
        assert [c.source for c in nb.cells] == ["在 .py 寫的答案", "print(2)"]
    assert nbformat.read(ipynb, as_version=4).cells[1].outputs[0]["text"] == "1\n"
    assert sorted(p.name for p in change.backup.parent.iterdir()) == ["x.ipynb", "x.py"]
    assert pairs.sync(tmp_path, log=said.append) == []


def test_the_same_cell_changed_in_both_files_stops_and_names_it(tmp_path):
    """The same answer box written differently in the two files: nothing is written, both files and the cell
    (as JupyterLab numbers it) are named."""
    ipynb, py = _pair(tmp_path)
    pairs.sync(tmp_path, log=lambda _: None)
    _type_in_py(py, "# ✏️ 你的答案", "# 版本一")
    _type_in_notebook(ipynb, 0, "版本二")
    before = py.read_text(encoding="utf-8"), ipynb.read_text(encoding="utf-8")
    with pytest.raises(pairs.PairError) as caught:
        pairs.sync(tmp_path, log=lambda _: None)
    assert "x.py" in str(caught.value) and "x.ipynb" in str(caught.value) and "第 1 格" in str(caught.value)
    assert (py.read_text(encoding="utf-8"), ipynb.read_text(encoding="utf-8")) == before


def test_a_broken_notebook_is_named_and_nothing_is_written(tmp_path):
    ipynb, py = _pair(tmp_path)
    ipynb.write_text("{ not json", encoding="utf-8")
    before = py.read_text(encoding="utf-8")
    with pytest.raises(pairs.PairError, match="x.ipynb"):
        pairs.sync(tmp_path, log=lambda _: None)
    assert py.read_text(encoding="utf-8") == before


def test_cells_are_named_as_jupyterlab_numbers_them_with_their_exercise():
    nb = make_student.student_notebook(ROOT / "notebooks" / "04_questions.py")
    answers = submission.answer_cells(nb)
    titles = submission.exercise_titles(nb)
    assert titles["ex-04-q1a"] == "✏️ 問題一 (a)"
    q1a = [k for k in answers if any(t.startswith("ex-04-q1a") for t in nb.cells[k].metadata["tags"])]
    assert submission.where(nb, q1a) == "✏️ 問題一 (a):第 " + "、".join(str(k + 1) for k in q1a) + " 格"
    assert submission.where(nb, [0]) == "第 1 格"  # a cell of no exercise: its number only
    # every answer cell of the edition's notebooks falls under an exercise's title
    for source in sorted((ROOT / "notebooks").glob("0[1-4]_*.py")):
        nb = make_student.student_notebook(source)
        for k in submission.answer_cells(nb):
            assert submission.where(nb, [k]).startswith("✏️"), (source.name, k, nb.cells[k].metadata)


# --------------------------------------------------------------------------- make lab's link


def test_the_printed_link_keeps_its_token():
    mended = lab.mend("    http://127.0.0.1:8888/lab/tree/n.ipynb?file-browser-path=/?token=abc\n")
    assert mended == "    http://127.0.0.1:8888/lab/tree/n.ipynb?file-browser-path=/&token=abc\n"
    assert lab.mend("http://localhost:8888/lab?token=abc") == "http://localhost:8888/lab?token=abc"
    url = lab.link("127.0.0.1", 8890, "a b", "/base/")
    assert url == "http://127.0.0.1:8890/base/lab/tree/notebooks/01_rotation_formulas.ipynb?file-browser-path=/&token=a%20b"
    assert url.count("?") == 1


def test_lab_runs_where_it_is(tmp_path):
    assert lab.place({"JUPYTERHUB_SERVICE_PREFIX": "/user/ana/"}) == "hub"
    assert lab.place({"SSH_CONNECTION": "1 2 3 4"}) in ("ssh", "container")  # this machine may be a container
    assert lab.place({"SSH_CONNECTION": "1 2 3 4", "DISPLAY": ":0"}) in ("local", "container")
    container = lab.command("container", [], env={})
    assert "--ServerApp.ip=0.0.0.0" in container and "--no-browser" in container
    assert "--ServerApp.ip=127.0.0.1" in lab.command("container", [], env={"HMA_LAB_IP": "127.0.0.1"})
    local = lab.command("local", ["--port=9999"], env={})
    assert "--no-browser" not in local and local[-1] == "--port=9999"
    assert not [a for a in local if a.startswith("--ServerApp.ip")]
    hidden = next(a for a in local if a.startswith("--ContentsManager.hide_globs="))
    assert "*.egg-info" in hidden and "__pycache__" in hidden
    home = tmp_path / "home"
    (home / "hma-hw2").mkdir(parents=True)
    where = lab.hub_link({"JUPYTERHUB_SERVICE_PREFIX": "/user/ana/", "HOME": str(home)}, home / "hma-hw2")
    assert where == "/user/ana/lab/tree/hma-hw2/notebooks/01_rotation_formulas.ipynb"
    assert any("docker run -p 8890:8890" in line for line in lab.advice("container", "http://x", 8890))
    assert any("ssh -N -L 8890:127.0.0.1:8890" in line for line in lab.advice("ssh", "http://x", 8890))


# --------------------------------------------------------------------------- one contract


def test_every_check_is_stated_in_its_functions_docstring():
    """In the edition's lib every handout function's docstring names each of its checks, its points and what it
    checks, how results are compared, and that messages are not graded."""
    sources = dict(make_student.student_sources())
    spec = course.current()
    for function, module in course.FUNCTIONS.items():
        tree = ast.parse(sources[module.split(".", 1)[1].replace(".", "/") + ".py"])
        node = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == function)
        doc = ast.get_docstring(node)
        graded = doc[doc.index("Graded\n------"):]
        for check in (c for c in spec.checks if c.function == function):
            assert f"``{check.id}``" in graded, (function, check.id)
            assert " ".join(check.what.split()) in " ".join(graded.split()), (function, check.id)
        assert "Compared:" in graded and "Not graded: error messages and warnings" in graded


def test_the_editions_tests_are_the_marked_ones_and_none_tests_a_message():
    source = (ROOT / "tests" / "test_rotations.py").read_text(encoding="utf-8")
    kept = contract.graded_tests(source, "test_rotations.py")
    names = re.findall(r"^def (test_\w+)", kept, flags=re.M)
    assert "test_rot2ang_bad_solution" not in names and "test_rot2ang_rebuilds_at_and_near_gimbal_lock" in names
    assert "pytest.raises(" not in kept and "pytest.warns(" not in kept and "match=" not in kept
    with pytest.raises(SystemExit, match="tests an exception"):
        contract.graded_tests(textwrap.dedent('''
            import pytest
            @pytest.mark.checks("rot2ang-12")
            def test_x():
                with pytest.raises(ValueError, match="solution: expected 1 or 2"):
                    pass
        '''), "t.py")
    with pytest.raises(SystemExit, match="unknown"):
        contract.graded_tests('import pytest\n@pytest.mark.checks("no-such-check")\ndef test_y():\n    pass\n', "t.py")


#: appended to each of the reference's three files: every message reworded (the same classes), as a student
#: who writes their own validation and warnings would have them
REWORDED = '''

# --- tests/test_student_loop.py: every message of this module's handout functions in other words
import functools as _functools
import warnings as _warnings


def _reworded(func):
    @_functools.wraps(func)
    def call(*args, **kwargs):
        with _warnings.catch_warnings(record=True) as caught:
            _warnings.simplefilter("always")
            try:
                result = func(*args, **kwargs)
            except ValueError:
                raise ValueError("輸入不對 (worded otherwise)") from None
        for w in caught:
            _warnings.warn("另一種說法 (worded otherwise)", w.category, stacklevel=2)
        return result
    return call


for _name in __exercises__:
    globals()[_name] = _reworded(globals()[_name])
'''


@pytest.mark.skipif(shutil.which("bwrap") is None, reason="the hidden checks run in bubblewrap")
def test_the_reference_with_its_messages_reworded_passes_the_editions_tests_and_the_hidden_checks(
        student_edition, tmp_path):
    work = tmp_path / "edition"
    shutil.copytree(student_edition, work)
    for name in FILES:
        (work / name).write_text((ROOT / name).read_text(encoding="utf-8") + REWORDED, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(work)}
    run = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", "tests"], cwd=work,
                         capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert re.search(r"\b(\d+) passed", run.stdout) and " failed" not in run.stdout
    # the rewording bites: the workbook's own tests of its messages fail on it
    shutil.copy2(ROOT / "tests" / "test_rotations.py", work / "tests" / "test_workbooks_own.py")
    own = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", "-k", "bad_solution",
                          "tests/test_workbooks_own.py"], cwd=work, capture_output=True, text=True, timeout=300,
                         env=env)
    assert own.returncode == 1 and "1 failed" in own.stdout, own.stdout[-2000:]
    import grade

    report = grade.grade(work, grade.build_checks(course.FUNCTIONS), notebooks=False)
    assert report.score == report.total > 0, [(r.function, r.case, r.why) for r in report.checks if not r.passed]


# --------------------------------------------------------------------------- the student's files


@pytest.mark.parametrize("path", FILES)
def test_a_students_file_keeps_nothing_only_the_solution_used(path):
    """No private name, import or comment of the solution is left in a student's file: every ``_name`` its text
    mentions is defined in it, and every name it imports from lib.given is used, mentioned, or from a module its
    text points to (lib.given.trig's atan2, NaN at (0, 0), is gone)."""
    source = dict(make_student.student_sources())[path.split("/", 1)[1]]
    tree = ast.parse(source)
    defined = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    defined |= {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
    private = set(re.findall(r"(?<![\w.])_[a-z][a-z0-9_]*\b", source))
    assert private <= defined, sorted(private - defined)
    assert "atan2" not in source.replace("arctan2", "")
    original = (ROOT / path).read_text(encoding="utf-8")
    assert "_ONE" not in source or "_ONE" not in original
