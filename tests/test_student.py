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
from nbclient import NotebookClient

from tests.planted import PLANTED

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def edition(student_edition) -> Path:
    return student_edition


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


def test_layout(edition):
    for name in ("README.md", "Makefile", "env.mk", "requirements.txt", "environment.yml", "data/walking.c3d",
                 "lib/rotations.py", "lib/segments.py", "tests/test_rotations.py", "notebooks/01_rotation_formulas.py",
                 "lib/selfcheck.py", "lib/submission.py", "lib/checkdata/public.json", "lib/checkdata/public.npz"):
        assert (edition / name).exists(), name
    makefile = (edition / "Makefile").read_text()
    # the student's targets run the plain Python commands the README gives for Windows
    assert "\t@$(BIN)/python -m lib.selfcheck\n" in makefile and "\t@$(BIN)/python -m lib.submission\n" in makefile
    readme = (edition / "README.md").read_text(encoding="utf-8")
    for command in ("make check", "make submit", "check(", "python -m lib.selfcheck", "python -m lib.submission"):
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


def test_notebooks_hold_no_solution_cells(edition):
    for source in sorted((ROOT / "notebooks").glob("*.py")):
        solution_cells = [c.source.strip() for c in jupytext.read(source).cells
                          if "solution" in c.metadata.get("tags", [])]
        nb = nbformat.read(edition / "notebooks" / f"{source.stem}.ipynb", as_version=4)
        texts = {c.source.strip() for c in nb.cells}
        assert not [s for s in solution_cells if s in texts], source.name
        assert sum("exercise" in c.metadata.get("tags", []) for c in nb.cells) == len(solution_cells)
        assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "outputs were not cleared"
        pair = jupytext.read(edition / "notebooks" / source.name)
        assert [c.source.strip() for c in pair.cells] == [c.source.strip() for c in nb.cells]


