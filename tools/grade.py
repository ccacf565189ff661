"""Grade what students hand in: the checks of every handout function, the notebooks, the written answers.

Usage::

    python tools/grade.py SUBMISSION            # make grade SUBMISSION=...  (a zip, a folder or one .py)
    python tools/grade.py --all DIR             # make grade-all DIR=...

A submission is the zip written by the student edition's ``make submit``, an
unpacked folder of the same layout, or one ``.py`` defining the six rotation
functions (a course-template ``Function.py``); it is read by
:mod:`submissions` (refused with a message when unsafe).  Graded is what is
there: the six rotation functions always, the six ``Coord*`` functions when
``lib/segments.py`` is submitted (or the one ``.py`` defines them).  The checks
are the catalogue's (``tools/check_cases.py``): the public part students ran
with ``make check`` and the hidden part, with the points of its table; checks
of 0 points are reported as notes, never scored.  Each check is judged and a
failure diagnosed by :mod:`lib.catalogue`, the same code as the students'
self-check, so a failure's tag and sentence are the ones students know, and no
expected answer is ever shown.

The submission's functions run in a separate process (``grade_worker.py``) in a
fresh temporary folder beside the student edition's ``lib`` (stubs only), with a
time limit per call; its output is discarded and its results come back as plain
arrays judged here, so a crash, a hang, printed noise or a patched numpy cannot
pass a check or stop the grader.  Notebooks, when present, are executed in a
second fresh folder (the student's own ``lib`` and the data; the hidden checks
exist only in the grader's memory) in a fresh kernel each, within a time limit,
and every ✏️ answer cell is collected.

Per submission: one line per check, points per exercise, the notebooks, the
flags, then ``score: X/Y`` (last line); ``<out>/<name>.json`` and the student's
feedback ``<out>/feedback/<name>.md``.  ``--all`` also writes ``summary.csv``,
``answers.html`` (every answer to each ✏️ cell side by side) and ``similar.csv``
(near-identical code across the class, to look at).
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import check_cases
from lib import catalogue
from lib.catalogue import FUNCTIONS, Check, ResultOf
from lib.submission import NOTEBOOKS, run_notebook, sha256
from make_student import write_student_lib
from submissions import Submission, SubmissionError, name_of, open_submission, rotation_imports

ROOT = Path(__file__).resolve().parents[1]
WORKER = Path(__file__).resolve().parent / "grade_worker.py"
OUT = ROOT / "build" / "grades"
CALL_LIMIT = 5.0  # seconds per call; RotFormula calls get twice that
IMPORT_LIMIT = 30.0
NOTEBOOK_LIMIT = 120.0  # seconds per notebook
ROTATION_FUNCTIONS = tuple(f for f, m in FUNCTIONS.items() if m == "lib.rotations")
SEGMENT_FUNCTIONS = tuple(f for f, m in FUNCTIONS.items() if m == "lib.segments")


# --------------------------------------------------------------------------- the worker


class Zygote:
    """The process that forks the workers (``grade_worker.py --zygote``), shared by a whole grading run."""

    def __init__(self):
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}  # no thread pools to fork
        self.proc = subprocess.Popen([sys.executable, "-I", str(WORKER), "--zygote"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env=env, start_new_session=True)
        self.lock = threading.Lock()

    def spawn(self, workdir: Path, mode: str, submission: Path | None) -> int:
        with self.lock:
            self.proc.stdin.write(json.dumps({"workdir": str(workdir), "mode": mode,
                                              "submission": str(submission) if submission else None}) + "\n")
            self.proc.stdin.flush()
            return json.loads(self.proc.stdout.readline())["pid"]

    def close(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Worker:
    """The submission's process, forked by the zygote: one request at a time, each with a time limit."""

    def __init__(self, zygote: Zygote, workdir: Path, mode: str, submission: Path | None = None):
        for fifo in ("requests", "replies"):
            path = workdir / fifo
            if path.exists():
                path.unlink()
            os.mkfifo(path)
        # read-write ends never block on open and survive the worker's death; liveness is checked by pid
        self.requests = os.open(workdir / "requests", os.O_RDWR)
        self.replies = os.open(workdir / "replies", os.O_RDWR)
        self.buffer = b""
        self.pid = zygote.spawn(workdir, mode, submission)
        self.ready = self._reply(IMPORT_LIMIT)

    def alive(self) -> bool:
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return False
        return True

    def _reply(self, limit: float) -> dict:
        deadline = time.monotonic() + limit
        while b"\n" not in self.buffer:
            if time.monotonic() > deadline:
                self.stop()
                return {"ok": False, "error": f"timed out after {limit:g} s", "timeout": True}
            ready, _, _ = select.select([self.replies], [], [], 0.05)
            if ready:
                self.buffer += os.read(self.replies, 1 << 20)
            elif not self.alive():
                return {"ok": False, "error": "the submission's process died", "dead": True}
        line, self.buffer = self.buffer.split(b"\n", 1)
        try:
            return json.loads(line)
        except (json.JSONDecodeError, UnicodeDecodeError):
            return {"ok": False, "error": "unreadable reply from the submission's process"}

    def call(self, request: dict, limit: float) -> dict:
        if not self.alive():
            return {"ok": False, "error": "the submission's process died", "dead": True}
        os.write(self.requests, (json.dumps(request) + "\n").encode())
        return self._reply(limit)

    def stop(self):
        if self.alive():
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.pid, signal.SIGKILL)
        for fd in (self.requests, self.replies):
            with contextlib.suppress(OSError):
                os.close(fd)
        self.requests = self.replies = -1


