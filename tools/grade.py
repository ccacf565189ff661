"""Grade what students hand in: the checks of every handout function, the notebooks, the written answers.

Usage::

    python tools/grade.py SUBMISSION            # make grade SUBMISSION=...  (a zip, a folder or one .py)
    python tools/grade.py --all DIR             # make grade-all DIR=...

A submission is the zip written by the student edition's ``make submit``, an
unpacked folder of the same layout, or one ``.py`` defining the functions (a
course-template ``Function.py``); it is read by :mod:`submissions` (refused
with a message when unsafe) and named by its file, never by what its manifest
says.  Every submission is graded on every check, out of one total for the
whole class (``course.toml``'s total): a function that was not submitted (no
``lib/segments.py``, or a ``.py`` without the ``Coord*`` functions) fails its
checks, saying so.  The checks are the catalogue's (``tools/check_cases.py``):
the public part students ran with ``make check`` and the hidden part, with the
points of its table; checks of 0 points are reported as notes, never scored.
Each check is judged and a failure diagnosed by :mod:`lib.given.catalogue`, the same
code as the students' self-check, so a failure's tag and sentence are the ones
students know, and no expected answer is ever shown.

All of a submission's code runs in bubblewrap sandboxes (:mod:`sandbox`): its
functions in one (``grade_worker.py``, restarted after a call that times out or
dies), its notebooks with their kernel in another (``sandbox_notebook.py``: in turn in one kernel, each as if in
a fresh one, as ``make submit`` runs them).  They see the student edition's ``lib`` (stubs) with
the student's modules, the inputs and the data, read-only, and nothing of the
workbook, the hidden checks' answers or another student; they have no network,
rlimits, a CPU share of their own, and a time limit per call, per notebook and
for the whole submission, each counted in the box's own time (:mod:`boxtime`).  Notebooks whose every input
is byte for byte a run already made (a regrade) are read back from its kept run (:mod:`notebook_cache`).
Only data comes back (JSON lines on a pipe, arrays as ``.npy`` bytes read
without pickle, size-capped), judged here; every text a submission controls is
cleaned (:mod:`untrusted`) before it is printed or stored.  Reports are written
only after every process of the submission has ended.  Without bubblewrap the
grader stops and says how to install it; ``--unsandboxed`` runs anyway, warns,
and flags every report.

Per submission: one line per check, points per exercise, the notebooks, the
flags, then ``score: X/Y`` (last line); ``<out>/<name>.json`` and the student's
feedback ``<out>/feedback/<name>.md``.  ``--all`` also writes ``summary.csv``,
``answers.html`` (every answer to each ✏️ cell side by side) and ``similar.csv``
(near-identical code across the class, to look at).
"""

from __future__ import annotations

import argparse
import base64
import builtins
import binascii
import functools
import io
import json
import os
import re
import select
import shutil
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
import numpy as np

import boxtime
import check_cases
import notebook_cache
import sandbox
from lib.given import catalogue
from lib.given import course as lib_course
from lib.given.catalogue import FUNCTIONS, Check, ResultOf
from lib.given.submission import NOTEBOOKS, sha256
from make_student import write_student_lib
from submissions import (ROTATION_LIBRARIES, Submission, SubmissionError, name_of, open_submission, rotation_imports,
                         source_text)
from untrusted import clean

ROOT = Path(__file__).resolve().parents[1]
WORKER = Path(__file__).resolve().parent / "grade_worker.py"
NOTEBOOK_RUNNER = Path(__file__).resolve().parent / "sandbox_notebook.py"
BOXTIME = Path(boxtime.__file__).resolve()  # the notebook's runner measures its box's time with it
OUT = ROOT / "build" / "grades"
LIMITS = lib_course.current().limits  # course.toml's [limits]: the same for make submit and the grader
CALL_LIMIT = LIMITS.call_seconds  # seconds per call; RotFormula calls get twice that
IMPORT_LIMIT = LIMITS.import_seconds  # importing the student's modules, once per submission
TIMEOUTS = LIMITS.timeouts_per_submission  # calls that time out before the rest of a submission is skipped
NOTEBOOK_LIMIT = LIMITS.notebook_seconds  # seconds per notebook
NOTEBOOK_STARTUP = 30.0  # seconds for a notebook's sandbox to start its kernel, beyond its limit
SUBMISSION_LIMIT = LIMITS.submission_seconds  # seconds for everything of one submission


def notebook_limits(n: int) -> sandbox.Limits:
    """The rlimits of a box whose kernel runs ``n`` notebooks (its CPU: ``n`` notebooks' limits, and a margin)."""
    return sandbox.Limits(memory=6 * 2**30, cpu=n * int(NOTEBOOK_LIMIT) + 120)


NOTEBOOK_REPLY = 48 * 2**20  # bytes of an executed notebook
ANSWER_LIMIT, IMAGE_LIMIT = 20_000, 4 * 2**20  # characters of a ✏️ answer's text; of one figure (base64)
ANSWER_CELLS = 100  # ✏️ cells read per notebook (the edition has a few dozen in all)
UNSANDBOXED = "graded UNSANDBOXED (--unsandboxed): the student's code ran with the grader's rights"
ROTATION_FUNCTIONS = tuple(f for f, m in FUNCTIONS.items() if m == "lib.rotations")


# --------------------------------------------------------------------------- the worker


