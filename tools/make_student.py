"""Build the student edition of the workbook from the solution workbook (the only copy).

Usage: ``python tools/make_student.py --out build/student`` (``make student``).

* ``lib/``: in every module, the functions named in its ``__exercises__`` keep
  their signature and docstring, and their body becomes ``raise
  NotImplementedError``; the helpers named in ``__solution_only__`` are removed,
  and so is a module marked ``__instructor_only__ = True`` (``lib/given/jcs.py``).
* ``notebooks/``: the exercises of the solution notebooks (their prompts, hints,
  ``solution`` cells and ``# BEGIN SOLUTION`` regions, ``tools/exercises.py``)
  become the student's: prompts and scaffolding stay, answers become ✏️ answer
  boxes and starter cells, ``instructor-only`` cells go.  Each notebook is then
  executed twice (a run whose inputs are unchanged since a build is read back:
  ``tools/notebook_cache.py``).  With the reference ``lib``: it must run without an error
  (no scaffolding depends on an answer), and the outputs of its
  ``illustration`` cells (figures and players that give nothing away) and of its
  ``prose`` cells (sentences formatted from the trial's results, ``lib.given.prose``)
  are kept; all other outputs are cleared.  With the stubbed ``lib``: exactly the cells
  that fail are tagged ``raises-exception``, so a run never stops at an
  unfinished function; the build fails if a notebook's first error is anything
  but ``NotImplementedError``; and a ``prose`` cell whose sentence is not the same
  as with the reference ``lib`` (it states the student's results: the course
  trial's are the homework's answers) ships without it (:func:`keep_given_prose`).
  Each answer cell's tag ``ex-<notebook>-<name>`` (``ex-04-q1a``) is how the grader
  collects every student's answer to it.
* ``lib/given/checkdata/``: the public checks (inputs, expected results, the results
  of the usual mistakes) that ``check(...)`` and ``make check`` run; the hidden
  checks (``tools/check_cases.py``) stay here.
* ``data/``, the environment files, the tests of what the checks judge (``tools/contract.py``: the handout
  functions' docstrings also get a ``Graded`` section there), a student Makefile and README (zh-TW) are
  copied or written beside them; the Makefile's and env.mk's lines (``make help``, the install notes) come from
  the message catalogue of the course's language (:func:`lib.given.messages.render`).  Every prompt ends with its points (``course.toml``).
* The answer scan (``tools/answer_scan.py``) then reads every file of the edition for
  the homework's answers, computed with the reference solution on the notebooks'
  trial; one found stops the build before anything is zipped or committed.
"""

from __future__ import annotations

import argparse
import ast
import functools
import os
import re
import shutil
import subprocess
import threading
from pathlib import Path

import jupytext
import nbformat

from lib.given import course, messages
from lib.given.catalogue import DATA_DIR
import answer_scan
import contract
import course_docs
import notebook_cache
from exercises import FIGURE_WORDS, UNSHOWN, ExerciseError, student_cells

ROOT = Path(__file__).resolve().parents[1]
COPIED = ["data", "course.toml", "requirements.txt", "constraints.txt", "environment.yml", "pyproject.toml", "jupytext.toml", "env.mk"]
#: the edition's tests: of each test_*.py only the tests of what the checks judge (tools/contract.py)
STUDENT_TESTS = ["__init__.py", "conftest.py", "helpers.py", "test_rotations.py", "test_segments.py"]
#: where the workbook's ``tests/conftest.py`` stops being the edition's (what follows needs the workbook's tools)
EDITION_CUT = "# --------------------------------------------------------------------------- the instructor's"
TEMPLATES = Path(__file__).resolve().parent / "student_template"
#: what only the instructor runs (the sites, the browser tests, tests on two cores, nbval): not in the edition's
#: environment, which holds what students run (JupyterLab, the notebooks' packages, pytest and scipy for lib's tests)
INSTRUCTOR_ONLY = {"sphinx", "myst-nb", "sphinx-book-theme", "sphinx-copybutton", "jieba", "django-static-mathjax",
                   "playwright", "axe-playwright-python", "pytest-xdist", "pyyaml", "nbval"}
