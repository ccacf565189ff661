"""Test helpers: random rotations and angles at and near gimbal lock."""

from __future__ import annotations

import numpy as np


def random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniformly distributed rotation matrices, shape (n, 3, 3), from unit quaternions."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )


def lock_angles(sequence: str) -> tuple[float, ...]:
    """The singular values of t2 (degrees): ±90 for Cardan, 0 and 180 for proper Euler."""
    return (0.0, 180.0) if sequence[0] == sequence[2] else (90.0, -90.0)


#: how near gimbal lock (degrees) the checks rot2ang-near take Rot2Ang: what the edition's tests ask of it too
CHECKED_NEAREST = 1e-7


def near_lock_frames(rng: np.random.Generator, sequence: str, n_each: int = 20, nearest: float = 1e-12) -> np.ndarray:
    """Angles [m, 3] with t2 at and around gimbal lock (offsets from 1 degree down to ``nearest``, and 0)."""
    offsets = np.array([0.0, 1e-12, -1e-12, 1e-10, 1e-9, -1e-9, 1e-7, 1e-6, -1e-4, 1e-2, 1.0])
    offsets = offsets[(offsets == 0) | (np.abs(offsets) >= nearest)]
    rows = []
    for t2 in lock_angles(sequence):
        for off in offsets:
            t1 = rng.uniform(-180, 180, n_each)
            t3 = rng.uniform(-180, 180, n_each)
            rows.append(np.column_stack([t1, np.full(n_each, t2 + off), t3]))
    return np.concatenate(rows)


def course_points() -> dict:
    """What the course's points add up to (``course.toml``): ``total``, each student file's points
    (``'lib/rotations.py'`` …) and each exercise's, so no test types a total that an instructor may change."""
    from lib.given import course

    spec = course.current()
    by_file = {}
    for function, module in course.FUNCTIONS.items():
        path = module.replace(".", "/") + ".py"
        by_file[path] = by_file.get(path, 0) + spec.points.get(function, 0)
    return {"total": course.tidy(spec.graded_total), "files": {k: course.tidy(v) for k, v in by_file.items()},
            "exercises": {k: course.tidy(v) for k, v in spec.exercise_points().items()},
            "checks": len(spec.checks), "graded_checks": sum(not c.advisory for c in spec.checks)}
