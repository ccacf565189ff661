"""Given helpers for rotations: the 12 sequences, the gimbal-lock tolerance, sequence parsing, and two tools
the notebooks and the given modules use (:func:`wrap180`, :func:`mean_rotation`).

This module is given in the student edition, not an exercise: nothing here computes
Euler angles or a rotation matrix from angles.  The handout's functions are in
:mod:`lib.rotations` (the student's file), which imports what it needs from here;
the given modules import these helpers from here, never from a student's file.
"""

from __future__ import annotations

import numpy as np

from lib.given.checks import check_rotations, matrix_stack

__all__ = ["CARDAN_SEQUENCES", "PROPER_EULER_SEQUENCES", "SEQUENCES", "LOCK_TOL", "GimbalLockWarning",
           "parse_axes", "wrap180", "nearest_rotation", "mean_rotation"]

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


def nearest_rotation(R) -> np.ndarray:
    """The rotation nearest to each ``[3, 3]`` of a stack (polar decomposition), ``U diag(1, 1, det(U Vᵀ)) Vᵀ``.

    Parameters
    ----------
    R : array_like, shape (nframes, 3, 3)
        Near-rotations (e.g. axes rounded in a file, or a mean of rotations); a frame with NaN stays NaN.

    Returns
    -------
    R : ndarray, shape (nframes, 3, 3)
    """
    R = np.asarray(R, dtype=float)
    out = np.full_like(R, np.nan)
    ok = np.isfinite(R).all(axis=(1, 2))
    U, _, Vt = np.linalg.svd(R[ok])
    D = np.ones((ok.sum(), 3))
    D[:, 2] = np.sign(np.linalg.det(U @ Vt))
    out[ok] = (U * D[:, None, :]) @ Vt
    return out


def mean_rotation(Rot, *, name: str = "Rot") -> np.ndarray:
    """The rotation closest to the mean of a stack (chordal L2 mean).

    The element-wise mean of the frames without NaN is projected back onto the
    rotations with an SVD, ``U diag(1, 1, det(U Vᵀ)) Vᵀ``.

    Parameters
    ----------
    Rot : array_like, shape (nframes, 3, 3) or (3, 3)
    name : str
        Used in error messages.

    Returns
    -------
    R : ndarray, shape (3, 3)

    Raises
    ------
    ValueError
        No frame without NaN; a frame that is not a rotation.
    """
    R, _ = matrix_stack(Rot, name)
    valid = ~np.isnan(R).any(axis=(1, 2))
    if not valid.any():
        raise ValueError(f"{name}: no valid frame to average ({R.shape[0]} frame(s), all holding NaN)")
    check_rotations(R[valid], name)
    return nearest_rotation(R[valid].mean(axis=0)[np.newaxis])[0]