#: what ``make check`` imports (the self-check and the student's three files): the edition's first, small install
CHECK_PACKAGES = ("numpy", "sympy")
#: the cells whose outputs the edition keeps (computed with the reference lib): figures, players, the trial's prose
KEPT = {"illustration", "prose"}
#: a prose cell's output in the edition when its sentence states the student's results (:func:`keep_given_prose`)
PROSE_UNSHOWN = "*(▶ 這段話由你的結果寫成:完成上面的習題後,在 JupyterLab 執行這一格就會看到。)*"
GITIGNORE = ".venv/\nbuild/\n*.egg-info/\n__pycache__/\n.ipynb_checkpoints/\n.jupyter/\n"
#: a notebook is merged whole: nbgitpuller merges the instructor's update with ``-Xours``, and with this a notebook
#: the student changed stays theirs, outputs and answers, while one they never touched takes the update (git's
#: line merge would splice the instructor's JSON lines into the student's notebook)
GITATTRIBUTES = ("# A notebook is merged whole (nbgitpuller: git merge -Xours): yours if you changed it, else the update.\n"
                 "*.ipynb merge=binary\n")


def _package(line: str) -> str | None:
    """The package a pin line names (``numpy==2.4.6``, ``  - matplotlib-base==3.10.9``), else None."""
    m = re.match(r"^\s*(?:-\s*)?([A-Za-z0-9_.\-]+)\s*==", line)
    return m.group(1).lower() if m else None


def student_requirements(text: str) -> str:
    """``requirements.txt`` (or ``environment.yml``) without the instructor's packages and their comments."""
    kept, comments = [], []
    for line in text.splitlines():
        if line.lstrip().startswith("#"):
            comments.append(line)
            continue
        name = _package(line)
        if name and name.replace("matplotlib-base", "matplotlib") in INSTRUCTOR_ONLY:
            comments = []
            continue
        kept += comments + [line]
        comments = []
    # no install of the workbook itself: notebooks/lib (and the edition's root) make ``import lib`` work without
    # one, and repo2docker (Binder) builds the environment before the repository's files are there
    kept = [line for line in kept if line.strip() not in ("- -e .", "-e .")]
    if kept and kept[-1].strip() == "- pip:":
        kept.pop()
        if kept and kept[-1].strip() == "- pip":
            kept.pop()
    while kept and kept[0].lstrip().startswith("#"):  # the workbook's header speaks of its own tests
        kept.pop(0)
    header = ("# The student edition's environment: what students run (JupyterLab, the notebooks' packages, pytest and\n"
              "# scipy for the tests of lib/), pinned as in the instructor's workbook (make student writes this file).\n")
    return header + "\n".join(kept) + "\n"


def check_requirements(text: str) -> str:
    pins = [line for line in text.splitlines() if _package(line) in CHECK_PACKAGES]
    return ("# What make check needs (installed first, in seconds); make lab and make submit add requirements.txt.\n"
            + "\n".join(pins) + "\n")


def _marked(tree: ast.Module, name: str) -> tuple[str, ...]:
    """The tuple assigned to a module-level marker such as ``__exercises__`` (empty if absent)."""
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return tuple(ast.literal_eval(node.value))
    return ()


@functools.lru_cache(maxsize=1)
def exercise_notebooks() -> dict[str, str]:
    """Each function a notebook's ✏️ prompt asks to write in ``lib/`` (tagged ``in-lib``) -> that notebook's name:
    the first notebook whose such prompt names it (`` `Rot2Ang` ``)."""
    found = {}
    for source in sorted((ROOT / "notebooks").glob("*.py")):
        for cell in jupytext.read(source).cells:
            if {"prompt", "in-lib"} <= set(cell.metadata.get("tags", [])):
                for name in re.findall(r"`([A-Za-z_]\w*)", cell.source):
                    found.setdefault(name, source.stem)
    return found


def stub_line(name: str) -> str:
    """The statement an exercise's body becomes: it raises NotImplementedError saying, in the course's language,
    that the function is the student's to write and in which notebook (a figure of notebook 01 that needs a
    function of notebook 02 then says so)."""
    notebook = exercise_notebooks().get(name)
    message = (messages.say("stub.unfinished", name=name, notebook=notebook) if notebook
               else messages.say("stub.unfinished_lib", name=name))
    return f"raise NotImplementedError({message!r})"


