"""Speed of grading a class: ``grade-all`` without notebooks (300 one-file submissions), and with notebooks.

Usage: ``python bench/bench_grading.py [--n 300] [--with-notebooks 10]`` (``make bench``).

The class is the reference ``lib/rotations.py`` and copies with each planted
mistake of ``tests/planted.py`` (so failing checks and their diagnoses are
timed too).  ``tools/grade.py --all`` runs as its own process with ``--jobs 2``;
its CPU time (its own and its children's: the sandboxes, the workers, the
kernels; or the idle machine's busy time, whichever is larger) and wall time are
printed per submission.  The goals: <= 1 s of CPU
per submission without notebooks, 300 submissions in under 3 minutes on 2
cores.  The sandbox's overhead: the same small class graded with and without
bubblewrap (``--unsandboxed``), the difference per submission.  With notebooks:
whole ``make submit`` zips of the solution (their four notebooks run in one kernel per submission, figures
outside the ✏️ cells drawn and not kept), time per submission and 300 at that pace (goal: 20 minutes).  A hostile
class (``--hostile``): the same 300 with 10 % hostile (6 each that spin at
import, whose functions sleep forever, of 30 MiB, that leave 48 ``setsid``
spinners beside their sleeping calls, that fork-storm at import); the goal is
under 6 minutes, and every honest score the same as in the class without them.
A script, not a test: it prints figures.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the planted mistakes live with the tests
from lib.given import course  # noqa: E402
from lib.given.course import FILES  # noqa: E402
from tests.planted import PLANTED  # noqa: E402


def busy_seconds() -> float:
    """CPU seconds the whole machine has spent busy (user + system, all cores), from /proc/stat."""
    fields = Path("/proc/stat").read_text().splitlines()[0].split()[1:]
    user, nice, system, _, _, irq, softirq = map(int, fields[:7])
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def grade_all(folder: Path, out: Path, *extra: str) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of one grade-all run.

    The CPU is the grader's children's (resource usage), or the whole machine's
    busy time, whichever is larger: a sandbox's processes are reaped inside their
    PID namespace, and the time of those killed with it is not passed up to the
    grader; the machine's count sees everything (run the bench on an idle machine).
    """
    before, busy = resource.getrusage(resource.RUSAGE_CHILDREN), busy_seconds()
    start = time.perf_counter()
    # no kept notebook run is read back (tools/notebook_cache.py): the copies of one zip here would all be one run,
    # where a real class's notebooks all differ
    subprocess.run([sys.executable, "tools/grade.py", "--all", str(folder), "--jobs", "2", "--out", str(out), *extra],
                   cwd=ROOT, check=True, capture_output=True, env={**os.environ, "HMA_NOTEBOOK_CACHE": "off"})
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    children = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return max(children, busy_seconds() - busy), wall


def changed_scores(out: Path, baseline: Path, names: list[str]) -> int:
    """How many of ``names`` have a different score in ``out``'s summary than in ``baseline``'s."""
    import csv

    def scores(folder):
        with (folder / "summary.csv").open(encoding="utf-8") as fh:
            return {r["submission"]: r["score"] for r in csv.DictReader(fh)}

    ours, theirs = scores(out), scores(baseline)
    return sum(ours.get(n) != theirs.get(n) for n in names)


def one_file_class(folder: Path, n: int) -> None:
    reference = (ROOT / "lib" / "rotations.py").read_text(encoding="utf-8")
    variants = [reference] + [reference + source for _, _, path, source in PLANTED if path == "lib/rotations.py"]
    for k in range(n):
        (folder / f"s{k:03d}.py").write_text(variants[k % len(variants)], encoding="utf-8")