# --------------------------------------------------------------------------- checks and reports


@functools.lru_cache(maxsize=1)
def _all_checks() -> tuple:
    return tuple(check_cases.build(hidden=True))


def build_checks(functions=ROTATION_FUNCTIONS, advisory: bool = False) -> list[Check]:
    """The checks (public + hidden calls) of ``functions``: scored ones, and with ``advisory`` the 0-point ones."""
    return [c for c in _all_checks() if c.function in functions and (advisory or c.points > 0)]


@dataclass
class Result:
    """One check's result in a report (``case`` is what it checks)."""

    id: str
    function: str
    exercise: str
    case: str
    points: int
    passed: bool
    why: str
    tag: str | None = None
    hint: str | None = None
    seconds: float = 0.0

    @property
    def earned(self) -> int:
        return self.points if self.passed else 0


@dataclass
class Report:
    submission: str
    name: str = ""
    kind: str = ""
    score: int = 0
    total: int = 0
    checks: list = field(default_factory=list)  # the scored checks
    notes: list = field(default_factory=list)  # the 0-point checks
    exercises: dict = field(default_factory=dict)  # exercise -> [earned, total]
    notebooks: dict = field(default_factory=dict)  # stem -> status of the grader's own run
    answers: list = field(default_factory=list)  # every ✏️ cell of the notebooks
    flags: list = field(default_factory=list)
    error: str | None = None  # the submission was refused or could not be graded
    sources: dict = field(default_factory=dict)  # submitted module -> its text (for the similarity list)


def _encode(value, workdir: Path, results: list, counter: list):
    if isinstance(value, ResultOf):
        return {"npy": results[value.call]["npy"][0]}
    if isinstance(value, np.ndarray):
        counter[0] += 1
        name = f"input_{counter[0]}.npy"
        np.save(workdir / name, value, allow_pickle=False)
        return {"npy": name}
    if isinstance(value, dict):
        return {"mapping": {k: _encode(v, workdir, results, counter) for k, v in value.items()}}
    return value


def _received(reply: dict, output: str, workdir: Path):
    """The normalised result the worker sent, in the form :func:`lib.catalogue.judge` takes."""
    arrays = [np.load(workdir / name, allow_pickle=False) for name in reply["npy"]]
    if output == "formula":
        return {"symbols": reply["meta"]["symbols"], "shape": reply["meta"]["shape"], "values": arrays[0]}
    return tuple(arrays) if output == "frames" else arrays[0]


def _limit(check: Check, call_limit: float | None) -> float:
    return call_limit or (2 * CALL_LIMIT if check.function == "RotFormula" else CALL_LIMIT)


def _prepare(sub: Submission, workdir: Path) -> tuple[str, Path | None]:
    """The worker's folder: the student edition's lib, the student's modules over it; the worker's mode."""
    write_student_lib(workdir / "lib")  # imports of lib find stubs, never the solution
    if "file" in sub.modules:
        shutil.copyfile(sub.modules["file"], workdir / "submission.py")
        return "file", workdir / "submission.py"
    for name, path in sub.modules.items():
        shutil.copyfile(path, workdir / name)
    return "lib", None