def stub_module(source: str) -> str:
    """Source of a lib module with its exercises stubbed and its solution-only helpers removed."""
    tree = ast.parse(source)
    exercises, solution_only = _marked(tree, "__exercises__"), _marked(tree, "__solution_only__")
    missing = set(exercises + solution_only) - {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    if missing:
        raise SystemExit(f"markers name functions that do not exist: {sorted(missing)}")
    lines = source.splitlines(keepends=True)
    edits = []  # (first line, last line) 1-based inclusive, replacement text
    for node in tree.body:
        if not isinstance(node, ast.FunctionDef):
            continue
        if node.name in solution_only:
            first = min([d.lineno for d in node.decorator_list] + [node.lineno])
            edits.append((first, node.end_lineno, ""))
        elif node.name in exercises:
            has_doc = isinstance(node.body[0], ast.Expr) and isinstance(getattr(node.body[0], "value", None),
                                                                        ast.Constant)
            if not has_doc or len(node.body) < 2:
                raise SystemExit(f"{node.name}: an exercise needs a docstring and a body")
            body = node.body[1]
            indent = " " * body.col_offset
            edits.append((body.lineno, node.end_lineno, f"{indent}{stub_line(node.name)}\n"))
    for node in tree.body:  # the list of what was removed goes too: its names are the solution's
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__solution_only__" for t in node.targets):
            edits.append((node.lineno, node.end_lineno, ""))
    for first, last, text in sorted(edits, reverse=True):
        lines[first - 1:last] = [text]
    stubbed = drop_unused("".join(lines))
    ast.parse(stubbed)  # still valid Python
    return stubbed


def drop_unused(source: str) -> str:
    """``source`` without what only the removed code used: a private module-level name (``_ONE = ...``) that
    nothing uses, and a name imported from ``lib.given`` that the module neither uses nor mentions, unless its
    docstrings name the module it comes from (a given helper only the solution used, such as a fast ``atan2``
    that is NaN at (0, 0), is no trap left to the student)."""
    while True:
        tree = ast.parse(source)
        used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
        used |= {n.value.id for n in ast.walk(tree) if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)}
        text = " ".join(ast.get_docstring(n) or "" for n in ast.walk(tree)
                        if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef)))
        mentioned = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", text))
        lines = source.splitlines(keepends=True)
        edits = []
        for node in tree.body:
            if isinstance(node, ast.Assign) and all(isinstance(t, ast.Name) and t.id.startswith("_")
                                                    and not t.id.startswith("__") and t.id not in used
                                                    for t in node.targets):
                edits.append((node.lineno, node.end_lineno, ""))
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lib.given"):
                if node.module in text:  # a given module the text points the student to: all of it stays
                    continue
                kept = [a for a in node.names if (a.asname or a.name) in used | mentioned]
                if len(kept) < len(node.names):
                    names = ", ".join(a.name + (f" as {a.asname}" if a.asname else "") for a in kept)
                    edits.append((node.lineno, node.end_lineno, f"from {node.module} import {names}\n" if kept else ""))
        if not edits:
            return source
        for first, last, text in sorted(edits, reverse=True):
            lines[first - 1:last] = [text]
        source = "".join(lines)


def student_notebook(source: Path) -> nbformat.NotebookNode:
    """The student edition of a py:percent solution notebook (no outputs yet; see ``tools/exercises.py``)."""
    nb = jupytext.read(source)
    nb.metadata.pop("jupytext", None)
    try:
        nb.cells = student_cells(nb.cells, source.stem, course.current())
    except ExerciseError as exc:
        raise SystemExit(f"{source.name}: {exc}") from None
    return nb


def stable_ids(nb: nbformat.NotebookNode) -> None:
    """Give each cell an id made from its type and text (``-2``, ``-3`` … for repeats), not a random one.

    An unchanged notebook then comes out byte for byte the same, so a rebuild of the edition changes only
    what changed (a small history; nbgitpuller leaves a student's copy of an unchanged notebook alone)."""
    import hashlib

    seen: dict[str, int] = {}
    for cell in nb.cells:
        digest = hashlib.sha256(f"{cell.cell_type}\0{cell.source}".encode()).hexdigest()[:12]
        seen[digest] = seen.get(digest, 0) + 1
        cell["id"] = digest if seen[digest] == 1 else f"{digest}-{seen[digest]}"


