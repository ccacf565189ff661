"""Given helpers for rotations: the 12 sequences, the gimbal-lock tolerance, sequence parsing, and
:func:`wrap180`, which the notebooks and the given modules use.

This module is given in the student edition, not an exercise: nothing here computes
Euler angles or a rotation matrix from angles.  The handout's functions are in
:mod:`lib.rotations` (the student's file), which imports what it needs from here;
the given modules import these helpers from here, never from a student's file.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CARDAN_SEQUENCES", "PROPER_EULER_SEQUENCES", "SEQUENCES", "LOCK_TOL", "GimbalLockWarning",
           "parse_axes", "wrap180"]

CARDAN_SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
PROPER_EULER_SEQUENCES = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
#: The 12 three-angle sequences, Cardan first.
SEQUENCES = CARDAN_SEQUENCES + PROPER_EULER_SEQUENCES

#: Default gimbal-lock tolerance on ``|cos t2|`` (Cardan) or ``|sin t2|`` (proper Euler).
#: Inside it the t3 = 0 convention applies; its rebuild error is at most about this value.
LOCK_TOL = 1e-12

AXES = "xyz"


class GimbalLockWarning(UserWarning):
    """Some frames are at gimbal lock: only the sum or difference of t1 and t3 is defined."""



# --------------------------------------------------------------------------- sequences


def parse_axes(sequence, *, three: bool) -> tuple[int, ...]:
    """Axis indices (x=0, y=1, z=2) of ``sequence``; ValueError when it is not valid."""
    if not isinstance(sequence, str):
        raise ValueError(
            f"sequence: expected a string of the letters x, y, z such as 'zxy', "
            f"got {type(sequence).__name__} {sequence!r}"
        )
    seq = sequence.lower()
    if not seq or any(ch not in AXES for ch in seq):
        raise ValueError(
            f"sequence: expected a non-empty string of the letters x, y, z such as 'zxy', "
            f"got {sequence!r}"
        )
    if three and seq not in SEQUENCES:
        raise ValueError(
            f"sequence: expected one of the 12 Euler sequences (three letters, no axis "
            f"twice in a row): {', '.join(SEQUENCES)}; got {sequence!r}"
        )
    return tuple(AXES.index(ch) for ch in seq)



# --------------------------------------------------------------------------- tools


def wrap180(angle) -> np.ndarray:
    """Angles in degrees folded into (-180, 180]: the way to compare two angles is ``wrap180(a - b)``.

    Parameters
    ----------
    angle : array_like
        Degrees, any shape (NaN stays NaN).

    Returns
    -------
    ndarray
        The same shape; ``wrap180(179.9 - (-179.9))`` is ``-0.2``, ``wrap180(-180)`` is ``180``.
    """
    return 180.0 - (180.0 - np.asarray(angle, dtype=float)) % 360.0
