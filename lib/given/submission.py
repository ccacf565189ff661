"""Handing in the homework: what a submission holds, and ``make submit``.

``make submit`` (``python -m lib.given.submission [--id ID]``, run in the student
edition's folder) does, in order:

0. brings each notebook and its ``.py`` twin in line (:mod:`lib.given.pairs`: the newer file's cells win,
   the other file is kept in ``build/sync-backup/``), so an answer typed in either file is packed;
1. runs the public checks (``python -m lib.given.selfcheck``, in its own process);
2. executes the notebooks of :data:`NOTEBOOKS` top to bottom, in turn in one kernel that imports this
   folder's ``lib``, each as if in a fresh kernel (:func:`run_notebooks`) and within :data:`NOTEBOOK_LIMIT` seconds;
3. writes ``build/hw2-<ID>.zip``: :data:`FILES`, the executed notebooks and
   :data:`MANIFEST` (student id, time, public score, which notebooks ran cleanly,
   the ✏️ answer cells left as given, a SHA-256 per file).

It lists what went in and warns, without refusing, about a notebook that raised
or ran out of time and about ✏️ cells left as given; a cell is named as JupyterLab
numbers it (the first cell is 1) with the title of its ✏️ exercise (:func:`where`).  The student's own
notebooks are not changed: the zip holds the executed copies.  The grader
(``tools/grade.py``) reads the same layout, from the zip or an unpacked folder.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import time
import zipfile
from datetime import datetime, timezone
from pathlib import Path

import nbformat

from lib.given import course
from lib.given.messages import read, say, t

FILES, NOTEBOOKS, MANIFEST = course.FILES, course.NOTEBOOKS, course.MANIFEST  # the spec's (lib/given/course.py)
NOTEBOOK_LIMIT = course.current().limits.notebook_seconds  # the grader's too: course.toml's [limits]
CHECK_LIMIT = course.current().limits.public_checks_seconds
STUDENT_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,31}$")

#: The exercise cells of the student edition (``tools/exercises.py`` writes them): tagged ``exercise``, their
#: exercise's id ``ex-<nb>-<name>`` and ``given-<hash>``, the hash of their text as given.
EXERCISE_TAG = "exercise"


def answer_cells(nb: nbformat.NotebookNode) -> list[int]:
    """Indices of the ✏️ exercise cells of a notebook."""
    return [k for k, c in enumerate(nb.cells) if EXERCISE_TAG in c.metadata.get("tags", [])]


def given_tag(source: str) -> str:
    """The tag that records a cell's text as given: ``given-`` and 12 hex digits of its SHA-256."""
    return "given-" + hashlib.sha256(source.strip().encode("utf-8")).hexdigest()[:12]


def untouched(nb: nbformat.NotebookNode) -> list[int]:
    """The ✏️ cells whose text is still the one given (its ``given-<hash>`` tag)."""
    return [k for k in answer_cells(nb) if given_tag(nb.cells[k].source) in nb.cells[k].metadata.get("tags", [])]


def exercise_titles(nb: nbformat.NotebookNode) -> dict[str, str]:
    """Exercise id (``ex-04-q1a``) -> the title its prompt starts with in bold (``✏️ 問題一 (a)``)."""
    titles = {}
    for cell in nb.cells:
        tags = cell.metadata.get("tags", [])
        if "prompt" in tags:
            title = re.match(r"\s*\*\*(.+?)\*\*", cell.source)
            for tag in tags:
                if tag.startswith("ex-"):
                    titles[tag] = (title.group(1) if title else cell.source.strip().splitlines()[0][:60]).strip()
    return titles