def keep_illustrations(nb: nbformat.NotebookNode, workdir: Path) -> bool:
    """Run ``nb`` with the reference ``lib``; keep the outputs of its ``illustration`` and ``prose`` cells only.

    Refuses (SystemExit) a notebook that raises: its scaffolding would depend on an answer.  Returns whether the
    run was read back (:mod:`notebook_cache`).
    """
    ran, reused = notebook_cache.run(nb, workdir, ROOT)
    for k, (cell, done) in enumerate(zip(nb.cells, ran.cells)):
        if cell.cell_type != "code":
            continue
        errors = [o for o in done.outputs if o.output_type == "error"]
        if errors:
            raise SystemExit(f"{workdir.name}: with the reference lib, student cell {k} raises {errors[0].ename}: "
                             "scaffolding must not depend on an answer\n" + cell.source[:300])
        if KEPT & set(cell.metadata.get("tags", [])):
            cell.outputs, cell.execution_count = done.outputs, None
            for out in cell.outputs:
                if out.get("output_type") == "execute_result":
                    out["execution_count"] = None  # nbformat: an execute_result keeps the key (null)
    return reused


def note_unshown_figures(nb: nbformat.NotebookNode) -> None:
    """Prose that speaks of a figure whose cell keeps no output in the edition says so (:data:`exercises.UNSHOWN`).

    A prompt or hint asks for a figure; a widget cell shows one in a kernel: neither needs the note."""
    for k, cell in enumerate(nb.cells):
        tags = cell.metadata.get("tags", [])
        if cell.cell_type != "markdown" or {"prompt", "exercise", "hint"} & set(tags) or \
                cell.source.startswith("<details>") or not any(w in cell.source for w in FIGURE_WORDS):
            continue
        following = next((c for c in nb.cells[k + 1:] if c.cell_type == "code"), None)
        shown = following is not None and any("image/png" in o.get("data", {}) or "text/html" in o.get("data", {})
                                              for o in following.outputs)
        widget = following is not None and "nbval-ignore-output" in following.metadata.get("tags", [])
        if not (shown or widget):
            cell.source = cell.source.rstrip() + "\n\n" + UNSHOWN


def run_student_lib(nb: nbformat.NotebookNode, workdir: Path,
                    student_root: Path) -> tuple[nbformat.NotebookNode, bool]:
    """``nb`` executed against the student ``lib`` (its exercises unfinished): a copy with its outputs, and whether
    that run was read back (:mod:`notebook_cache`)."""
    return notebook_cache.run(nb, workdir, student_root)  # the student lib shadows the installed one


def tag_failing_cells(nb: nbformat.NotebookNode, ran: nbformat.NotebookNode) -> str | None:
    """Tag the cells of ``nb`` that fail in ``ran`` (:func:`run_student_lib`) ``raises-exception``;
    return the first error's name."""
    first = None
    for cell, done in zip(nb.cells, ran.cells):
        if cell.cell_type != "code":
            continue
        errors = [o for o in done.outputs if o.output_type == "error"]
        if errors:
            first = first or errors[0].ename
            tags = cell.metadata.setdefault("tags", [])
            if "raises-exception" not in tags:
                tags.append("raises-exception")
    return first


def _shown(outputs) -> list:
    """What a cell's outputs show (their kinds, streams and data), without counts or metadata."""
    return [(o.get("output_type"), o.get("name"), o.get("text"), o.get("data")) for o in outputs]


def keep_given_prose(nb: nbformat.NotebookNode, ran: nbformat.NotebookNode) -> list[int]:
    """A ``prose`` cell keeps the sentence the reference ``lib`` wrote only if the student's unfinished ``lib``
    (``ran``: :func:`run_student_lib`) writes the same: then it depends on given data alone (the file, its
    plates, its events). A sentence that changes, or a cell that fails, states what the student computes (it is
    downstream of a graded function): the cell ships with :data:`PROSE_UNSHOWN`, and the student's own run
    writes the sentence from their results. Returns the indices of the cells so emptied."""
    emptied = []
    for k, (cell, done) in enumerate(zip(nb.cells, ran.cells)):
        if cell.cell_type != "code" or "prose" not in cell.metadata.get("tags", []):
            continue
        if _shown(cell.outputs) != _shown(done.outputs):
            cell.outputs = [nbformat.v4.new_output("display_data", data={"text/markdown": PROSE_UNSHOWN,
                                                                          "text/plain": PROSE_UNSHOWN})]
            emptied.append(k)
    return emptied


