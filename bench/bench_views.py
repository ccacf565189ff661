"""Time of one slider step of each explorer, driven through its real widgets.

Usage: ``python bench/bench_views.py [--steps N]`` (``make bench``).

A step sets a slider's value, which runs the explorer's observer: the view's
``update`` (compute) and one PNG render into the ``Image`` widget (redraw) -- the
same code that runs when a student drags the slider in JupyterLab (the browser
then only swaps the picture).  Prints mean and worst milliseconds per step over
a sweep of values; the target is < 100 ms.  A script, not a test: it prints figures.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from lib.given.events import foot_strikes
from lib.given.interactive import euler_fixed_explorer, gimbal_explorer, subject_explorer
from lib.given.mocap import course_file, load_trial
from lib.given.views3d import SubjectView


def slider(box, description: str):
    """The slider of an explorer box whose description starts with ``description``."""
    for row in box.children[:-1]:
        for w in row.children:
            if getattr(w, "description", "").startswith(description):
                return w
    raise LookupError(description)


def step_times(control, values) -> np.ndarray:
    """Milliseconds of each slider step ``control.value = v``."""
    times = []
    for v in values:
        start = time.perf_counter()
        control.value = v
        times.append((time.perf_counter() - start) * 1e3)
    return np.array(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30)
    args = parser.parse_args()
    t2 = [int(a) for a in np.linspace(-90, 90, args.steps)]
    walk = load_trial(course_file("walking.c3d"))
    cycle = tuple(foot_strikes(walk.markers, "L")[:2])
    subject = subject_explorer(SubjectView(walk.markers, walk.point_rate, cycle, walk.plate_corners))
    cases = {
        "gimbal lock explorer, t2": (slider(gimbal_explorer(), "t2"), t2),
        "Euler vs fixed explorer, t2": (slider(euler_fixed_explorer(), "t2"), t2),
        "subject in 3-D, frame": (slider(subject, "frame"),
                                  [int(f) for f in np.linspace(1, walk.n_frames - 1, args.steps)]),
    }
    print(f"one slider step = compute + redraw through the widget, {args.steps} steps each (ms)")
    for name, (control, values) in cases.items():
        t = step_times(control, values)
        verdict = "ok" if t.max() < 100 else "OVER 100 ms"
        print(f"  {name:30s} mean {t.mean():6.1f}   worst {t.max():6.1f}   {verdict}")


if __name__ == "__main__":
    main()