def where(nb: nbformat.NotebookNode, indices: list[int]) -> str:
    """Cells (0-based indices) as a student finds them in JupyterLab: numbered from 1, grouped under the title of
    their ✏️ exercise, e.g. ``✏️ 問題一 (a):第 8 格;✏️ 問題一 (b):第 10、11 格`` (``submit.cells`` and
    ``submit.group`` of the edition's language)."""
    titles = exercise_titles(nb)
    groups: dict[str, list[int]] = {}
    for k in indices:
        tags = nb.cells[k].metadata.get("tags", []) if 0 <= k < len(nb.cells) else []
        ids = [t for t in tags if t.startswith("ex-")]
        exercise = next((titles[i] for i in ids if i in titles), None)
        if exercise is None:  # a further cell of an exercise: ex-04-q1b-2
            exercise = next((titles[b] for i in ids if (b := re.sub(r"-\d+$", "", i)) in titles), "")
        groups.setdefault(exercise, []).append(k + 1)
    def cells(numbers: list[int]) -> str:
        return say("submit.cells" if len(numbers) == 1 else "submit.cells_many",
                   numbers=t("submit.cell_sep").join(map(str, numbers)))

    return t("submit.group_sep").join(say("submit.group", title=title, cells=cells(numbers)) if title else cells(numbers)
                                      for title, numbers in groups.items())


def error_cells(nb: nbformat.NotebookNode) -> list[int]:
    """Indices of the code cells whose outputs hold an error."""
    return [k for k, c in enumerate(nb.cells) if c.cell_type == "code"
            and any(o.get("output_type") == "error" for o in c.get("outputs", []))]


def run_notebooks(paths, lib_root: Path, limit: float = NOTEBOOK_LIMIT, env: dict | None = None,
                  draft: bool = False):
    """Execute a copy of each notebook of ``paths`` in turn, in one kernel that imports ``lib_root/lib``, each
    as if in a fresh kernel (:func:`lib.given.nbrun.execute_each`) and within ``limit`` seconds.  ``draft``
    (the grader's runs): figures outside the ✏️ cells are drawn but not kept (:func:`lib.given.plots.draft`).

    Yields
    ------
    k : int
        Each notebook's index in ``paths``, as it ends.
    nb : NotebookNode
        The executed copy (cells past a time-out keep no outputs).
    status : dict
        ``ran`` (top to bottom without an error), ``errors`` (cell indices),
        ``timed_out``, ``seconds`` (and ``failure`` when the kernel died).
    """
    from nbclient.exceptions import CellTimeoutError

    from lib.given.nbrun import execute_each

    nbs = [nbformat.read(path, as_version=4) for path in paths]
    for nb in nbs:
        for cell in nb.cells:  # a fresh run: nothing of an earlier run survives
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
    base = os.environ if env is None else env
    # lib_root first; what the environment already puts on the path (the sandbox's packages) after it
    kernel_env = {**base, "PYTHONPATH": os.pathsep.join(filter(None, [str(lib_root), base.get("PYTHONPATH")]))}
    cwd = Path(paths[0]).parent if paths else Path()
    start = time.monotonic()
    for k, nb, stopped in execute_each(nbs, cwd, allow_errors=True, env=kernel_env, limit=limit,
                                       full_figures=answer_cells if draft else None):
        errors, timed_out = error_cells(nb), isinstance(stopped, CellTimeoutError)
        status = {"ran": not (errors or stopped), "errors": errors, "timed_out": timed_out,
                  "seconds": round(time.monotonic() - start, 1)}
        if stopped is not None and not timed_out:
            status["failure"] = say("submit.kernel_died", error=stopped)
        start = time.monotonic()
        yield k, nb, status


def run_notebook(path: Path, lib_root: Path, limit: float = NOTEBOOK_LIMIT, env: dict | None = None) -> tuple:
    """Execute a copy of the notebook ``path`` in a fresh kernel that imports ``lib_root/lib``:
    ``(nb, status)`` as :func:`run_notebooks` yields them."""
    _, nb, status = next(run_notebooks([path], lib_root, limit, env))
    return nb, status