class Budget:
    """A submission's whole time (``submission_seconds``): the box time its sandboxes used (:mod:`boxtime`: never
    the time they waited for a CPU that a neighbour held) and the wall time the grader spent on it outside them;
    whatever the meters say, it ends after :data:`boxtime.WALL_FACTOR` times the limit of wall time."""

    def __init__(self, limit: float):
        self.limit, self.start = limit, time.monotonic()
        self.boxed = self.boxed_wall = 0.0  # box time used, and the wall time it took
        self.lock = threading.Lock()

    def spend(self, watch) -> None:
        """Add what a box used while ``watch`` (a :class:`boxtime.Stopwatch`) ran."""
        used, wall = watch.elapsed(), watch.wall()
        with self.lock:
            self.boxed += used
            self.boxed_wall += wall

    def left(self) -> float:
        wall = time.monotonic() - self.start
        if wall >= boxtime.WALL_FACTOR * self.limit:
            return 0.0
        return self.limit - self.boxed - max(0.0, wall - self.boxed_wall)


class Worker:
    """The submission's functions in a sandbox of their own (``grade_worker.py``): one request at a time,
    each within a time limit; a reply is data only (JSON, arrays as ``.npy`` bytes read without pickle)."""

    def __init__(self, box: sandbox.Box, mode: str, limit: float = IMPORT_LIMIT, budget: Budget | None = None):
        argv = [sandbox.python(), box.path("grader/grade_worker.py"), mode, box.path()]
        if mode == "file":
            argv.append(box.path("submission.py"))
        self.budget = budget or Budget(SUBMISSION_LIMIT)
        self.proc = box.popen(argv)
        self.reader = sandbox.Reader(self.proc)
        self.sent = 0  # requests answered (or lost) by this process: the index a later {"result": k} names
        self.lost = False  # timed out, died or misbehaved: replaced before the next check
        self.loaded: list = []  # modules the student's code had loaded (asked before the worker stops)
        self.arrays: set = set()  # the inputs this worker holds (later calls name them: {"ref": key})
        self.ready = self._reply(limit)
        if not self.lost:
            self.loaded = self._names(self.ready.get("loaded"))

    @staticmethod
    def _names(value) -> list:
        """The rotation libraries among the module names the worker sent (no other name is kept: after the
        hidden calls, free text from the submission could carry their inputs out)."""
        if not isinstance(value, list):
            return []
        return sorted({lib for v in value[:5000] if isinstance(v, str) for lib in ROTATION_LIBRARIES
                       if v == lib or v.startswith(lib + ".")})

    def modules_loaded(self) -> list:
        """The modules loaded in the worker after its checks (``{"loaded": true}``), as it says."""
        if self.lost or self.proc.poll() is not None:
            return self.loaded
        reply = self.call({"loaded": True}, 5.0)
        return sorted(set(self.loaded) | set(self._names(reply.get("loaded"))))

    def _reply(self, limit: float, nominal: float | None = None, watch=None) -> dict:
        watch = watch or sandbox.stopwatch(self.proc)
        try:
            line, why = self.reader.line(limit, watch)
        finally:
            self.budget.spend(watch)
        if why is not None:
            self.lost = True
            self.stop()
            return {"ok": False, "grader": True,
                    "error": {"timeout": f"timed out after {nominal or limit:.3g} s",
                              "closed": "the submission's process died",
                              "too long": "a reply larger than the limit"}[why]}
        try:
            reply = json.loads(line)
        except (json.JSONDecodeError, UnicodeDecodeError):
            reply = None
        if not isinstance(reply, dict) or not isinstance(reply.get("ok"), bool):
            return {"ok": False, "grader": True, "error": "unreadable reply from the submission's process"}
        reply.pop("grader", None)  # only the grader's own words are marked so
        return reply

    def call(self, request: dict, limit: float) -> dict:
        if self.lost or self.proc.poll() is not None:
            self.lost = True
            return {"ok": False, "grader": True, "error": "the submission's process died"}
        data = (json.dumps(request) + "\n").encode()
        fd = self.proc.stdin.fileno()
        os.set_blocking(fd, False)
        watch = sandbox.stopwatch(self.proc)  # the call's limit is the box's own time: writing it, and its reply
        try:
            while data:  # never blocks: a process that stops reading its input only runs out of time
                if watch.over(limit):
                    raise TimeoutError
                if select.select([], [fd], [], 0.1)[1]:
                    data = data[os.write(fd, data):]
        except (BrokenPipeError, TimeoutError, OSError):
            self.budget.spend(watch)
            self.lost = True
            self.stop()
            return {"ok": False, "grader": True, "error": "the submission's process stopped reading its requests"}
        self.sent += 1
        return self._reply(limit, limit, watch)

    def stop(self):
        # its replies are all read: ending it now saves the interpreter's own teardown (~0.2 s a submission)
        sandbox.stop(self.proc, grace=0.0)


# --------------------------------------------------------------------------- checks and reports


@functools.lru_cache(maxsize=1)
def _all_checks() -> tuple:
    return tuple(check_cases.build(hidden=True))


def build_checks(functions=ROTATION_FUNCTIONS, advisory: bool = False) -> list[Check]:
    """The checks (public + hidden calls) of ``functions``: scored ones, and with ``advisory`` the 0-point ones."""
    return [c for c in _all_checks() if c.function in functions and (advisory or c.points > 0)]


