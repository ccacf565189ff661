"""Lower-limb joint rotation matrices and their clinical reading.

The joint matrix is the distal segment relative to the proximal one,
``R_p2d = Rg2pᵀ Rg2d`` (e.g. the right hip ``rRp2t = rRg2pᵀ rRg2t``), a stack
``[nframes, 3, 3]``; NaN frames stay NaN.  Decomposed with the ZXY sequence,
column 0 is about z (flexion/extension), 1 about x (ab/adduction), 2 about y
(internal/external rotation), with signs by the right-hand rule in the segment
frames (:mod:`lib.segments`).  :func:`clinical_angles` maps them to the usual
clinical signs, the same for both sides.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lib.rotation_tools import mean_rotation
from lib.segments import segment_frames, side_prefix

#: joint -> (proximal segment, distal segment)
JOINTS = {"hip": ("pelvis", "thigh"), "knee": ("thigh", "shank"), "ankle": ("shank", "foot")}

#: The course's names of the six joint matrices: (side, joint) -> name.
COURSE_NAMES = {
    (side, joint): f"{side.lower()}R{prox[0]}2{dist[0]}" for side in "LR" for joint, (prox, dist) in JOINTS.items()
}

#: Clinical meaning of the positive and negative direction of each ZXY angle.
CLINICAL_LABELS = {
    "hip": (("flexion", "extension"), ("adduction", "abduction"), ("internal rot.", "external rot.")),
    "knee": (("flexion", "extension"), ("adduction (varus)", "abduction (valgus)"), ("internal rot.", "external rot.")),
    "ankle": (("dorsiflexion", "plantarflexion"), ("inversion", "eversion"), ("internal rot.", "external rot.")),
}


def relative_rotation(R_proximal: np.ndarray, R_distal: np.ndarray) -> np.ndarray:
    """``R_proximalᵀ R_distal`` frame by frame.

    Parameters
    ----------
    R_proximal, R_distal : ndarray, shape (nframes, 3, 3) or (3, 3)

    Returns
    -------
    R_p2d : ndarray, shape (nframes, 3, 3) or (3, 3)
    """
    return np.einsum("...ji,...jk->...ik", R_proximal, R_distal)


def joint_rotations(markers: Mapping, side) -> dict[str, np.ndarray]:
    """Hip, knee and ankle matrices of one side.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
    side : {'R', 'L'}

    Returns
    -------
    R : dict
        ``'hip'``, ``'knee'``, ``'ankle'`` -> ``R_p2d`` of shape (nframes, 3, 3).
    """
    return joints_from_frames(segment_frames(markers, side))


def joints_from_frames(frames: dict) -> dict[str, np.ndarray]:
    """Hip, knee and ankle matrices from one side's segment frames.

    Parameters
    ----------
    frames : dict
        From :func:`lib.segments.segment_frames`: segment -> ``(R [nframes, 3, 3], origin)``.

    Returns
    -------
    R : dict
        ``'hip'``, ``'knee'``, ``'ankle'`` -> ``R_p2d`` of shape (nframes, 3, 3).
    """
    return {joint: relative_rotation(frames[p][0], frames[d][0]) for joint, (p, d) in JOINTS.items()}


def static_joint_rotations(markers: Mapping, side) -> dict[str, np.ndarray]:
    """Joint matrices of a static trial: the mean over its valid frames, re-orthonormalised.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
        The static standing trial (one frame or several).
    side : {'R', 'L'}

    Returns
    -------
    Rs : dict
        ``'hip'``, ``'knee'``, ``'ankle'`` -> one matrix of shape (3, 3).

    Raises
    ------
    ValueError
        A joint has no frame without NaN.
    """
    return {joint: mean_rotation(R, name=f"static {side_prefix(side)} {joint}")
            for joint, R in joint_rotations(markers, side).items()}


def clinical_signs(joint: str, side) -> np.ndarray:
    """Signs that turn ZXY angles ``[z, x, y]`` into clinical angles (positive = first label).

    Knee flexion is a negative rotation about z, so the knee's z is negated.  The
    x and y axes point the same way on both sides (anterior, superior), so on the
    left a positive rotation is abduction and external rotation: left x and y are
    negated, and both sides read as in :data:`CLINICAL_LABELS`.
    """
    if joint not in JOINTS:
        raise ValueError(f"joint: expected one of {', '.join(JOINTS)}, got {joint!r}")
    z = -1.0 if joint == "knee" else 1.0
    xy = 1.0 if side_prefix(side) == "R" else -1.0
    return np.array([z, xy, xy])


def clinical_angles(theta: np.ndarray, joint: str, side) -> np.ndarray:
    """ZXY joint angles ``[nframes, 3]`` with clinical signs (see :func:`clinical_signs`)."""
    return np.asarray(theta, dtype=float) * clinical_signs(joint, side)