def graded(checks: list[Check], segments: bool) -> list[Check]:
    """The checks of what is there: the rotation functions always, the ``Coord*`` ones when ``segments``."""
    return [c for c in checks if c.function in ROTATION_FUNCTIONS or (segments and c.function in SEGMENT_FUNCTIONS)]


def run_checks(checks: list[Check], zygote: Zygote, workdir: Path, mode: str, file: Path | None,
               call_limit: float | None, segments: bool = False) -> list[Result]:
    """The results of :func:`graded` ``checks`` on the submission in ``workdir``.

    The ``Coord*`` checks also run when ``segments`` is False but the submission
    (one ``.py``) turns out to define one of those functions.
    """
    worker = Worker(zygote, workdir, mode, file)
    defined, modules = worker.ready.get("defined", []), worker.ready.get("modules", {})
    checks = graded(checks, segments or any(f in defined for f in SEGMENT_FUNCTIONS))
    counter, results = [0], []
    for check in checks:
        start = time.perf_counter()
        module_error = modules.get("submission" if mode == "file" else FUNCTIONS[check.function])
        received, verdicts = [], []
        failure = None if worker.ready.get("ok") else worker.ready.get("error")
        failure = failure or module_error
        for call in check.calls if failure is None else []:
            request = {"call": check.function, "output": call.output,
                       "args": [_encode(a, workdir, received, counter) for a in call.args],
                       "kwargs": {k: _encode(v, workdir, received, counter) for k, v in call.kwargs.items()},
                       "data": {"points": _encode(call.data["points"], workdir, received, counter)}
                       if call.output == "formula" else {}}
            reply = worker.call(request, _limit(check, call_limit))
            if reply.get("timeout") or reply.get("dead"):
                worker.stop()
                worker = Worker(zygote, workdir, mode, file)  # a fresh process for the remaining checks
            if not reply["ok"]:
                verdicts.append((call, catalogue.error_verdict(call, reply.get("kind", ""), reply["error"])))
                break
            received.append(reply)
            if call.judge is not None:
                try:
                    verdicts.append((call, catalogue.judge(call, _received(reply, call.output, workdir))))
                except Exception as exc:  # noqa: BLE001 - a malformed result is a failed check
                    verdicts.append((call, catalogue.Verdict(False, None, f"unusable result ({type(exc).__name__}: {exc})")))
                if not verdicts[-1][1].passed:
                    break
        if failure is not None:
            o = catalogue.Outcome(check.id, check.function, check.exercise, check.points, check.what, False, failure)
        else:
            o = catalogue.outcome(check, verdicts)
        results.append(Result(o.id, o.function, o.exercise, o.what, o.points, o.passed, o.why, o.tag, o.hint,
                              round(time.perf_counter() - start, 3)))
    worker.stop()
    return results


def _answers(nb, stem: str) -> list[dict]:
    """Every ✏️ cell of an executed notebook: its id tag, its source, its outputs as text and images."""
    from lib.submission import answer_cells, untouched

    blank = set(untouched(nb))
    found = []
    for number, k in enumerate(answer_cells(nb), start=1):
        cell = nb.cells[k]
        ids = [t for t in cell.metadata.get("tags", []) if t.startswith("ex-")]
        outputs = []
        for out in cell.get("outputs", []) if cell.cell_type == "code" else []:
            data = out.get("data", {})
            if out.get("output_type") == "stream":
                outputs.append({"type": "text", "text": out.get("text", "")})
            elif out.get("output_type") == "error":
                outputs.append({"type": "error", "text": f"{out.get('ename')}: {out.get('evalue')}"})
            elif "image/png" in data:
                outputs.append({"type": "image", "png": data["image/png"]})
            elif "text/plain" in data:
                outputs.append({"type": "text", "text": data["text/plain"]})
        found.append({"id": ids[0] if ids else f"ex-{stem[:2]}-{number}", "notebook": stem, "cell": k,
                      "cell_type": cell.cell_type, "source": cell.source, "outputs": outputs, "blank": k in blank})
    return found