Result = catalogue.Outcome  # one record for a check's result: the self-check's and the grader's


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
    manifest_id: str | None = None  # the manifest's student id (checked against the file name or the roster)
    created: str | None = None  # the manifest's time (ISO 8601), when make submit packed it
    uid: int | None = None  # the user id its sandboxes ran as (the tests look for its processes)


class Inputs:
    """The arrays of every call, encoded once per grading run, sent to a worker only with the call that needs them.

    :meth:`request` gives a call's request with its arrays inline as
    ``{"b64": <.npy bytes, base64>}`` (each array encoded once, then reused for every
    submission).  Nothing of a call's inputs is in a sandbox before that call is
    made: a hidden call's inputs cannot be read by the submission's code earlier
    (at import, or in a public call whose message it controls).  An argument that
    is an earlier call's result is ``{"result": k}`` (the worker's k-th request).
    """

    def __init__(self):
        self.encoded: dict[int, str] = {}
        self.kept: list = []  # the arrays encoded, so that their ids stay unique
        self.lock = threading.Lock()

    def _encode(self, value, results: dict, sent: set | None):
        if isinstance(value, ResultOf):
            if value.call not in results:
                raise LookupError("the earlier call this one needs was not answered by the same process")
            return {"result": results[value.call]}
        if isinstance(value, np.ndarray):
            key = id(value)
            with self.lock:
                if key not in self.encoded:
                    buffer = io.BytesIO()
                    np.save(buffer, value, allow_pickle=False)
                    self.encoded[key] = base64.b64encode(buffer.getvalue()).decode("ascii")
                    self.kept.append(value)
            if sent is not None and key in sent:  # this worker has it already (12 sequences, one input)
                return {"ref": key}
            if sent is not None:
                sent.add(key)
            return {"b64": self.encoded[key], "key": key}
        if isinstance(value, dict):
            return {"mapping": {k: self._encode(v, results, sent) for k, v in value.items()}}
        return value

    def request(self, check: Check, call, results: dict | None = None, sent: set | None = None) -> dict:
        """The request of ``call``; ``results`` maps a call index of the check to the worker's request index;
        ``sent``: the arrays the worker already holds (sent as ``{"ref": key}``; updated)."""
        results = results or {}
        return {"call": check.function, "output": call.output,
                "args": [self._encode(a, results, sent) for a in call.args],
                "kwargs": {k: self._encode(v, results, sent) for k, v in call.kwargs.items()},
                "data": {"points": self._encode(call.data["points"], results, sent)} if call.output == "formula"
                else {}}


MAX_ARRAYS, MAX_VALUES = 4, 10_000_000  # per reply: arrays, and numbers in each


def _received(reply: dict, output: str):
    """The normalised result the worker sent, in the form :func:`lib.given.catalogue.judge` takes.

    Raises ValueError (with what was wrong) for anything but base64 ``.npy`` float
    arrays of a bounded size, read without pickle.
    """
    encoded = reply.get("arrays")
    if not isinstance(encoded, list) or not 1 <= len(encoded) <= MAX_ARRAYS or \
            not all(isinstance(a, str) for a in encoded):
        raise ValueError("the reply holds no arrays")
    arrays = []
    for text in encoded:
        try:
            array = np.load(io.BytesIO(base64.b64decode(text, validate=True)), allow_pickle=False)
        except (ValueError, OSError, binascii.Error) as exc:
            raise ValueError(f"an unreadable array ({exc})") from None
        if not isinstance(array, np.ndarray) or array.dtype != np.float64 or array.ndim > 4 or \
                array.size > MAX_VALUES:
            raise ValueError("an array that is not a float array of at most 4 dimensions")
        arrays.append(array)
    if output == "formula":
        meta = reply.get("meta")
        if not isinstance(meta, dict) or not isinstance(meta.get("symbols"), list) or \
                not isinstance(meta.get("shape"), list):
            raise ValueError("a formula reply without its symbols and shape")
        symbols = [clean(str(s), 40) for s in meta["symbols"][:20]]
        return {"symbols": symbols, "shape": [int(n) for n in meta["shape"][:4]], "values": arrays[0]}
    if output == "frames":
        if len(arrays) < 2:
            raise ValueError("a segment frame without its origin")
        return tuple(arrays[:2])
    return arrays[0]


def _limit(check: Check, call_limit: float | None) -> float:
    return call_limit or (2 * CALL_LIMIT if check.function == "RotFormula" else CALL_LIMIT)


def _prepare(sub: Submission, folder: Path) -> tuple[str, dict]:
    """The submission's read-only part of its box: the student edition's lib with the student's modules
    over it (and the one ``.py``); returns the worker's mode and the box's read-only binds."""
    lib = folder / "lib"
    write_student_lib(lib)  # imports of lib find stubs, never the solution
    ro = {"lib": lib, "course.toml": lib_course.COURSE_FILE, "grader/grade_worker.py": WORKER}
    if "file" in sub.modules:
        shutil.copyfile(sub.modules["file"], folder / "submission.py")
        return "file", ro | {"submission.py": folder / "submission.py"}
    for name, path in sub.modules.items():
        shutil.copyfile(path, folder / name)
    return "lib", ro


#: Exception class names a hidden call's failure may show: Python's own and a few of numpy's and sympy's.
#: Any other name (a class the submission made up could spell out data) is shown as "an exception".
KNOWN_EXCEPTIONS = frozenset(
    {n for n, v in vars(builtins).items() if isinstance(v, type) and issubclass(v, BaseException)}
    | {"LinAlgError", "AxisError", "SympifyError", "ShapeError", "NonSquareMatrixError", "PolynomialError"})


