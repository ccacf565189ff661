"""The course's names of sides, segments and joints, and what their ZXY angles mean clinically (given).

Segment frames (built by the student's ``lib/segments.py``) are right-handed with
x anterior, y superior, z to the subject's right, on both sides.  A joint matrix
``R_p2d`` is the distal segment relative to the proximal one; decomposed with the
ZXY sequence, column 0 is about z (flexion/extension), 1 about x (ab/adduction),
2 about y (internal/external rotation), signs by the right-hand rule in the
segment frames.  :func:`clinical_angles` maps them to the usual clinical signs,
the same for both sides.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

SIDES = ("L", "R")
SEGMENTS = ("pelvis", "thigh", "shank", "foot")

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


def side_prefix(side) -> str:
    """``'R'`` or ``'L'`` from ``'R'``, ``'r'``, ``'right'``, ``'L'``, ``'l'``, ``'left'``."""
    key = str(side).strip().lower()
    if key in ("r", "right"):
        return "R"
    if key in ("l", "left"):
        return "L"
    raise ValueError(f"side: expected 'R' or 'L' (or 'right'/'left'), got {side!r}")


def get_markers(Pcoord: Mapping, names, segment: str) -> list[np.ndarray]:
    """The named markers as float arrays ``[nframes, 3]``, or a ValueError listing what is missing.

    Parameters
    ----------
    Pcoord : mapping of str to array_like, shape (nframes, 3)
    names : sequence of str
    segment : str
        What the markers are for (used in the message).
    """
    missing = list(dict.fromkeys(n for n in names if n not in Pcoord))  # each named once
    if missing:
        raise ValueError(
            f"{segment}: missing marker(s) {', '.join(missing)}; available: {', '.join(sorted(Pcoord)) or 'none'} "
            f"(a trial with another marker set: load_trial(path, markerset='plugin-gait') builds these names)"
        )
    arrays = []
    for name in names:
        a = np.asarray(Pcoord[name], dtype=float)
        if a.ndim == 1:
            a = a[np.newaxis]
        if a.ndim != 2 or a.shape[1] != 3:
            raise ValueError(f"{segment}: marker {name} must have shape [nframes, 3], got {list(np.shape(Pcoord[name]))}")
        arrays.append(a)
    frames = {a.shape[0] for a in arrays}
    if len(frames) > 1:
        raise ValueError(f"{segment}: markers {', '.join(names)} have different numbers of frames {sorted(frames)}")
    return arrays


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
