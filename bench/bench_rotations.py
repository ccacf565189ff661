"""Speed of Rot2Ang and Ang2Rot against scipy's Rotation, side by side in one run.

Usage: ``python bench/bench_rotations.py [--frames N] [--repeats K]`` (``make bench``).

Prints ns/frame (best of K interleaved repeats) for sequence ``zxy`` on N seeded
random frames, the ratio to scipy, and the cost of copying the input once, a
floor for any method that reads all of it.  A script, not a test: it prints
figures and asserts only that the results agree.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.spatial.transform import Rotation

from lib.rotations import Ang2Rot, Rot2Ang


def best_ns_per_frame(funcs: dict, frames: int, repeats: int) -> dict[str, float]:
    """Best time of each callable over ``repeats`` interleaved rounds, in ns per frame."""
    best = {name: np.inf for name in funcs}
    for _ in range(repeats):
        for name, func in funcs.items():
            start = time.perf_counter()
            func()
            best[name] = min(best[name], time.perf_counter() - start)
    return {name: t / frames * 1e9 for name, t in best.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    n, seq = args.frames, "zxy"

    R = Rotation.random(n, random_state=12).as_matrix()
    theta = np.random.default_rng(12).uniform(-180, 180, (n, 3))

    # the results agree before anything is timed
    assert np.allclose(Rot2Ang(R, seq), Rotation.from_matrix(R).as_euler(seq.upper(), degrees=True), atol=1e-9)
    assert np.allclose(Ang2Rot(theta, seq), Rotation.from_euler(seq.upper(), theta, degrees=True).as_matrix(),
                       atol=1e-13)

    t = best_ns_per_frame(
        {
            "copy of Rot": R.copy,
            "Rot2Ang": lambda: Rot2Ang(R, seq),
            "scipy from_matrix.as_euler": lambda: Rotation.from_matrix(R).as_euler(seq.upper(), degrees=True),
            "Ang2Rot": lambda: Ang2Rot(theta, seq),
            "scipy from_euler.as_matrix": lambda: Rotation.from_euler(seq.upper(), theta, degrees=True).as_matrix(),
        },
        n,
        args.repeats,
    )
    print(f"sequence {seq}, {n:,} frames, best of {args.repeats} interleaved repeats (ns/frame)")
    print(f"  copy of the [n,3,3] input (floor)   {t['copy of Rot']:8.1f}")
    for ours, ref in (("Rot2Ang", "scipy from_matrix.as_euler"), ("Ang2Rot", "scipy from_euler.as_matrix")):
        print(f"  {ours:8s} {t[ours]:8.1f}   {ref:28s} {t[ref]:8.1f}   ratio {t[ours] / t[ref]:.3f}")


if __name__ == "__main__":
    main()