def hostile_class(folder: Path, n: int, each: int) -> list[str]:
    """``n`` one-file submissions of which ``each`` of every kind is hostile: they spin at import, their
    functions all sleep forever, they are 30 MiB (the reference padded), their import starts 48 ``setsid``
    children that spin while each call sleeps 0.5 s (issue 35's neighbour), or their import is a
    fork storm.  Returns the names of the honest ones (the reference and its planted mistakes)."""
    one_file_class(folder, n)
    reference = (ROOT / "lib" / "rotations.py").read_text(encoding="utf-8")
    names = "RotFormula Ang2Rot Rot2Ang RotAngConvert RotAngConvFix JointAngOffset".split()
    sleeper = "import time\n" + "".join(f"def {f}(*a, **k):\n    time.sleep(3600)\n" for f in names)
    pad = "_pad = " + repr("x" * 1000) + "\n"
    big = reference + pad * (30 * 2**20 // len(pad))
    spinners = ("import os, time\nfor _ in range(48):\n    if os.fork() == 0:\n        os.setsid()\n"
                "        while True:\n            pass\ndef _slow(*a, **k):\n    time.sleep(0.5)\n"
                + "".join(f"{f} = _slow\n" for f in names))
    storm = "import os\nwhile True:\n    try:\n        os.fork()\n    except OSError:\n        pass\n"
    kinds = ["while True:\n    pass\n", sleeper, big, spinners, storm]
    for j, source in enumerate(kinds):
        for k in range(each):
            (folder / f"s{j * each + k:03d}.py").write_text(source, encoding="utf-8")
    return [f"s{k:03d}" for k in range(len(kinds) * each, n)]


def lms_class(folder: Path, n: int, tmp: Path) -> tuple[Path, Path, Path]:
    """A Canvas download of ``n`` packed submissions (the solution, and copies with each planted mistake of
    lib/rotations.py), 5 of them resubmitted and 5 LATE, its gradebook export with 3 more students who did not
    submit, and a TA's marks of every written exercise of every student."""
    import hashlib
    import json
    import zipfile

    reference = {name: (ROOT / name).read_bytes() for name in FILES}
    variants = [b""] + [source.encode() for _, _, path, source in PLANTED if path == "lib/rotations.py"]
    download = folder / "submissions.zip"
    roster = ["Student,ID,SIS User ID,SIS Login ID,Section,HW2 (1)", "    Points Possible,,,,,"]
    marks = ["student_id,exercise,points,comment"]
    with zipfile.ZipFile(download, "w") as outer:
        for k in range(n):
            sid, uid = f"s{k:04d}", 20000 + k
            contents = dict(reference)
            contents["lib/rotations.py"] = reference["lib/rotations.py"] + variants[k % len(variants)]
            manifest = {"student_id": sid, "created": f"2026-12-{30 + (k % 5 == 4):02d}T10:00:00+08:00",
                        "public_checks": None, "notebooks": {},
                        "files": {m: hashlib.sha256(d).hexdigest() for m, d in contents.items()}}
            contents["manifest.json"] = json.dumps(manifest).encode()
            inner = tmp / "inner.zip"
            with zipfile.ZipFile(inner, "w", compression=zipfile.ZIP_DEFLATED) as zf:
                for name, data in contents.items():
                    zf.writestr(name, data)
            late = "LATE_" if k % 60 == 1 else ""
            outer.write(inner, f"student{k}_{late}{uid}_{50000 + k}_hw2-{sid}.zip")
            if k % 60 == 2:  # a resubmission: the first one is graded too, then set aside
                outer.write(inner, f"student{k}_{uid}_{40000 + k}_hw2-{sid}.zip")
            roster.append(f"Student {k},{uid},{sid},{sid},S1,")
            marks += [f"{sid},{ex},{points / 2:g},ok" for ex, points in course.current().written.items()]
        for k in range(n, n + 3):
            roster.append(f"Student {k},{20000 + k},s{k:04d},s{k:04d},S1,")
    (folder / "roster.csv").write_text("\n".join(roster) + "\n", encoding="utf-8")
    (folder / "marks.csv").write_text("\n".join(marks) + "\n", encoding="utf-8")
    return download, folder / "roster.csv", folder / "marks.csv"


def zips(folder: Path, n: int, tmp: Path) -> None:
    edition = tmp / "edition"
    subprocess.run([sys.executable, "tools/make_student.py", "--out", str(edition)], cwd=ROOT, check=True,
                   capture_output=True)
    for name in FILES:
        shutil.copy2(ROOT / name, edition / name)
    subprocess.run([sys.executable, "-m", "lib.given.submission", "--id", "b00000000"], cwd=edition, check=True,
                   capture_output=True, env={**os.environ, "PYTHONPATH": str(edition)})
    for k in range(n):
        shutil.copy2(edition / "build" / "hw2-b00000000.zip", folder / f"hw2-b{k:08d}.zip")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="one-file submissions, graded without notebooks")
    parser.add_argument("--with-notebooks", type=int, default=10, help="make-submit zips, graded with notebooks")
    parser.add_argument("--lms", type=int, default=300,
                        help="a Canvas download of this many packed submissions, with a roster and marks")
    parser.add_argument("--overhead", type=int, default=40, help="one-file submissions, with and without sandbox")
    parser.add_argument("--hostile", type=int, default=6,
                        help="of the --n, this many of each of 5 hostile kinds (default 6: 10 %% of 300)")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench-grading-"))
    try:
        if args.n:
            (tmp / "class").mkdir()
            one_file_class(tmp / "class", args.n)
            cpu, wall = grade_all(tmp / "class", tmp / "out")
            print(f"grade-all, {args.n} one-file submissions, no notebooks, 2 jobs: "
                  f"{cpu / args.n:.2f} s CPU per submission (goal <= 1), {wall:.0f} s wall (goal < 180 for 300)")
        if args.lms:
            (tmp / "lms").mkdir()
            download, roster, marks = lms_class(tmp / "lms", args.lms, tmp)
            cpu, wall = grade_all(download, tmp / "out-lms", "--roster", str(roster), "--marks", str(marks))
            print(f"grade-all, a Canvas download of {args.lms} packed submissions (all {len(FILES)} files, no "
                  f"notebooks) with a roster of {args.lms + 3} and {args.lms * len(course.current().written)} marks, "
                  f"2 jobs: {wall:.0f} s wall (goal < 180 for 300), {cpu / args.lms:.2f} s CPU per submission")
        if args.hostile:
            (tmp / "hostile").mkdir()
            honest = hostile_class(tmp / "hostile", args.n, args.hostile)
            cpu, wall = grade_all(tmp / "hostile", tmp / "out-hostile")
            changed = changed_scores(tmp / "out-hostile", tmp / "out", honest) if args.n else "not compared"
            print(f"grade-all, {args.n} one-file submissions of which {5 * args.hostile} are hostile ({args.hostile} "
                  f"each: spin at import, sleep in every function, 30 MiB, 48 setsid spinners, a fork storm): "
                  f"{wall:.0f} s wall (goal < 360), {cpu / args.n:.2f} s CPU per submission; honest scores "
                  f"changed from the class without them: {changed}")
        if args.overhead:
            (tmp / "small").mkdir()
            one_file_class(tmp / "small", args.overhead)
            boxed = grade_all(tmp / "small", tmp / "out-boxed")
            bare = grade_all(tmp / "small", tmp / "out-bare", "--unsandboxed")
            print(f"the sandbox's overhead, {args.overhead} one-file submissions: "
                  f"{(boxed[0] - bare[0]) / args.overhead * 1000:+.0f} ms CPU and "
                  f"{(boxed[1] - bare[1]) / args.overhead * 1000:+.0f} ms wall per submission "
                  f"({boxed[0] / args.overhead:.2f} s vs {bare[0] / args.overhead:.2f} s CPU)")
        if args.with_notebooks:
            (tmp / "zips").mkdir()
            zips(tmp / "zips", args.with_notebooks, tmp)
            cpu, wall = grade_all(tmp / "zips", tmp / "out-zips")
            print(f"grade-all, {args.with_notebooks} make-submit zips with their 4 notebooks, 2 jobs: "
                  f"{wall / args.with_notebooks:.1f} s wall and {cpu / args.with_notebooks:.1f} s CPU per submission; "
                  f"300 at that pace: {300 * wall / args.with_notebooks / 60:.0f} min (goal <= 20)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
