"""The student edition (tools/make_student.py): no solution left, and it runs to the first exercise."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import jupytext
import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def edition(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("student")
    subprocess.run([sys.executable, "tools/make_student.py", "--out", str(out)], cwd=ROOT, check=True,
                   capture_output=True, timeout=600)
    return out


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
                 "lib/rotations.py", "lib/segments.py", "tests/test_rotations.py", "notebooks/01_rotation_formulas.py"):
        assert (edition / name).exists(), name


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
