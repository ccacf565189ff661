"""Grade a student's implementation of the handout's six rotation functions.

Usage::

    python tools/grade.py path/to/rotations.py            # make grade SUBMISSION=...
    python tools/grade.py --all DIR                        # make grade-all DIR=...

The checks follow the handout's contract only: shapes ``[nframes, 3, 3]`` and
``[nframes, 3]``, degrees, the 12 sequences, any-length ``RotFormula`` with
symbols ``t1 .. tn``, the three-frame ambiguity, fixed angles and both offset
formulas, on random, near-lock and real course data.  Where angles are not
unique the submission's angles are rebuilt into matrices with the reference
``Ang2Rot`` and the matrices are compared, so any correct branch gets full marks.

The submission runs in a separate process (``grade_worker.py``) in a fresh
temporary folder, beside the student edition of ``lib`` (stubs only), with a
time limit per call; its output is discarded and its results come back as plain
arrays compared here, so a crash, a hang, printed noise or a patched numpy in
the submission cannot pass a check or stop the grader.

One line per check, then ``score: X/Y``; a JSON report per submission and
(with ``--all``) a CSV summary are written under ``build/grades/``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from lib.joints import joint_rotations, static_joint_rotations
from lib.mocap import course_file, load_trial
from lib.rotations import SEQUENCES, Ang2Rot, RotAngConvFix
from make_student import write_student_lib

ROOT = Path(__file__).resolve().parents[1]

WORKER = Path(__file__).resolve().parent / "grade_worker.py"
OUT = ROOT / "build" / "grades"
ATOL = 1e-6  # matrices must agree to this (rebuilt from the submission's angles where needed)
CALL_LIMIT = 5.0  # seconds per call; RotFormula calls get twice that
IMPORT_LIMIT = 30.0
SEED = 2026


# --------------------------------------------------------------------------- the worker


class Worker:
    """The submission's process: one request at a time, each with a time limit."""

    def __init__(self, submission: Path, workdir: Path):
        self.workdir = workdir
        self.log = open(workdir / "worker.log", "ab")
        self.proc = subprocess.Popen(
            [sys.executable, "-I", str(WORKER), str(workdir), str(submission)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, text=True, cwd=workdir,
            start_new_session=True,
        )
        self.replies: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        self.ready = self._reply(IMPORT_LIMIT)

    def _read(self):
        for line in self.proc.stdout:
            self.replies.put(line)
        self.replies.put(None)  # the process ended

    def _reply(self, limit: float) -> dict:
        try:
            line = self.replies.get(timeout=limit)
        except queue.Empty:
            self.stop()
            return {"ok": False, "error": f"timed out after {limit:g} s", "timeout": True}
        if line is None:
            return {"ok": False, "error": "the submission's process died", "dead": True}
        try:
            return json.loads(line)
        except json.JSONDecodeError:
            return {"ok": False, "error": "unreadable reply from the submission's process"}

    def call(self, request: dict, limit: float) -> dict:
        if self.proc.poll() is not None:
            return {"ok": False, "error": "the submission's process died", "dead": True}
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return self._reply(limit)

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()
        self.log.close()


# --------------------------------------------------------------------------- checks


@dataclass
class Check:
    """One graded property: a few calls into the submission and a verdict on their results."""

    function: str
    case: str
    calls: list[dict]
    verify: Callable[[list], tuple[bool, str]]
    limit: float = CALL_LIMIT


@dataclass
class Result:
    function: str
    case: str
    passed: bool
    why: str
    seconds: float


@dataclass
class Report:
    submission: str
    score: int = 0
    total: int = 0
    checks: list[Result] = field(default_factory=list)


def _elemental_product(sequence: str, angles: np.ndarray) -> np.ndarray:
    """Numeric R_a(t1) R_b(t2) ... for angles in radians (the reference of RotFormula)."""
    R = np.eye(3)
    for axis, t in zip(sequence, angles):
        c, s = np.cos(t), np.sin(t)
        E = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
             "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]
        R = R @ np.array(E)
    return R


def _close(got: np.ndarray, want: np.ndarray, what: str) -> tuple[bool, str]:
    if got.shape != want.shape:
        return False, f"{what}: shape {list(got.shape)}, expected {list(want.shape)}"
    err = float(np.nanmax(np.abs(got - want)))
    return (err <= ATOL, f"{what}: max difference {err:.1e}" + ("" if err <= ATOL else f" > {ATOL:g}"))


def _all(pairs, label) -> tuple[bool, str]:
    """Every (got, want) pair within ATOL; ``label(k)`` names pair k in the message."""
    worst = 0.0
    for k, (got, want) in enumerate(pairs):
        ok, why = _close(got, want, label(k))
        if not ok:
            return ok, why
        worst = max(worst, float(np.nanmax(np.abs(got - want))))
    return True, f"{len(pairs)} case(s), max difference {worst:.1e}"


def _random_rotations(rng, n):
    return Ang2Rot(rng.uniform(-180, 180, (n, 3)), "zxy")


def build_checks() -> list[Check]:
    """All checks, with their data drawn from a fixed seed and the course's C3D files."""
    rng = np.random.default_rng(SEED)
    checks: list[Check] = []

    # RotFormula
    points = rng.uniform(-np.pi, np.pi, (5, 4))
    for case, seqs in (("'zxy' as in the handout", ["zxy"]), ("'yxy' as in the handout", ["yxy"]),
                       ("all 12 sequences", list(SEQUENCES)), ("any-length strings 'xyzx', 'zz', 'x'", ["xyzx", "zz", "x"])):
        def verify(results, seqs=seqs):
            for seq, r in zip(seqs, results):
                names = [f"t{k + 1}" for k in range(len(seq))]
                if r["symbols"] != names or r["matrix_shape"] != [3, 3]:
                    return False, f"'{seq}': symbols {r['symbols']}, shape {r['matrix_shape']}; expected {names}, [3, 3]"
                want = np.stack([_elemental_product(seq, p) for p in points])
                ok, why = _close(r["value"], want, f"'{seq}' at 5 random points")
                if not ok:
                    return ok, why
            return True, f"symbols t1..tn; equal to the product of elemental matrices ({len(seqs)} sequence(s))"
        checks.append(Check("RotFormula", case, [{"call": "RotFormula", "args": [s], "symbolic": points} for s in seqs],
                            verify, 2 * CALL_LIMIT))

    # Ang2Rot
    theta = rng.uniform(-180, 180, (40, 3))
    checks.append(Check("Ang2Rot", "12 sequences, [40, 3] degrees -> [40, 3, 3]",
                        [{"call": "Ang2Rot", "args": [theta, s]} for s in SEQUENCES],
                        lambda rs: _all([(r["value"], Ang2Rot(theta, s)) for r, s in zip(rs, SEQUENCES)],
                                        lambda k: f"'{SEQUENCES[k]}'")))

    # Rot2Ang: compare the rebuilt matrices
    def rebuild_check(case, R, seqs):
        return Check("Rot2Ang", case, [{"call": "Rot2Ang", "args": [R, s]} for s in seqs],
                     lambda rs: _all([(Ang2Rot(r["value"], s) if r["value"].shape == (len(R), 3) else r["value"], R)
                                      for r, s in zip(rs, seqs)], lambda k: f"'{seqs[k]}' rebuilt from its angles"))

    checks.append(rebuild_check("12 sequences, random rotations [60, 3, 3]", _random_rotations(rng, 60), SEQUENCES))
    near = np.concatenate([Ang2Rot(np.column_stack([rng.uniform(-180, 180, 7), np.full(7, 90 - d), rng.uniform(-180, 180, 7)]),
                                   "zxy") for d in 10.0 ** -np.arange(1, 8)])
    checks.append(rebuild_check("zxy within 1e-7 to 0.1 deg of gimbal lock", near, ["zxy"]))
    locked = Ang2Rot(np.array([[30, 90, 20], [-40, -90, 10], [100, 90, -60]], float), "zxy")
    checks.append(rebuild_check("zxy at gimbal lock (t2 = +-90 deg)", locked, ["zxy"]))
    walk = load_trial(course_file("walking.c3d")).markers
    course = {side: joint_rotations(walk, side) for side in "LR"}
    rknee = course["R"]["knee"]
    checks.append(rebuild_check("walking.c3d: right hip, knee, ankle in zxy",
                                np.concatenate([course["R"][j] for j in ("hip", "knee", "ankle")]), ["zxy"]))

    # RotAngConvert
    R = _random_rotations(rng, 30)
    checks.append(Check("RotAngConvert", "matrices [30, 3, 3] -> angles (rebuilt)", [{"call": "RotAngConvert", "args": [R, "zxy"]}],
                        lambda rs: _close(Ang2Rot(rs[0]["value"], "zxy") if rs[0]["value"].shape == (30, 3)
                                          else rs[0]["value"], R, "rebuilt")))
    checks.append(Check("RotAngConvert", "angles [40, 3] -> matrices", [{"call": "RotAngConvert", "args": [theta, "yxy"]}],
                        lambda rs: _close(rs[0]["value"], Ang2Rot(theta, "yxy"), "matrices")))
    three = rng.uniform(-60, 60, (3, 3))
    checks.append(Check("RotAngConvert", "three frames of angles [3, 3] are angles, not a matrix",
                        [{"call": "RotAngConvert", "args": [three, "zxy"]}],
                        lambda rs: _close(rs[0]["value"], Ang2Rot(three, "zxy"), "[3, 3, 3] matrices")))
    checks.append(Check("RotAngConvert", "handout (i): convert twice gives rRt2s back",
                        [{"call": "RotAngConvert", "args": [rknee, "zxy"]}, {"call": "RotAngConvert", "args": [{"from": 0}, "zxy"]}],
                        lambda rs: _close(rs[1]["value"], rknee, "twice converted")))

    # RotAngConvFix
    checks.append(Check("RotAngConvFix", "12 sequences, fixed angles -> R_c(t3) R_b(t2) R_a(t1)",
                        [{"call": "RotAngConvFix", "args": [theta, s]} for s in SEQUENCES],
                        lambda rs: _all([(r["value"], RotAngConvFix(theta, s)) for r, s in zip(rs, SEQUENCES)],
                                        lambda k: f"'{SEQUENCES[k]}'")))
    checks.append(Check("RotAngConvFix", "12 sequences, matrices -> fixed angles (rebuilt)",
                        [{"call": "RotAngConvFix", "args": [R, s]} for s in SEQUENCES],
                        lambda rs: _all([(RotAngConvFix(r["value"], s) if r["value"].shape == (30, 3) else r["value"], R)
                                         for r, s in zip(rs, SEQUENCES)], lambda k: f"'{SEQUENCES[k]}' rebuilt")))
    checks.append(Check("RotAngConvFix", "three frames of fixed angles [3, 3] are angles",
                        [{"call": "RotAngConvFix", "args": [three, "yxz"]}],
                        lambda rs: _close(rs[0]["value"], RotAngConvFix(three, "yxz"), "[3, 3, 3] matrices")))

    # JointAngOffset, with the course's static and walking trials
    static = load_trial(course_file("subcali.c3d")).markers
    Rs = static_joint_rotations(static, "R")["knee"]
    checks.append(Check("JointAngOffset", "Rc1 = Rs.T @ Rd (default), right knee of the course data",
                        [{"call": "JointAngOffset", "args": [Rs, rknee]}],
                        lambda rs: _close(rs[0]["value"], Rs.T @ rknee, "Rc1")))
    checks.append(Check("JointAngOffset", "Rc2 = Rd @ Rs.T (method=2)",
                        [{"call": "JointAngOffset", "args": [Rs, rknee], "kwargs": {"method": 2}}],
                        lambda rs: _close(rs[0]["value"], rknee @ Rs.T, "Rc2")))
    return checks


# --------------------------------------------------------------------------- grading


def _encode(value, workdir: Path, results: list, counter: list) -> object:
    if isinstance(value, dict) and "from" in value:
        return {"npy": results[value["from"]]["npy"]}
    if isinstance(value, np.ndarray):
        counter[0] += 1
        name = f"input_{counter[0]}.npy"
        np.save(workdir / name, value, allow_pickle=False)
        return {"npy": name}
    return value


def grade(submission: Path, checks: list[Check] | None = None, call_limit: float | None = None) -> Report:
    """Run every check on ``submission``; returns the report (nothing printed).

    ``call_limit`` (seconds) replaces every check's own time limit per call.
    """
    checks = checks if checks is not None else build_checks()
    report = Report(submission=str(submission), total=len(checks))
    with tempfile.TemporaryDirectory(prefix="grade-") as tmp:
        workdir = Path(tmp)
        write_student_lib(workdir / "lib")  # its imports of lib find stubs, not the solution
        local = workdir / "submission.py"
        shutil.copy2(submission, local)
        worker = Worker(local, workdir)
        counter = [0]
        for check in checks:
            start = time.perf_counter()
            results, failure = [], None
            if not worker.ready["ok"]:
                failure = worker.ready["error"]
            for call in check.calls if failure is None else []:
                request = {"call": call["call"],
                           "args": [_encode(a, workdir, results, counter) for a in call["args"]],
                           "kwargs": {k: _encode(v, workdir, results, counter) for k, v in call.get("kwargs", {}).items()}}
                if "symbolic" in call:
                    request["symbolic"] = _encode(call["symbolic"], workdir, results, counter)
                reply = worker.call(request, call_limit or check.limit)
                if reply.get("timeout") or reply.get("dead"):
                    worker.stop()
                    worker = Worker(local, workdir)  # a fresh process for the remaining checks
                if not reply["ok"]:
                    failure = reply["error"]
                    break
                reply["value"] = np.load(workdir / reply["npy"], allow_pickle=False)
                results.append(reply)
            if failure is None:
                try:
                    passed, why = check.verify(results)
                except Exception as exc:  # noqa: BLE001 - a malformed result is a failed check
                    passed, why = False, f"unusable result ({type(exc).__name__}: {exc})"
            else:
                passed, why = False, failure
            report.checks.append(Result(check.function, check.case, bool(passed), why,
                                        round(time.perf_counter() - start, 3)))
        worker.stop()
    report.score = sum(r.passed for r in report.checks)
    return report


def write_report(report: Report, name: str, out: Path = OUT) -> Path:
    """The JSON report ``<out>/<name>.json``."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.json"
    path.write_text(json.dumps(asdict(report), indent=2, ensure_ascii=False), encoding="utf-8")
    return path


def print_report(report: Report) -> None:
    for r in report.checks:
        print(f"{'PASS' if r.passed else 'FAIL'}  {r.function:14s} {r.case:55s} {r.why}")
    print(f"score: {report.score}/{report.total}")


def submissions_in(folder: Path) -> dict[str, Path]:
    """name -> file: each ``*.py`` in ``folder``, or the one ``.py`` file in each subfolder."""
    found = {p.stem: p for p in sorted(folder.glob("*.py"))}
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        files = sorted(sub.glob("*.py"))
        if len(files) == 1:
            found[sub.name] = files[0]
        elif files:
            preferred = [f for f in files if f.name in ("rotations.py", "Function.py")]
            if preferred:
                found[sub.name] = preferred[0]
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("submission", nargs="?", type=Path, help="a .py file defining the six functions")
    parser.add_argument("--all", type=Path, metavar="DIR", help="grade every submission in DIR in parallel")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the reports (default build/grades)")
    args = parser.parse_args()
    if args.all is None and args.submission is None:
        parser.error("give a submission file, or --all DIR")
    checks = build_checks()
    if args.all is None:
        if not args.submission.is_file():
            parser.error(f"{args.submission}: no such file")
        report = grade(args.submission, checks)
        print_report(report)
        print(f"report: {write_report(report, args.submission.stem, args.out)}")
        return
    found = submissions_in(args.all)
    if not found:
        parser.error(f"{args.all}: no .py submissions found")
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        reports = dict(zip(found, pool.map(lambda p: grade(p, checks), found.values())))
    args.out.mkdir(parents=True, exist_ok=True)
    summary = args.out / "summary.csv"
    with summary.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["submission", "file", "score", "total", "failed checks"])
        for name, report in reports.items():
            write_report(report, name, args.out)
            failed = "; ".join(f"{r.function}: {r.case}" for r in report.checks if not r.passed)
            writer.writerow([name, report.submission, report.score, report.total, failed])
            print(f"{name}: score {report.score}/{report.total}")
    print(f"summary: {summary}")


if __name__ == "__main__":
    main()