def public_score(root: Path, limit: float = CHECK_LIMIT) -> dict:
    """Run ``python -m lib.given.selfcheck`` in ``root``; its last ``public checks: X/Y`` line (``selfcheck.summary``,
    in any language) as numbers."""
    try:
        run = subprocess.run([sys.executable, "-m", "lib.given.selfcheck"], cwd=root, capture_output=True, text=True,
                             timeout=limit, env={**os.environ, "PYTHONPATH": str(root)})
    except subprocess.TimeoutExpired:
        return {"passed": 0, "total": None, "error": say("submit.checks_timeout", limit=limit)}
    found = read("selfcheck.summary", run.stdout)
    if not found or not (found["passed"].isdigit() and found["total"].isdigit()):
        tail = (run.stderr or run.stdout).strip().splitlines()[-1:] or [t("submit.no_output")]
        return {"passed": 0, "total": None, "error": say("submit.checks_failed", tail=tail[0])}
    passed, total = int(found["passed"]), int(found["total"])
    return {"passed": passed, "total": total}


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def pack(root: Path, student_id: str, limit: float = NOTEBOOK_LIMIT, log=print) -> Path:
    """Check, execute and pack the homework in ``root``; returns the zip's path (see the module docstring)."""
    if not STUDENT_ID.match(student_id):
        raise ValueError(say("submit.bad_id", got=repr(student_id)))
    missing = [f for f in FILES if not (root / f).is_file()]
    missing += [f"notebooks/{n}.ipynb" for n in NOTEBOOKS if not (root / "notebooks" / f"{n}.ipynb").is_file()]
    if missing:
        raise ValueError(say("submit.missing", root=root, files=", ".join(missing)))

    from lib.given.pairs import PairError, sync

    try:
        sync(root, log=log)  # an answer typed in a notebook's .py reaches the zip too
    except PairError as exc:
        raise ValueError(str(exc)) from None
    log(t("submit.step_checks"))
    score = public_score(root)
    log(say("submit.score", passed=score["passed"], total=score["total"] if score["total"] is not None else "?")
        + (say("submit.score_note", error=score["error"]) if "error" in score else ""))
    contents: dict[str, bytes] = {f: (root / f).read_bytes() for f in FILES}
    notebooks, warnings = {}, []
    log(t("submit.step_notebooks"))
    for k, nb, status in run_notebooks([root / "notebooks" / f"{name}.ipynb" for name in NOTEBOOKS], root, limit):
        name = NOTEBOOKS[k]
        status["untouched_answers"] = untouched(nb)
        notebooks[name] = status
        contents[f"notebooks/{name}.ipynb"] = nbformat.writes(nb).encode("utf-8")
        state = t("submit.ran") if status["ran"] else (
            say("submit.timed_out", limit=limit) if status["timed_out"] else
            status.get("failure") or say("submit.raised", n=len(status["errors"])))
        log(say("submit.notebook", name=name, state=state, seconds=status["seconds"]))
        if not status["ran"]:
            warnings.append(say("submit.stopped", name=name, state=state)
                            + (say("submit.where_note", where=where(nb, status["errors"])) if status["errors"] else ""))
        if status["untouched_answers"]:
            warnings.append(say("submit.untouched", name=name, n=len(status["untouched_answers"]),
                                where=where(nb, status["untouched_answers"])))
    manifest = {
        "student_id": student_id,
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "public_checks": score,
        "notebooks": notebooks,
        "files": {name: sha256(data) for name, data in contents.items()},
    }
    contents[MANIFEST] = (json.dumps(manifest, indent=2, ensure_ascii=False) + "\n").encode("utf-8")
    out = root / "build" / f"hw2-{student_id}.zip"
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, data in contents.items():
            zf.writestr(name, data)
    log(say("submit.wrote", path=out))
    for name, data in contents.items():
        log(say("submit.file", name=name, kib=len(data) / 1024))
    for w in warnings:
        log(say("submit.warning", text=w))
    if warnings:
        log(t("submit.anyway"))
    return out


def _ask_id() -> str:
    value = os.environ.get("STUDENT_ID", "").strip()
    if value:
        return value
    if not sys.stdin.isatty():
        raise ValueError(t("submit.no_id"))
    return input(t("submit.ask_id")).strip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=t("submit.description"))
    parser.add_argument("--id", help=t("submit.help_id"))
    parser.add_argument("--limit", type=float, default=NOTEBOOK_LIMIT, help=t("submit.help_limit"))
    args = parser.parse_args(argv)
    try:
        pack(Path.cwd(), args.id or _ask_id(), args.limit)
    except ValueError as exc:
        print(say("submit.error", error=exc), file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