_SOURCES_LOCK = threading.Lock()  # the grader's threads ask at once: made once


def student_sources() -> tuple:
    """(path in ``lib/``, source) of every module of the student edition's ``lib``, ``given/`` included
    (made once per process); a module marked ``__instructor_only__ = True`` is left out."""
    with _SOURCES_LOCK:
        return _student_sources()


@functools.lru_cache(maxsize=1)
def _student_sources() -> tuple:
    lib = ROOT / "lib"
    sources = ((m, m.read_text(encoding="utf-8")) for m in sorted(lib.rglob("*.py")) if "__pycache__" not in m.parts)
    return tuple((m.relative_to(lib).as_posix(), stub_module(contract.with_graded_sections(text)))
                 for m, text in sources if not instructor_only(ast.parse(text)))


def instructor_only(tree: ast.Module) -> bool:
    """The module says ``__instructor_only__ = True``: it answers a question, and the edition leaves it out."""
    return any(isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__instructor_only__"
                                                    for t in node.targets) and ast.literal_eval(node.value) is True
               for node in tree.body)


def write_student_lib(dest: Path) -> None:
    """The student edition of ``lib/`` into ``dest``: every module through :func:`stub_module`,
    and the public check data (``check(...)`` cells read it)."""
    dest.mkdir(parents=True)
    for name, source in student_sources():
        (dest / name).parent.mkdir(parents=True, exist_ok=True)
        (dest / name).write_text(source, encoding="utf-8")
    shutil.copytree(DATA_DIR, dest / DATA_DIR.relative_to(ROOT / "lib"))
    for data in (ROOT / "lib").rglob("*.toml"):  # the marker sets (lib/given/markersets/*.toml)
        shutil.copy2(data, dest / data.relative_to(ROOT / "lib"))


def commit_edition(out: Path, history: Path | None = None) -> None:
    """Commit the edition's files to its git repository, branch ``main``.

    ``history`` is the ``.git`` of the edition built before (moved aside while the files were rewritten): the new
    files become one more commit on it, so the class repository takes a plain ``git push`` and the students'
    nbgitpuller copies merge the change. Without it, a new repository with one commit."""
    if shutil.which("git") is None:
        print("git not found: build/student is not a git repository (the zip and the folder are complete)")
        return
    env = {**os.environ, "GIT_AUTHOR_NAME": "HMA course", "GIT_AUTHOR_EMAIL": "course@localhost",
           "GIT_COMMITTER_NAME": "HMA course", "GIT_COMMITTER_EMAIL": "course@localhost"}

    def git(*cmd: str) -> str:
        return subprocess.run(["git", *cmd], cwd=out, check=True, env=env, capture_output=True, text=True).stdout

    if history is not None:
        shutil.move(history, out / ".git")
    else:
        git("init", "-q", "-b", "main")
    git("add", "-A")
    if history is not None and not git("status", "--porcelain").strip():
        print(f"git repository: {out}: nothing changed since the last make student, no new commit")
        return
    git("commit", "-q", "-m", "Student edition" if history is None else "Student edition: the instructor's update")
    commits = git("rev-list", "--count", "HEAD").strip()
    print(f"git repository: {out} (branch main, {commits} commit(s)): git -C {out} push <the class repository> main")


def set_history_aside(out: Path) -> Path | None:
    """Move the edition's ``.git`` aside while its files are rewritten; where it is now (None: no history yet).

    A rebuild is then one more commit on it (a plain push; nbgitpuller merges it). A build that stopped after
    this left the history aside, not gone: the next one finds it there."""
    history = out.parent / f".{out.name}.git-kept"
    if (out / ".git").is_dir():
        shutil.rmtree(history, ignore_errors=True)
        shutil.move(out / ".git", history)
    return history if history.is_dir() else None