def run_notebooks(sub: Submission, workdir: Path, limit: float) -> tuple[dict, list]:
    """Execute the submitted notebooks in ``workdir`` (holding the student's lib): statuses, and the ✏️ answers."""
    shutil.copytree(ROOT / "data", workdir / "data", dirs_exist_ok=True)
    (workdir / "notebooks").mkdir(exist_ok=True)
    (workdir / "home").mkdir(exist_ok=True)
    env = {"PATH": os.environ.get("PATH", ""), "HOME": str(workdir / "home"), "LANG": "C.UTF-8"}
    statuses, answers = {}, []
    for stem, path in sub.notebooks.items():
        local = workdir / "notebooks" / path.name
        shutil.copyfile(path, local)
        try:
            nb, status = run_notebook(local, workdir, limit, env=env)
        except Exception as exc:  # noqa: BLE001 - an unreadable notebook is reported, never fatal
            statuses[stem] = {"ran": False, "errors": [], "timed_out": False, "failure": f"{type(exc).__name__}: {exc}"}
            continue
        statuses[stem] = status
        answers += _answers(nb, stem)
    return statuses, answers


def _flags(sub: Submission, report: Report) -> list[str]:
    flags = [f"imports a rotation library ({f})" for f in rotation_imports(sub)]
    if sub.kind != "file":
        missing = [n for n in NOTEBOOKS if n not in sub.notebooks]
        if missing:
            flags.append(f"notebooks missing: {', '.join(missing)}")
        for stem, status in report.notebooks.items():
            if not status.get("ran"):
                why = "stopped at the time limit" if status.get("timed_out") else status.get("failure") or \
                    f"raised in cell(s) {', '.join(map(str, status.get('errors', [])))}"
                flags.append(f"{stem} did not run top to bottom ({why})")
        if sub.manifest is None:
            flags.append("no manifest.json: not packed by make submit")
        else:
            changed = [name for name, digest in sub.manifest.get("files", {}).items()
                       if (sub.folder / name).is_file() and sha256((sub.folder / name).read_bytes()) != digest]
            if changed:
                flags.append(f"changed after make submit: {', '.join(changed)}")
    if sub.ignored:
        flags.append(f"not graded (not part of the layout): {', '.join(sub.ignored[:5])}"
                     + (" …" if len(sub.ignored) > 5 else ""))
    return flags


def grade(submission: Path, checks: list[Check] | None = None, call_limit: float | None = None,
          notebooks: bool = True, notebook_limit: float = NOTEBOOK_LIMIT, zygote: Zygote | None = None) -> Report:
    """Grade one submission (a zip, a folder or one .py); returns the report (nothing printed).

    ``checks``: default every check of the catalogue (scored and 0-point); those of a
    function not submitted are left out.  ``call_limit`` (seconds) replaces every
    check's own time limit per call.  ``zygote``: the workers' zygote of a grading run
    (default: one for this submission).  Raises :class:`submissions.SubmissionError`
    for a submission refused.
    """
    if zygote is None:
        with Zygote() as own:
            return grade(submission, checks, call_limit, notebooks, notebook_limit, own)
    checks = list(checks) if checks is not None else build_checks(FUNCTIONS, advisory=True)
    sub = open_submission(submission)
    report = Report(submission=str(submission), name=sub.name, kind=sub.kind)
    report.sources = {("lib/rotations.py" if key == "file" else key): path.read_text(encoding="utf-8", errors="replace")
                      for key, path in sub.modules.items()}
    try:
        with tempfile.TemporaryDirectory(prefix="grade-") as tmp:
            workdir = Path(tmp) / "functions"
            workdir.mkdir()
            mode, file = _prepare(sub, workdir)
            results = run_checks(checks, zygote, workdir, mode, file, call_limit, "lib/segments.py" in sub.modules)
            if notebooks and sub.notebooks:  # in a folder of their own: the student's lib and the data, nothing else
                nbdir = Path(tmp) / "notebooks-run"
                shutil.copytree(workdir / "lib", nbdir / "lib", ignore=shutil.ignore_patterns("__pycache__"))
                report.notebooks, report.answers = run_notebooks(sub, nbdir, notebook_limit)
        report.checks = [r for r in results if r.points > 0]
        report.notes = [r for r in results if r.points == 0]
        _totals(report)
        report.flags = _flags(sub, report)
    finally:
        sub.close()
    return report