def _exception_name(kind, hidden: bool) -> str:
    """An exception's class name as the submission reported it: any identifier for a public call, one of
    :data:`KNOWN_EXCEPTIONS` for a hidden one (else a neutral word)."""
    kind = kind if isinstance(kind, str) else ""
    if hidden:
        return kind if kind in KNOWN_EXCEPTIONS else "an exception"
    return kind if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.]{0,60}", kind) else "an exception"


def _error_verdict(call, reply: dict) -> catalogue.Verdict:
    """The verdict of a call that raised or failed.  A hidden call's verdict never carries text the submission
    produced (it could carry the hidden inputs out): only its exception's class name, and the grader's words."""
    kind = _exception_name(reply.get("kind"), call.hidden)
    if call.hidden:
        if reply.get("kind"):
            return catalogue.error_verdict(call, kind, "(the message of a hidden check is not shown)")
        return catalogue.Verdict(False, None, clean(str(reply.get("error", "failed")), 120) if reply.get("grader")
                                 else "failed (the message of a hidden check is not shown)")
    return catalogue.error_verdict(call, clean(kind, 80) if reply.get("kind") else "",
                                   clean(str(reply.get("error", "failed"))))


@dataclass
class Checked:
    """What :func:`run_checks` found: the results, and the rotation libraries the student's code had loaded."""

    results: list
    loaded: list = field(default_factory=list)


class _State(catalogue.CheckRun):
    """One check while the grader runs it: the catalogue's :class:`~lib.given.catalogue.CheckRun`, and where each of
    its calls went (the worker's request index, for a later call that takes its result)."""

    def __init__(self, check: Check):
        super().__init__(check)
        self.sent: dict = {}  # call index -> (worker generation, the worker's request index)
        self.result: Result | None = None  # set when it failed before any call was made

    def judged(self, call, verdict: catalogue.Verdict) -> catalogue.Verdict:
        """A hidden call's failed verdict keeps only the grader's words and the tag: the size of the difference
        (a function of the hidden answer) is not shown."""
        if call.hidden and not verdict.passed:
            return catalogue.Verdict(False, None, "the result does not match (a hidden case: the difference is "
                                                  "not shown)", verdict.tag)
        return verdict


def run_checks(checks: list[Check], box: sandbox.Box, mode: str, inputs: Inputs, call_limit: float | None,
               missing: tuple = (), budget: Budget | None = None, timeouts: int = TIMEOUTS) -> Checked:
    """The results of ``checks`` on the submission in ``box``, each call in the sandboxed worker.

    Every public call of every check is made first, then every hidden call: the
    submission meets a hidden input only after the last call whose message it
    may show (:func:`_error_verdict`).  ``missing``: modules not submitted, whose
    functions' checks fail saying so; ``budget`` (:class:`Budget`): the
    submission's whole time, after which the remaining checks fail.  Every time
    limit is the box's own time (:mod:`boxtime`), not the wall clock.  A module
    that fails to import (or whose import runs out of time) fails all of its
    checks at once: it is imported once per submission, not once per check.
    A function whose call ran out of time is not called again (its other checks
    fail, saying so), and after ``timeouts`` calls ran out of time every remaining
    check fails: a submission that sleeps costs the class at most that many call limits.
    """
    worker, generation = None, 0
    loaded: set = set()
    broken: dict = {}  # module (or "*": all of them) -> why it cannot be called: set once, for every later check
    timed_out = 0
    hung: set = set()  # functions one of whose calls ran out of time: their other checks are not run
    states = [_State(check) for check in checks]

    def skip(state: _State, why: str) -> None:
        state.result = Result(state.check.id, state.check.function, state.check.exercise, state.check.points,
                              state.check.what, False, clean(why), None, round(state.seconds, 3))

    for hidden_phase in (False, True):
        for state in states:
            check = state.check
            calls = state.calls(hidden_phase)
            if state.result is not None or state.stopped or not calls:
                continue
            start = time.perf_counter()
            module = FUNCTIONS[check.function]
            key = "submission" if mode == "file" else module
            left = None if budget is None else budget.left()
            if mode == "lib" and module in missing:
                skip(state, f"not submitted: the submission holds no {module.replace('.', '/')}.py")
                continue
            if left is not None and left <= 0:
                skip(state, "not run: the submission's time limit ran out")
                continue
            if check.function in hung:
                skip(state, f"not run: an earlier call of {check.function} timed out")
                continue
            if timed_out >= timeouts:
                skip(state, f"not run: {timed_out} calls of this submission timed out "
                            f"(the limit per submission is {timeouts})")
                continue
            if key not in broken and "*" not in broken and (worker is None or worker.lost):
                if worker is not None:
                    loaded |= set(worker.loaded)
                    worker.stop()
                worker = Worker(box, mode, IMPORT_LIMIT if left is None else min(IMPORT_LIMIT, left), budget)
                generation += 1
                ready = worker.ready
                if worker.lost:  # the import itself ran out of time or died: every check fails at once
                    broken["*"] = f"import: {ready.get('error', 'failed')}"
                    timed_out += "timed out" in broken["*"]
                else:
                    modules = ready.get("modules") if isinstance(ready.get("modules"), dict) else {}
                    broken |= {name: clean(str(why)) for name, why in modules.items()
                               if why is not None and isinstance(name, str)}
                    if not ready.get("ok") and not broken:
                        broken["*"] = clean(str(ready.get("error") or "the submission did not import"))
            if key in broken or "*" in broken:
                skip(state, broken.get(key) or broken["*"])
                continue
            for k, call in calls:
                limit = _limit(check, call_limit)
                if budget is not None:
                    limit = min(limit, max(0.1, budget.left()))
                here = {j: index for j, (gen, index) in state.sent.items() if gen == generation}
                try:
                    request = inputs.request(check, call, here, worker.arrays)
                except LookupError as exc:  # the process that had the earlier result was replaced
                    state.failed(call, catalogue.Verdict(False, None, str(exc)))
                    break
                state.sent[k] = (generation, worker.sent)
                reply = worker.call(request, limit)
                if not reply["ok"]:
                    if worker.lost and "timed out" in str(reply.get("error")):
                        timed_out += 1
                        hung.add(check.function)
                    state.failed(call, _error_verdict(call, reply))
                    break
                if call.judge is not None:
                    try:
                        got = _received(reply, call.output)
                    except Exception as exc:  # noqa: BLE001 - not data of the expected kind: a failed check
                        state.failed(call, catalogue.Verdict(False, None, f"unusable result ({type(exc).__name__}: "
                                                                          f"{clean(str(exc))})"))
                        break
                    state.took(call, got)
                    if state.stopped:
                        break
            state.seconds += time.perf_counter() - start
    if worker is not None:
        loaded |= set(worker.modules_loaded())
        worker.stop()
    by_function: dict = {}  # a function's checks are diagnosed together (catalogue.diagnose_together)
    for state in states:
        if state.result is None:
            by_function.setdefault(state.check.function, []).append(state)
    diagnosed = {id(s): o for runs in by_function.values() for s, o in zip(runs, catalogue.diagnose_together(runs))}
    results = []
    for state in states:
        if state.result is not None:
            results.append(state.result)
            continue
        o = diagnosed[id(state)]
        o.why = clean(o.why)
        results.append(o)
    failing = {}
    for o in results:
        failing[o.function] = failing.get(o.function, 0) + (not o.passed)
    catalogue.note_upstream(results, failing)
    return Checked(results, sorted(loaded))


