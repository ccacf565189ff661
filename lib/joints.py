"""The six lower-limb joint matrices, the static ones, and where offset removal changes an angle most.

The student's file for 習題二 and 習題三 (beside ``lib/rotations.py`` and
``lib/segments.py``).  A joint matrix is the distal segment's orientation relative
to the proximal one, ``R_p2d`` (the course's ``lRp2t``, ``rRt2s``, ``lRs2f``, …),
for the joints of :data:`lib.given.anatomy.JOINTS`: hip = pelvis → thigh,
knee = thigh → shank, ankle = shank → foot.  Segment matrices ``Rg2x`` have the
segment's unit axes as columns in global coordinates (``lib/segments.py``).
Stacks are ``[nframes, 3, 3]`` (first axis = time); a frame that is NaN in an
input stays NaN in the result, and the other frames are untouched.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lib.given.anatomy import JOINTS, SEGMENTS
from lib.given.checks import check_rotations, matrix_stack

#: The student edition (``make student``) keeps these functions' signatures and docstrings
#: and replaces their bodies.
__exercises__ = ("joint_rotations", "static_joint_rotations", "largest_difference")
__solution_only__ = ("_mean_rotation",)


def _segment_stacks(Rg2: Mapping, func: str) -> dict[str, np.ndarray]:
    """The four segment stacks checked: present, ``[nframes, 3, 3]``, one length."""
    if not isinstance(Rg2, Mapping):
        raise ValueError(f"{func}: expected a dict of segment matrices {', '.join(SEGMENTS)}, "
                         f"got {type(Rg2).__name__}")
    missing = [s for s in SEGMENTS if s not in Rg2]
    if missing:
        raise ValueError(f"{func}: missing segment(s) {', '.join(missing)}; got {', '.join(map(str, Rg2)) or 'none'}")
    stacks = {s: matrix_stack(Rg2[s], f"{func}: {s}")[0] for s in SEGMENTS}
    lengths = {len(R) for R in stacks.values()}
    if len(lengths) > 1:
        raise ValueError(f"{func}: the segments have different numbers of frames "
                         + ", ".join(f"{s} {len(R)}" for s, R in stacks.items()))
    return stacks


def joint_rotations(Rg2: Mapping) -> dict[str, np.ndarray]:
    """The hip, knee and ankle matrices of one side.

    Parameters
    ----------
    Rg2 : mapping of str to ndarray, shape (nframes, 3, 3)
        ``'pelvis'``, ``'thigh'``, ``'shank'``, ``'foot'`` -> that segment's ``Rg2x``
        (e.g. from :func:`lib.given.limbs.segment_rotations`).

    Returns
    -------
    R : dict
        ``'hip'``, ``'knee'``, ``'ankle'`` -> ``R_p2d`` of shape (nframes, 3, 3).

    Raises
    ------
    ValueError
        A segment is missing, not ``[nframes, 3, 3]``, or the segments differ in length.
    """
    stacks = _segment_stacks(Rg2, "joint_rotations")
    return {joint: np.einsum("fji,fjk->fik", stacks[p], stacks[d]) for joint, (p, d) in JOINTS.items()}


def static_joint_rotations(Rg2: Mapping) -> dict[str, np.ndarray]:
    """The joint matrices ``Rs`` of a static standing trial, one matrix per joint.

    Parameters
    ----------
    Rg2 : mapping of str to ndarray, shape (nframes, 3, 3)
        The static trial's segment matrices, as for :func:`joint_rotations`
        (one frame or several; frames with NaN do not count).

    Returns
    -------
    Rs : dict
        ``'hip'``, ``'knee'``, ``'ankle'`` -> a rotation matrix of shape (3, 3): the
        joint's matrix in the static trial (with several frames, their mean,
        re-orthonormalised to the nearest rotation).

    Raises
    ------
    ValueError
        As :func:`joint_rotations`, or a joint has no frame without NaN.
    """
    return {joint: _mean_rotation(R, f"static {joint}") for joint, R in joint_rotations(Rg2).items()}


def _mean_rotation(R: np.ndarray, name: str) -> np.ndarray:
    """The rotation closest to the mean of the frames of ``R`` [nframes, 3, 3] without NaN (chordal L2 mean): the
    element-wise mean projected back onto the rotations with an SVD, ``U diag(1, 1, det(U Vᵀ)) Vᵀ``."""
    valid = ~np.isnan(R).any(axis=(1, 2))
    if not valid.any():
        raise ValueError(f"{name}: no valid frame to average ({R.shape[0]} frame(s), all holding NaN)")
    check_rotations(R[valid], name)
    U, _, Vt = np.linalg.svd(R[valid].mean(axis=0))
    return U @ np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))]) @ Vt


def largest_difference(before, after, within=None) -> tuple[int, float]:
    """The frame where two curves differ most, and the signed difference there.

    Parameters
    ----------
    before, after : array_like, shape (nframes,)
        One angle (degrees) without and with the offset removed.
    within : array_like of bool, shape (nframes,), optional
        The frames to consider (default: all).  Frames that are NaN in either curve never count.

    Returns
    -------
    frame : int
        The index (into the full ``nframes``) of the largest ``|after - before|``;
        the first such frame on a tie.
    difference : float
        ``after - before`` at that frame (with its sign).

    Raises
    ------
    ValueError
        The curves are not 1-D of one length, ``within`` does not match, or no frame counts.
    """
    b, a = (np.asarray(x, dtype=float) for x in (before, after))
    if b.ndim != 1 or b.shape != a.shape:
        raise ValueError(f"largest_difference: expected two curves of shape (nframes,), got {list(b.shape)} "
                         f"and {list(a.shape)}")
    size = np.abs(a - b)
    if within is not None:
        mask = np.asarray(within)
        if mask.shape != b.shape or mask.dtype != bool:
            raise ValueError(f"largest_difference: within must be a bool array of shape {list(b.shape)}, "
                             f"got {mask.dtype} {list(mask.shape)}")
        size = np.where(mask, size, np.nan)
    if np.isnan(size).all():
        raise ValueError("largest_difference: no frame to compare (every frame is NaN or outside `within`)")
    k = int(np.nanargmax(size))
    return k, float(a[k] - b[k])
