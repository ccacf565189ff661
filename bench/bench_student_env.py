"""The student's environment: a first ``make check`` from nothing, then the rest, and the sizes.

Usage: ``python bench/bench_student_env.py`` (``make bench``).  Builds the student
edition into a temporary folder, runs its ``make check`` with no ``.venv`` (it
installs numpy and sympy only: ``requirements-check.txt``), then ``make env``
(everything students run: ``requirements.txt``), and prints the wall time of
each and the size of ``.venv`` after each.  Installs come from the package index
(or pip's cache), so the figures depend on the network.  Goal: the first
``make check`` under 90 s.  A script, not a test: it prints figures.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def size_mb(folder: Path) -> float:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file() and not p.is_symlink()) / 1e6


def timed(cmd: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench-student-env-"))
    try:
        edition = tmp / "edition"
        subprocess.run([sys.executable, "tools/make_student.py", "--out", str(edition)], cwd=ROOT, check=True,
                       capture_output=True)
        first = timed(["make", "-s", "check"], edition)
        small = size_mb(edition / ".venv")
        rest = timed(["make", "-s", "env"], edition)
        print(f"student edition, first make check from nothing: {first:.0f} s (goal < 90), .venv {small:.0f} MB; "
              f"make lab/submit's packages after it: {rest:.0f} s more, .venv {size_mb(edition / '.venv'):.0f} MB")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