def build(out: Path) -> None:
    history = set_history_aside(out)
    if out.exists():
        shutil.rmtree(out)
    write_student_lib(out / "lib")
    for name in COPIED:
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, out / name)
    (out / "tests").mkdir()
    for name in STUDENT_TESTS:
        source = (ROOT / "tests" / name).read_text(encoding="utf-8")
        if name.startswith("test_"):
            source = contract.graded_tests(source, name)
        elif name == "conftest.py":  # the seeded generator and the checks marker, not the instructor's fixtures
            source = source[:source.index(EDITION_CUT)].rstrip() + "\n"
        (out / "tests" / name).write_text(source, encoding="utf-8")
    for name in ("requirements.txt", "environment.yml"):  # what students run, no more
        (out / name).write_text(student_requirements((ROOT / name).read_text(encoding="utf-8")), encoding="utf-8")
    (out / "requirements-check.txt").write_text(
        check_requirements((ROOT / "requirements.txt").read_text(encoding="utf-8")), encoding="utf-8")
    (out / ".gitignore").write_text(GITIGNORE, encoding="utf-8")
    (out / ".gitattributes").write_text(GITATTRIBUTES, encoding="utf-8")
    for template in TEMPLATES.iterdir():
        if template.suffix == ".md":  # the course's facts (points, notebooks, limits) from course.toml
            (out / template.name).write_text(course_docs.render(template.read_text(encoding="utf-8")),
                                             encoding="utf-8")
        else:  # the Makefile, env.mk: each {{ id }} from the edition's message catalogue (make help, install lines)
            (out / template.name).write_text(messages.render(template.read_text(encoding="utf-8")), encoding="utf-8")
    (out / "notebooks").mkdir()
    shutil.copytree(ROOT / "notebooks" / "lib", out / "notebooks" / "lib")  # ``import lib`` there, nothing installed
    prompts, written = {}, set()
    for source in sorted((ROOT / "notebooks").glob("*.py")):
        nb = student_notebook(source)
        for cell in nb.cells:  # each exercise's prompt is its own, across the whole workbook
            if "prompt" in cell.metadata.get("tags", []):
                if "in-lib" not in cell.metadata["tags"]:
                    written |= {t for t in cell.metadata["tags"] if t.startswith("ex-")}
                if cell.source.strip() in prompts:
                    raise SystemExit(f"{source.name}: the same prompt as {prompts[cell.source.strip()]}")
                prompts[cell.source.strip()] = source.name
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
        reused = keep_illustrations(nb, out / "notebooks")
        ran, again = run_student_lib(nb, out / "notebooks", out)
        first_error = tag_failing_cells(nb, ran)
        emptied = keep_given_prose(nb, ran)
        note_unshown_figures(nb)
        if first_error not in (None, "NotImplementedError"):
            raise SystemExit(f"{source.name}: the student notebook first fails with {first_error}, "
                             "not at an unfinished exercise")
        stable_ids(nb)
        nbformat.write(nb, out / "notebooks" / f"{source.stem}.ipynb")
        jupytext.write(nb, out / "notebooks" / source.name, fmt="py:percent")
        tagged = sum("raises-exception" in c.metadata.get("tags", []) for c in nb.cells)
        print(f"student {source.stem}: {len(nb.cells)} cells, {tagged} tagged raises-exception "
              f"(first error: {first_error}); {len(emptied)} prose cell(s) left for the student's run"
              f"{'; its runs unchanged, read back' if reused and again else ''}")
    stale = sorted(set(course.current().written) - written)
    if stale:
        raise SystemExit(f"course.toml [written] names no ✏️ exercise of the notebooks: {', '.join(stale)}")
    answers = answer_scan.handout_answers()
    files = answer_scan.refuse_answers(out, answers)  # SystemExit naming each answer found: nothing is zipped
    print(f"answer scan: {files} files of the edition, none holds an answer of the homework ({answers.trial})")
    archive = shutil.make_archive(str(out.parent / out.name), "zip", root_dir=out.parent, base_dir=out.name)
    print(f"student edition: {out}; for an LMS: {archive} ({Path(archive).stat().st_size / 2**20:.1f} MiB)")
    commit_edition(out, history)  # a repository ready to push (GitHub Classroom, a hub's nbgitpuller)
    if course_docs.stale(ROOT / "README.md"):  # the workbook's README is tracked: said, never rewritten here
        print("note: README.md's course blocks differ from course.toml: run make readme to refresh them")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "build" / "student")
    build(parser.parse_args().out.resolve())


if __name__ == "__main__":
    main()