def _answers(nb, stem: str) -> list[dict]:
    """Every ✏️ cell of an executed notebook: its id tag, its source, its outputs as text and images (cleaned)."""
    from lib.given.submission import answer_cells, untouched

    blank = set(untouched(nb))
    found = []
    cells = answer_cells(nb)
    for number, k in enumerate(cells[:ANSWER_CELLS], start=1):
        cell = nb.cells[k]
        ids = [t for t in cell.metadata.get("tags", []) if re.fullmatch(r"ex-\d\d-[\w-]{1,40}", t)]
        outputs = []
        for out in cell.get("outputs", []) if cell.cell_type == "code" else []:
            data = out.get("data", {})
            if out.get("output_type") == "stream":
                outputs.append({"type": "text", "text": clean(str(out.get("text", "")), ANSWER_LIMIT, lines=True)})
            elif out.get("output_type") == "error":
                outputs.append({"type": "error", "text": clean(f"{out.get('ename')}: {out.get('evalue')}")})
            elif isinstance(data.get("image/png"), str) and len(data["image/png"]) <= IMAGE_LIMIT:
                outputs.append({"type": "image", "png": re.sub(r"[^A-Za-z0-9+/=]", "", data["image/png"])})
            elif "text/plain" in data:
                outputs.append({"type": "text", "text": clean(str(data["text/plain"]), ANSWER_LIMIT, lines=True)})
        found.append({"id": ids[0] if ids else f"ex-{stem[:2]}-{number}", "notebook": stem, "cell": k,
                      "cell_type": cell.cell_type, "source": clean(str(cell.source), ANSWER_LIMIT, lines=True),
                      "outputs": outputs, "blank": k in blank})
    if len(cells) > ANSWER_CELLS:
        found.append({"id": f"ex-{stem[:2]}-cut", "notebook": stem, "cell": -1, "cell_type": "markdown",
                      "source": f"(cut: this notebook has {len(cells)} ✏️ cells; the first {ANSWER_CELLS} are shown)",
                      "outputs": [], "blank": False})
    return found


def run_notebooks_boxed(box: sandbox.Box, names: list[str], limit: float, budget: Budget | None = None) -> list:
    """Run the notebooks ``names`` and their kernel in ``box`` (``sandbox_notebook.py``): ``(notebook or None,
    status)`` of each, in order.

    ``limit`` is seconds of the box's own time per notebook: the runner stops the kernel there itself (keeping
    the cells run so far; the next notebook gets a new kernel), and this process ends the box after
    ``NOTEBOOK_STARTUP`` more, or when the submission's ``budget`` runs out; what was not run then says so."""
    proc = box.popen([sandbox.python(), box.path("grader/sandbox_notebook.py"), box.path(), str(limit),
                      *[box.path(f"in/{name}") for name in names]])
    reader, results = sandbox.Reader(proc, NOTEBOOK_REPLY), []
    try:
        for _ in names:
            left = limit if budget is None else min(limit, budget.left())
            if left <= 1:
                break
            watch = sandbox.stopwatch(proc)
            line, why = reader.line(left + NOTEBOOK_STARTUP, watch)
            if budget is not None:
                budget.spend(watch)
            if why is not None:
                failure = {"timeout": None, "closed": "the notebook's sandbox ended without a result",
                           "too long": f"its executed notebook is larger than {NOTEBOOK_REPLY // 2**20} MiB"}[why]
                results.append((None, {"ran": False, "errors": [], "timed_out": why == "timeout",
                                       **({"failure": failure} if failure else {})}))
                break  # the box is ended: what it had not run yet is not run
            results.append(_notebook_reply(line))
    finally:
        sandbox.stop(proc, grace=10.0)  # the runner, its kernel, anything they started: gone before it is read
    out_of_time = budget is not None and budget.left() <= 1
    why = "not run: the submission's time limit ran out" if out_of_time else \
        "not run: the notebook before it ended the sandbox (its limit or the sandbox's failure)"
    return results + [(None, {"ran": False, "errors": [], "timed_out": out_of_time, "failure": why})
                      for _ in names[len(results):]]


