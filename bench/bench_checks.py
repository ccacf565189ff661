"""Time of the student's self-check: ``check(name)`` per function, and ``make check`` as a whole.

Usage: ``python bench/bench_checks.py [--repeat N]`` (``make bench``).

``check(name)`` is timed as a notebook cell runs it (the check data already
loaded by an earlier cell; the first call of a kernel also reads it, timed on
its own).  ``make check`` is timed as a fresh process, ``python -m
lib.given.selfcheck``, start-up included.  The goal is < 2 s per function.
A script, not a test: it prints figures.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from lib.given import selfcheck
from lib.given.catalogue import FUNCTIONS

ROOT = Path(__file__).resolve().parents[1]


def timed(func) -> float:
    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        func()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    first = timed(selfcheck.public_checks)
    print(f"check(...): reading the check data once per kernel {first * 1e3:6.0f} ms")
    print(f"check(name) per function, median of {args.repeat} (goal < 2 s):")
    for name in FUNCTIONS:
        times = [timed(lambda: selfcheck.check(name)) for _ in range(args.repeat)]
        t = statistics.median(times)
        print(f"  {name:23s} {t * 1e3:7.0f} ms   {'ok' if max(times) < 2 else 'OVER 2 s'}")
    walls = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "lib.given.selfcheck"], cwd=ROOT, check=True, capture_output=True,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
        walls.append(time.perf_counter() - start)
    print(f"make check (python -m lib.given.selfcheck, a fresh process): median {statistics.median(walls):.2f} s")
    from lib.given.catalogue import PUBLIC

    sizes = {suffix: PUBLIC.with_suffix(suffix).stat().st_size for suffix in (".json", ".npz")}
    print("public check data (lib/given/checkdata/): " + ", ".join(f"{k} {v / 2**20:.2f} MiB" for k, v in sizes.items())
          + f", {sum(sizes.values()) / 2**20:.2f} MiB in all")


if __name__ == "__main__":
    main()
