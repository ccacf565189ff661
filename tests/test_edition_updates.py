"""The edition's history stays small and a student's work stays theirs.

* ``make student`` writes only under ``build/``, and a rebuild of an unchanged workbook makes no commit (the
  notebooks come out byte for byte the same: stable cell ids and player ids).
* The instructor's update, pulled by nbgitpuller (the class hub's own puller, from the hub's environment), keeps a
  notebook the student changed whole (answers and outputs) and brings the update to the ones they did not.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import hub  # noqa: E402 - tools/ is not a package

GIT = {"GIT_AUTHOR_NAME": "instructor", "GIT_AUTHOR_EMAIL": "i@localhost", "GIT_COMMITTER_NAME": "instructor",
       "GIT_COMMITTER_EMAIL": "i@localhost"}


def _git(folder: Path, *args: str) -> str:
    import os

    run = subprocess.run(["git", "-C", str(folder), *args], capture_output=True, text=True, env={**os.environ, **GIT})
    assert run.returncode == 0, run.stderr
    return run.stdout


def _status(folder: Path) -> str:
    return _git(folder, "status", "--porcelain", "--untracked-files=all")


def test_make_student_writes_only_under_build():
    """The recipe: no command writes a tracked file (the README is make readme's), every output under build/."""
    run = subprocess.run(["make", "-n", "student"], cwd=ROOT, capture_output=True, text=True)
    commands = [ln for ln in run.stdout.splitlines() if "tools/" in ln]
    assert commands and not [c for c in commands if "--write" in c], commands
    for command in commands:
        words = command.split()
        outs = [words[k + 1] for k, w in enumerate(words) if w == "--out"]
        assert outs and all(o.startswith("build/") for o in outs), command


def test_a_rebuild_of_an_unchanged_workbook_is_no_commit(student_edition, tmp_path):
    """make_student.py again over the same edition: nothing changed, no commit, nothing written in the workbook."""
    edition = tmp_path / "student"
    shutil.copytree(student_edition, edition, symlinks=True)
    head, before = _git(edition, "rev-parse", "HEAD"), _status(ROOT)
    run = subprocess.run([sys.executable, "tools/make_student.py", "--out", str(edition)], cwd=ROOT,
                         capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "nothing changed since the last make student, no new commit" in run.stdout, run.stdout[-1500:]
    assert _git(edition, "rev-parse", "HEAD") == head and _status(edition) == ""
    assert _status(ROOT) == before  # the workbook's own files: untouched


@pytest.fixture(scope="module")
def puller(student_edition) -> Path:
    """The python of the class hub's environment (JupyterHub, nbgitpuller; installed once in build/hub)."""
    venv = hub.ensure_venv(ROOT / "build" / "hub", student_edition)
    return venv / "bin" / "python"


def _pull(python: Path, repo: Path, target: Path) -> None:
    """What the hub's link does: nbgitpuller clones ``repo`` into ``target``, or merges its update."""
    run = subprocess.run([str(python), "-m", "nbgitpuller.pull", repo.as_uri(), "main", str(target)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]


def _student_works(notebook: Path) -> str:
    """Write an answer and run two cells (outputs of their own) in a notebook; its saved text."""
    nb = nbformat.read(notebook, as_version=4)
    answer = next(c for c in nb.cells if "exercise" in c.metadata.get("tags", []) and c.cell_type == "markdown")
    answer.source = "**✏️ 你的答案**:the rebuilt matrix equals rRp2t to rounding, so the two agree."
    for cell in [c for c in nb.cells if c.cell_type == "code"][:2]:
        cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="my own run\n")]
        cell.execution_count = 7
    nbformat.write(nb, notebook)
    return notebook.read_text(encoding="utf-8")


def _instructor_updates(repo: Path, notebooks: list[str]) -> None:
    """An update of the edition: a sentence fixed and an illustration's output changed in each notebook."""
    for name in notebooks:
        path = repo / "notebooks" / name
        nb = nbformat.read(path, as_version=4)
        prose = next(c for c in nb.cells if c.cell_type == "markdown" and "exercise" not in c.metadata.get("tags", []))
        prose.source += "\n\n(The instructor's fix.)"
        for cell in nb.cells:
            if cell.cell_type == "code" and cell.outputs:
                cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="the instructor's output\n")]
        nbformat.write(nb, path)
    _git(repo, "commit", "-qam", "Student edition: the instructor's update")


@pytest.mark.parametrize("attributes", [True, False], ids=["with the edition's .gitattributes", "without"])
def test_nbgitpuller_keeps_what_a_student_changed(student_edition, puller, tmp_path, attributes):
    """A student answers in notebook 02 and runs it; the instructor updates 02 and 03; the link again. With the
    edition's .gitattributes the student's 02 is theirs byte for byte and 03 is the update; without it, git's
    line merge splices the instructor's lines into the student's notebook (what the attribute prevents)."""
    repo = tmp_path / "class-repository"
    shutil.copytree(student_edition, repo, symlinks=True)
    assert (repo / ".gitattributes").read_text().count("*.ipynb merge=binary") == 1
    if not attributes:
        (repo / ".gitattributes").unlink()
        _git(repo, "commit", "-qam", "no attributes")
    home = tmp_path / "home" / hub.TARGET
    _pull(puller, repo, home)
    mine = _student_works(home / "notebooks" / "02_joint_angles.ipynb")
    _instructor_updates(repo, ["02_joint_angles.ipynb", "03_static_offset.ipynb"])
    _pull(puller, repo, home)
    after = (home / "notebooks" / "02_joint_angles.ipynb").read_text(encoding="utf-8")
    json.loads(after)  # a notebook still
    untouched = (home / "notebooks" / "03_static_offset.ipynb").read_text(encoding="utf-8")
    assert untouched == (repo / "notebooks" / "03_static_offset.ipynb").read_text(encoding="utf-8")  # the update
    if attributes:
        assert after == mine  # the student's answers and outputs, and nothing of the instructor's
    else:
        assert after != mine and "(The instructor's fix.)" in after and "my own run" in after