def _notebook_reply(line: bytes) -> tuple:
    """``(notebook, status)`` from one line of ``sandbox_notebook.py`` (the submission's: anything may be in it)."""
    try:
        reply = json.loads(line)
        nb = nbformat.reads(reply["notebook"], as_version=4)
        status = reply["status"]
        status = {"ran": status["ran"] is True, "errors": [int(k) for k in status["errors"]][:200],
                  "timed_out": status["timed_out"] is True,
                  **({"failure": clean(str(status["failure"]))} if status.get("failure") else {})}
    except Exception as exc:  # noqa: BLE001 - whatever came back is the submission's, and may be anything
        return None, {"ran": False, "errors": [], "timed_out": False,
                      "failure": f"an unreadable result from its sandbox ({type(exc).__name__})"}
    return nb, status


def run_notebooks(sub: Submission, lib: Path, limit: float, slot: int = 0, sandboxed: bool = True,
                  budget: Budget | None = None) -> tuple[dict, list]:
    """Execute the submitted notebooks in one sandbox (the student's lib and the data, read-only), in turn in one
    kernel (:func:`run_notebooks_boxed`): statuses, and the ✏️ answers."""
    statuses, answers = {}, []
    stems = list(sub.notebooks)
    reads = {"lib": lib, "data": ROOT / "data", "course.toml": lib_course.COURSE_FILE,
             "grader/sandbox_notebook.py": NOTEBOOK_RUNNER, "grader/boxtime.py": BOXTIME}
    left = limit if budget is None else min(limit, budget.left())
    if left <= 1:
        return {stem: {"ran": False, "errors": [], "timed_out": True,
                       "failure": "not run: the submission's time limit ran out"} for stem in stems}, []
    limits = notebook_limits(len(stems))
    # the same notebooks with the same files and limits: their kept runs (tools/notebook_cache.py), a regrade's;
    # a notebook's key covers the notebooks run before it in its kernel
    keys = notebook_cache.graded_keys(notebook_cache.graded_inputs(reads, f"{limits} {sandboxed}"),
                                      [sub.notebooks[stem] for stem in stems], left) \
        if notebook_cache.folder() is not None else [None] * len(stems)
    kept = [notebook_cache.graded(key) if key else None for key in keys]
    if all(k is not None for k in kept):
        results = kept
    else:
        box = sandbox.Box(ro={**reads, **{f"in/{stem}.ipynb": sub.notebooks[stem] for stem in stems}},
                          limits=limits, slot=slot, sandboxed=sandboxed)
        try:
            results = run_notebooks_boxed(box, [f"{stem}.ipynb" for stem in stems], left, budget)
        finally:
            box.close()
        for key, (nb, status) in zip(keys, results):
            if key and nb is not None:
                notebook_cache.keep_graded(key, nb, status)
    for stem, (nb, status) in zip(stems, results):
        statuses[stem] = status
        if nb is not None:
            answers += _answers(nb, stem)
    return statuses, answers


def _flags(sub: Submission, report: Report, loaded: list = (), identity: str | None = None) -> list[str]:
    found, notes = rotation_imports(sub)
    flags = [f"imports a rotation library ({where}: {lib})" for where, lib in found] + notes
    named = {lib for _, lib in found}
    flags += [f"loaded a rotation library while graded ({m})" for m in loaded if m not in named]
    if sub.kind != "file":
        missing = [n for n in NOTEBOOKS if n not in sub.notebooks]
        if missing:
            flags.append(f"notebooks missing: {', '.join(missing)}")
        for stem, status in report.notebooks.items():
            if not status.get("ran"):
                cells = ", ".join(str(k + 1) for k in status.get("errors", []))  # as JupyterLab numbers them
                why = "stopped at the time limit" if status.get("timed_out") else status.get("failure") or \
                    f"raised in cell(s) {cells}, numbered from 1"
                flags.append(f"{stem} did not run top to bottom ({why})")
        if sub.manifest is None:
            flags.append("no manifest.json: not packed by make submit")
        else:
            changed = [name for name, digest in (sub.manifest.get("files") or {}).items()
                       if name in sub.packed and sha256(sub.packed[name].read_bytes()) != digest]
            if changed:
                flags.append(f"changed after make submit: {', '.join(changed)}")
            student_id = sub.manifest.get("student_id")
            expected = name_of(sub.source) if identity is None else identity
            if expected and student_id != expected:
                flags.append(f"the manifest's student id is {student_id!r}, the file is named {expected}")
    if sub.ignored:
        flags.append(f"not graded (not part of the layout): {', '.join(sub.ignored[:5])}"
                     + (" …" if len(sub.ignored) > 5 else ""))
    if not sub.sandboxed:
        flags.insert(0, UNSANDBOXED)
    return [clean(f) for f in flags]


