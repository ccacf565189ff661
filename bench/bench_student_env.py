"""The environments and the edition: ``make env`` from nothing, ``make student`` cold and again, the student's
first ``make check``, and the sizes.

Usage: ``python bench/bench_student_env.py`` (``make bench``).  Clones this
repository's committed state into a temporary folder and times its ``make env``
from nothing (the workbook's pinned environment); times ``make student``
(``tools/make_student.py``) with an empty notebook cache (every notebook run:
a fresh clone's first build) and again with the runs it kept (an edit
elsewhere: the runs read back, the answer scan and the zip remade); then runs
the edition's ``make check`` with no ``.venv`` (it installs numpy and sympy only:
``requirements-check.txt``), then its ``make env`` (everything students run:
``requirements.txt``), and prints the wall time of each and the size of ``.venv``
after each.  Installs come from the package index (or pip's cache), so those
figures depend on the network.  Goals: the first ``make check`` under 90 s.  A
script, not a test: it prints figures.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def size_mb(folder: Path) -> float:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file() and not p.is_symlink()) / 1e6


def timed(cmd: list[str], cwd: Path, env: dict | None = None) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, env=env)
    return time.perf_counter() - start


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="bench-student-env-"))
    try:
        subprocess.run(["git", "clone", "-q", str(ROOT), str(tmp / "clone")], check=True)
        env = timed(["make", "-s", "env"], tmp / "clone")
        print(f"the workbook's make env from nothing: {env:.0f} s, .venv {size_mb(tmp / 'clone' / '.venv'):.0f} MB")
        edition, cache = tmp / "edition", {**os.environ, "HMA_NOTEBOOK_CACHE": str(tmp / "cache")}
        build = [sys.executable, "tools/make_student.py", "--out", str(edition)]
        cold = timed(build, ROOT, cache)
        again = timed(build, ROOT, cache)
        print(f"make student: {cold:.0f} s with no notebook run kept (a fresh clone), {again:.0f} s again "
              "(the runs read back)")
        first = timed(["make", "-s", "check"], edition)
        small = size_mb(edition / ".venv")
        rest = timed(["make", "-s", "env"], edition)
        print(f"student edition, first make check from nothing: {first:.0f} s (goal < 90), .venv {small:.0f} MB; "
              f"make lab/submit's packages after it: {rest:.0f} s more, .venv {size_mb(edition / '.venv'):.0f} MB")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