def refused(submission: Path, error: str, checks: list[Check]) -> Report:
    """The report of a submission that could not be graded: every scored check failed with the reason."""
    scored = [c for c in graded(checks, segments=False) if c.points > 0]
    report = Report(submission=str(submission), name=name_of(Path(submission)), error=error)
    report.checks = [Result(c.id, c.function, c.exercise, c.what, c.points, False, error) for c in scored]
    _totals(report)
    report.flags = [f"refused: {error}"]
    return report


def _totals(report: Report) -> None:
    """The score, the total and the points per exercise of ``report.checks``."""
    report.score = sum(r.earned for r in report.checks)
    report.total = sum(r.points for r in report.checks)
    report.exercises = {}
    for r in report.checks:
        earned, total = report.exercises.get(r.exercise, [0, 0])
        report.exercises[r.exercise] = [earned + r.earned, total + r.points]


def write_report(report: Report, name: str, out: Path = OUT) -> Path:
    """The JSON report ``<out>/<name>.json``."""
    import grade_reports

    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.json"
    path.write_text(grade_reports.report_json(report), encoding="utf-8")
    return path


def report_lines(report: Report) -> list[str]:
    """The report as printed: a line per check (and its diagnosis), points per exercise, flags; ``score`` last."""
    lines = []
    for r in report.checks + report.notes:
        verdict = ("PASS" if r.passed else "FAIL") if r.points else ("pass" if r.passed else "fail")
        lines.append(f"{verdict}  {r.function:14s} {r.case:58s} {r.why}" + ("" if r.points else "  (0 points)"))
        if not r.passed and r.hint:
            lines.append(f"      → {r.hint}")
    for exercise, (earned, total) in report.exercises.items():
        lines.append(f"{exercise}: {earned}/{total}")
    for stem, status in report.notebooks.items():
        lines.append(f"notebook {stem}: {'ran top to bottom' if status.get('ran') else 'did not run cleanly'}")
    lines += [f"flag: {f}" for f in report.flags]
    return lines


def main() -> None:
    import grade_reports

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("submission", nargs="?", type=Path, help="a make-submit zip, a folder, or one .py file")
    parser.add_argument("--all", type=Path, metavar="DIR", help="grade every submission in DIR in parallel")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the reports (default build/grades)")
    parser.add_argument("--no-notebooks", action="store_true", help="grade the functions only")
    parser.add_argument("--notebook-limit", type=float, default=NOTEBOOK_LIMIT, help="seconds per notebook")
    args = parser.parse_args()
    if args.all is None and args.submission is None:
        parser.error("give a submission (zip, folder or .py), or --all DIR")
    checks = build_checks(FUNCTIONS, advisory=True)
    options = {"notebooks": not args.no_notebooks, "notebook_limit": args.notebook_limit}
    if args.all is None:
        try:
            report = grade(args.submission, checks, **options)  # its own zygote
        except SubmissionError as exc:
            print(f"refused: {exc}")
            raise SystemExit(2)
        name = report.name or args.submission.stem
        print("\n".join(report_lines(report)))
        print(f"report: {write_report(report, name, args.out)}")
        print(f"feedback: {grade_reports.write_feedback(report, name, args.out)}")
        print(f"score: {report.score}/{report.total}")
        return
    found = grade_reports.submissions_in(args.all)
    if not found:
        parser.error(f"{args.all}: no submissions found (zips, folders or .py files)")

    zygote = Zygote()

    def one(path):
        try:
            return grade(path, checks, zygote=zygote, **options)
        except SubmissionError as exc:
            return refused(path, str(exc), checks)
        except Exception as exc:  # noqa: BLE001 - one broken submission never stops the others
            return refused(path, f"the grader failed on it ({type(exc).__name__}: {exc})", checks)

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        reports = list(pool.map(one, found.values()))
    zygote.close()
    named = grade_reports.unique_names([(key, r) for key, r in zip(found, reports)])
    for name, report in named.items():
        write_report(report, name, args.out)
        grade_reports.write_feedback(report, name, args.out)
        print(f"{name}: score {report.score}/{report.total}" + (f"  ({len(report.flags)} flag(s))" if report.flags else ""))
    print(f"summary: {grade_reports.write_summary(named, args.out)}")
    similar = grade_reports.write_similar(named, args.out)
    print(f"similar code (to look at, not a verdict): {similar}")
    if any(r.answers for r in named.values()):
        print(f"answers: {grade_reports.write_answers(named, args.out)}")


if __name__ == "__main__":
    main()