def grade(submission: Path, checks: list[Check] | None = None, call_limit: float | None = None,
          notebooks: bool = True, notebook_limit: float = NOTEBOOK_LIMIT, inputs: Inputs | None = None,
          sandboxed: bool = True, submission_limit: float = SUBMISSION_LIMIT, identity: str | None = None) -> Report:
    """Grade one submission (a zip, a folder or one .py); returns the report (nothing printed).

    ``checks``: default every check of the catalogue (scored and 0-point); a
    function whose module was not submitted fails its checks.  ``call_limit``
    (seconds) replaces every check's own time limit per call;
    ``submission_limit`` bounds the whole submission.  ``inputs``: the grading
    run's :class:`Inputs` (default: a folder of this submission's own).
    ``sandboxed=False`` runs the student's code without bubblewrap (the report
    says so).  ``identity``: the id the manifest should carry (default: the one in the file's name; an LMS
    download's names carry none, so the class run checks the manifest against the roster instead, and
    passes ``""`` here to skip this check).  Every process of the submission has ended when this returns.
    Raises :class:`submissions.SubmissionError` for a submission refused, and
    :class:`sandbox.SandboxUnavailable` when no sandbox can be made.
    """
    if sandboxed and (why := sandbox.unavailable()):
        raise sandbox.SandboxUnavailable(why)
    budget = Budget(submission_limit)
    checks = list(checks) if checks is not None else build_checks(FUNCTIONS, advisory=True)
    sub = open_submission(submission)
    sub.sandboxed = sandboxed
    report = Report(submission=clean(str(submission)), name=sub.name, kind=sub.kind)
    if sub.manifest is not None:
        report.manifest_id, report.created = sub.manifest.get("student_id"), sub.manifest.get("created")
    # the grader's own reading is capped too: a 30 MiB module costs it no more than a 1 MiB one
    report.sources = {("lib/rotations.py" if key == "file" else key): source_text(path)[0]
                      for key, path in sub.modules.items()}
    try:
        with tempfile.TemporaryDirectory(prefix="grade-") as tmp, sandbox.SLOTS.take() as slot:
            report.uid = sandbox.UID_BASE + slot if os.geteuid() == 0 and sandboxed else None
            own = inputs or Inputs()
            mode, ro = _prepare(sub, Path(tmp))
            box = sandbox.Box(ro=ro, slot=slot, sandboxed=sandboxed)
            missing = tuple(m for m in set(FUNCTIONS.values()) if f"{m.replace('.', '/')}.py" not in sub.modules)
            try:
                checked = run_checks(checks, box, mode, own, call_limit, missing, budget)
            finally:
                box.close()
            results = checked.results
            if notebooks and sub.notebooks:
                report.notebooks, report.answers = run_notebooks(sub, Path(tmp) / "lib", notebook_limit, slot,
                                                                 sandboxed, budget)
        report.checks = [r for r in results if r.points > 0]
        report.notes = [r for r in results if r.points == 0]
        _totals(report)
        report.flags = _flags(sub, report, checked.loaded, identity)
    finally:
        sub.close()
    return report


def refused(submission: Path, error: str, checks: list[Check]) -> Report:
    """The report of a submission that could not be graded: every scored check failed with the reason."""
    error = clean(error)
    scored = [c for c in checks if c.points > 0]  # every submission is graded on all of them
    report = Report(submission=clean(str(submission)), name=name_of(Path(submission)), error=error)
    report.checks = [Result(c.id, c.function, c.exercise, c.points, c.what, False, error) for c in scored]
    _totals(report)
    report.flags = [f"refused: {error}"]
    return report