def test_notebooks_run_to_the_first_unfinished_exercise(edition, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", str(edition))  # the student's lib, not the solution
    for path in sorted((edition / "notebooks").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        NotebookClient(nb, kernel_name="python3", timeout=600, resources={"metadata": {"path": str(path.parent)}}
                       ).execute()  # raises if an untagged cell fails
        errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
        assert errors and errors[0].ename == "NotImplementedError", path.name
        first = next(k for k, c in enumerate(nb.cells) if c.cell_type == "code" and
                     any(o.output_type == "error" for o in c.outputs))
        assert all(not any(o.output_type == "error" for o in c.outputs) for c in nb.cells[:first]
                   if c.cell_type == "code")


def test_student_lib_is_the_one_imported(edition):
    run = subprocess.run([sys.executable, "-c", "import lib.rotations as r, lib.checks as c, numpy as np;"
                          "print(r.__file__); print(c.is_rotation_matrix(np.eye(3)))"],
                         env={**os.environ, "PYTHONPATH": str(edition)}, cwd=edition / "notebooks",
                         capture_output=True, text=True, check=True)
    path, ok = run.stdout.split()
    assert Path(path).resolve().is_relative_to(edition.resolve()) and ok == "True"


def test_no_hidden_check_is_in_the_edition(edition):
    """The hidden part of the checks (tools/check_cases.py) leaves nothing in the student edition."""
    sys.path.insert(0, str(ROOT / "tools"))
    import check_cases

    files = [p for p in edition.rglob("*") if p.is_file()]
    assert not [p for p in files if p.name == "check_cases.py"]
    markers = [str(check_cases.HIDDEN_SEED), "hidden ·", "HIDDEN_SEED"]
    for path in files:
        data = path.read_bytes()
        assert not [m for m in markers if m.encode() in data], path
    public = {c.id: c for c in check_cases.build(hidden=False)}
    hidden_arrays = []
    for check in check_cases.build(hidden=True):
        for call in check.calls[len(public[check.id].calls):]:
            hidden_arrays += [a for a in call.args if isinstance(a, np.ndarray) and a.size > 3]
            hidden_arrays.append(np.asarray(call.data.get("expected", [])))
    assert len(hidden_arrays) > 50
    with np.load(edition / "lib" / "checkdata" / "public.npz") as npz:
        stored = [npz[k] for k in npz.files]
    # random values of the hidden inputs and results (round ones such as 90.0 or 1.0 are everywhere)
    samples = {float(v) for a in hidden_arrays for v in np.ravel(a)[:2] if np.isfinite(v) and v != round(v, 4)}
    stored_values = {float(v) for a in stored for v in np.ravel(a)}
    assert not samples & stored_values


def _working_copy(edition: Path, tmp: Path) -> Path:
    """A copy of the edition with the solution's lib/rotations.py and lib/segments.py, as a student would have."""
    work = tmp / "work"
    shutil.copytree(edition, work)
    for name in ("rotations.py", "segments.py"):
        shutil.copy2(ROOT / "lib" / name, work / "lib" / name)
    return work


def _selfcheck(work: Path, *functions) -> str:
    """``make check`` in the edition: its recipe, run with this environment's Python."""
    run = subprocess.run([sys.executable, "-m", "lib.selfcheck", *functions], cwd=work, capture_output=True,
                         text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(work)})
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_the_solution_passes_every_public_check_and_each_planted_mistake_is_named(edition, tmp_path):
    work = _working_copy(edition, tmp_path)
    out = _selfcheck(work)
    total = len(json.loads((edition / "lib/checkdata/public.json").read_text(encoding="utf-8"))["checks"])
    assert out.splitlines()[-2] == f"public checks: {total}/{total}" and "hidden checks" in out.splitlines()[-1]
    for tag, function, path, source in PLANTED:
        module = work / path
        original = module.read_text(encoding="utf-8")
        module.write_text(original + source, encoding="utf-8")
        try:
            out = _selfcheck(work, function)
        finally:
            module.write_text(original, encoding="utf-8")
        assert f"[{tag}]" in out, (tag, function, out)
        assert "public checks: " in out and f"public checks: {total}" not in out


def test_the_stub_edition_checks_say_not_implemented(edition):
    out = _selfcheck(edition)
    assert re.search(r"^public checks: 0/\d+$", out, flags=re.M)
    assert out.count("[not-implemented]") >= 20


def test_submit_writes_the_zip_with_the_files_listed(edition, tmp_path):
    work = _working_copy(edition, tmp_path)
    answered = work / "notebooks" / "03_static_offset.ipynb"  # one ✏️ answer written, the others left as given
    nb = nbformat.read(answered, as_version=4)
    first = next(c for c in nb.cells if "exercise" in c.metadata.get("tags", []))
    first.source = "Rc1 與 Rc2 不同:旋轉軸不同。"
    nbformat.write(nb, answered)
    broken = work / "notebooks" / "04_questions.ipynb"  # an answer that raises
    nb = nbformat.read(broken, as_version=4)
    next(c for c in nb.cells if "exercise" in c.metadata.get("tags", []) and c.cell_type == "code").source = \
        "raise RuntimeError('unfinished answer')"
    nbformat.write(nb, broken)
    run = subprocess.run([sys.executable, "-m", "lib.submission"], cwd=work, capture_output=True, text=True,
                         timeout=900, env={**os.environ, "PYTHONPATH": str(work), "STUDENT_ID": "b12345678"})
    assert run.returncode == 0, run.stderr
    zip_path = work / "build" / "hw2-b12345678.zip"
    with zipfile.ZipFile(zip_path) as zf:
        names = set(zf.namelist())
        manifest = json.loads(zf.read("manifest.json"))
        executed = nbformat.reads(zf.read("notebooks/03_static_offset.ipynb").decode(), as_version=4)
    expected = {"lib/rotations.py", "lib/segments.py", "manifest.json"} | {
        f"notebooks/{n}.ipynb" for n in ("01_rotation_formulas", "02_joint_angles", "03_static_offset", "04_questions")}
    assert names == expected
    for name in expected - {"manifest.json"}:
        assert f"    {name} (" in run.stdout  # listed
    assert manifest["student_id"] == "b12345678" and manifest["created"]
    assert manifest["public_checks"]["passed"] == manifest["public_checks"]["total"] > 20
    assert manifest["notebooks"]["01_rotation_formulas"]["ran"]  # no ✏️ code in 01: it runs top to bottom
    assert not manifest["notebooks"]["04_questions"]["ran"] and manifest["notebooks"]["04_questions"]["errors"]
    assert "warning: 04_questions: raised in 1 cell(s)" in run.stdout and "left as given" in run.stdout
    assert manifest["notebooks"]["03_static_offset"]["untouched_answers"] == []
    assert any(c.get("outputs") for c in executed.cells if c.cell_type == "code")  # the executed copy
    assert all(not c.get("outputs") for c in nbformat.read(answered, as_version=4).cells
               if c.cell_type == "code")  # the student's own notebook is untouched


def test_submit_refuses_a_bad_id(edition, tmp_path):
    run = subprocess.run([sys.executable, "-m", "lib.submission", "--id", "../b1"], cwd=edition, capture_output=True,
                         text=True, timeout=60, env={**os.environ, "PYTHONPATH": str(edition)})
    assert run.returncode == 2 and "student id" in run.stderr
    run = subprocess.run([sys.executable, "-m", "lib.submission"], cwd=edition, capture_output=True, text=True,
                         timeout=60, stdin=subprocess.DEVNULL,
                         env={k: v for k, v in {**os.environ, "PYTHONPATH": str(edition)}.items() if k != "STUDENT_ID"})
    assert run.returncode == 2 and "STUDENT_ID=" in run.stderr


def test_a_saved_change_in_lib_is_seen_without_a_kernel_restart(edition, tmp_path):
    """The notebooks' set-up cell loads autoreload: edit lib/, re-run a cell, see the new behaviour."""
    from jupyter_client.manager import start_new_kernel

    work = tmp_path / "edition"
    shutil.copytree(edition, work)
    setup = next(c.source for c in nbformat.read(work / "notebooks" / "03_static_offset.ipynb", as_version=4).cells
                 if c.cell_type == "code")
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
        assert status == "ok" and "0/3 public checks pass" in out and "[not-implemented]" in out
        assert run("JointAngOffset(np.eye(3), np.eye(3)[None])")[0] == "error"
        # the student writes the function and saves the file
        module = work / "lib" / "rotations.py"
        source = module.read_text(encoding="utf-8")
        stub = 'raise NotImplementedError("JointAngOffset is part of HW2: implement it (see its docstring)")'
        assert stub in source
        module.write_text(source.replace(stub, "return Rs.T @ Rd if method == 1 else Rd @ Rs.T"), encoding="utf-8")
        status, out = run("print(JointAngOffset(np.eye(3), np.eye(3)[None]).shape)")
        assert status == "ok" and "(1, 3, 3)" in out  # the name imported before the edit runs the new code
        status, out = run('check("JointAngOffset")')
        assert "3/3 public checks pass" in out
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