def _totals(report: Report) -> None:
    """The score, the total and the points per exercise of ``report.checks``."""
    report.score = lib_course.tidy(sum(r.earned for r in report.checks))
    report.total = lib_course.tidy(sum(r.points for r in report.checks))
    report.exercises = {}
    for r in report.checks:
        earned, total = report.exercises.get(r.exercise, [0, 0])
        report.exercises[r.exercise] = [lib_course.tidy(earned + r.earned), lib_course.tidy(total + r.points)]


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
    parser.add_argument("--submission-limit", type=float, default=SUBMISSION_LIMIT,
                        help="seconds for everything of one submission")
    parser.add_argument("--roster", type=Path, help="the class list: Canvas's gradebook export, Moodle's grading "
                        "worksheet or grade export, or a CSV with a student_id column")
    parser.add_argument("--marks", type=Path, help="the TA's marks of the written exercises "
                        "(student_id,exercise,points,comment; from marking.html)")
    parser.add_argument("--extensions", type=Path, help="student_id,hours: extensions of the deadline")
    parser.add_argument("--graded-at", type=_aware_time, metavar="TIME",
                        help="the time of grading, ISO 8601 with its zone (default: now): a submission time after "
                             "it is not believed (flagged, lateness unknown); to regrade a past term")
    parser.add_argument("--unsandboxed", action="store_true",
                        help="run the students' code WITHOUT bubblewrap (unsafe; every report says so)")
    args = parser.parse_args()
    if args.all is None and args.submission is None:
        parser.error("give a submission (zip, folder or .py), or --all DIR")
    if args.unsandboxed:
        print(f"WARNING: {UNSANDBOXED}: a hostile submission can read the hidden checks, change other grades "
              "and this machine's files. Use it only for code you trust.", file=sys.stderr)
    elif why := sandbox.unavailable():
        print(f"make grade needs a sandbox for the students' code: {why}.\n"
              "(--unsandboxed runs without one: only for code you trust.)", file=sys.stderr)
        raise SystemExit(2)
    checks = build_checks(FUNCTIONS, advisory=True)
    options = {"notebooks": not args.no_notebooks, "notebook_limit": args.notebook_limit,
               "submission_limit": args.submission_limit, "sandboxed": not args.unsandboxed}
    inputs = Inputs()
    if args.all is None:
        try:
            report = grade(args.submission, checks, inputs=inputs, **options)
        except SubmissionError as exc:
            print(f"refused: {clean(str(exc))}")
            raise SystemExit(2)
        name = name_of(args.submission)  # never the manifest's id: a submission cannot name another's report
        print("\n".join(report_lines(report)))
        print(f"report: {write_report(report, name, args.out)}")
        print(f"feedback: {grade_reports.write_feedback(report, name, args.out)}")
        print(f"score: {report.score}/{report.total}")
        return
    if args.roster is None and (args.marks or args.extensions):
        parser.error("--marks and --extensions need --roster (their rows name roster students)")
    with tempfile.TemporaryDirectory(prefix="download-") as tmp:
        grade_class(args, checks, options, inputs, Path(tmp), parser)


def _aware_time(text: str):
    from datetime import datetime

    when = datetime.fromisoformat(text)
    if when.tzinfo is None:
        raise ValueError(f"{text!r} needs its time zone (e.g. +08:00)")
    return when


def say(text: str) -> None:
    """A line of grade-all's output: every name in it came from a download, so nothing in it reaches the terminal
    unescaped (:func:`untrusted.clean`; a TA's own path is shown the same way)."""
    print(clean(text, 2000))


def grade_class(args, checks, options, inputs, tmp: Path, parser) -> None:
    """``--all``: every submission of an LMS download or a folder, one gradebook row per student.

    No entry stops the class: a download's member that cannot be unpacked is a line, a submission that cannot
    be graded is a report saying why, and every row is written."""
    import grade_reports
    import lms
    import semester

    try:
        roster = lms.read_roster(args.roster) if args.roster else None
        if roster and args.extensions:
            lms.read_extensions(args.extensions, roster)
        entries, skipped = lms.gather(args.all, tmp)
    except (OSError, ValueError) as exc:
        parser.error(clean(str(exc), 500))
    if roster:
        entries = [lms.resolve(e, roster) for e in entries]
    if not entries:
        parser.error(f"{clean(str(args.all), 300)}: no submissions found (zips, folders or .py files)")

    def one(entry):
        # the id its manifest should carry: a plain folder's name of it; an LMS's file name (the roster checks it)
        identity = entry.person if entry.lms == "plain" else ("" if roster else name_of(Path(entry.file)))
        try:
            return grade(entry.path, checks, inputs=inputs, identity=identity, **options)
        except SubmissionError as exc:
            return refused(entry.path, str(exc), checks)
        except Exception as exc:  # noqa: BLE001 - one broken submission never stops the others
            return refused(entry.path, f"the grader failed on it ({type(exc).__name__}: {exc})", checks)

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        reports = list(pool.map(one, entries))
    for entry, report in zip(entries, reports):
        report.submission = entry.label  # the LMS's name of it, not the grader's copy
    # every submission's processes have ended: only now is anything written
    rows = semester.assemble(list(zip(entries, reports)), roster, now=args.graded_at)
    if args.marks:
        try:
            counts = semester.read_marks(args.marks, rows)
        except (OSError, ValueError) as exc:
            parser.error(str(exc))
        say(f"marks: {counts['marked']} written answers marked ({args.marks})")
    named = {}
    for row in rows:
        if row.report is None:
            say(f"{row.key}: no submission")
            continue
        named[row.key] = row.report  # the pages and marks.csv name the row; its files are named row.file
        write_report(row.report, row.file, args.out)
        grade_reports.write_feedback(row.report, row.file, args.out, semester.feedback_lines(row))
        late = "" if row.late is None and not row.late_unknown else \
            f", {semester.late_text(row.late, row.late_unknown)} (x{row.factor:g})"
        note = f"  ({len(row.report.flags)} flag(s))" if row.report.flags else ""
        status = "" if row.status == "graded" else f" [{row.status}]"
        say(f"{row.key}: score {row.report.score}/{row.report.total}, final {row.final}{late}{status}{note}")
    for line in skipped:
        say(f"skipped: {line}")
    say(f"summary: {semester.write_summary(rows, args.out)}")
    for written in (semester.write_canvas(rows, args.out, roster), semester.write_moodle(rows, args.out, roster)):
        if written:
            say(f"gradebook: {written}")
    if any(r.answers for r in named.values()):  # the pages first: nothing after grading waits on the similarity
        say(f"answers: {grade_reports.write_answers(named, args.out)}")
        say(f"marking page: {grade_reports.write_marking(named, rows, args.out)}")
    similar = grade_reports.write_similar(named, args.out)
    say(f"similar code and answers (to look at, not a verdict): {similar}")


if __name__ == "__main__":
    main()
