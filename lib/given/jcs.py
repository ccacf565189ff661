"""The joint coordinate system (JCS) of Grood & Suntay (1983), from the segments' axes themselves.

For a joint whose proximal segment has the orientation ``A`` and whose distal
segment has ``B`` (``[nframes, 3, 3]``, columns = the segment's x, y, z axes in
the lab, :mod:`lib.segments`), the JCS axes are

* ``e1`` = the proximal segment's z axis, ``A e_z`` (flexion/extension);
* ``e3`` = the distal segment's y axis, ``B e_y`` (internal/external rotation);
* ``e2`` = ``e3 × e1 / |e3 × e1|``, the *floating* axis, normal to both (ab/adduction).

:func:`jcs_axes` gives the three axes; the angles about them (the instructor's
``jcs_angles``, not in the student edition: it is a ZXY ``Rot2Ang``) equal the ZXY
Euler angles of ``R = Aᵀ B``, as notebook 05 checks on every frame of the walk.

References: Grood, E. S., & Suntay, W. J. (1983). A joint coordinate system for the
clinical description of three-dimensional motions: application to the knee.
*Journal of Biomechanical Engineering*, 105(2), 136–144.  Wu, G., et al. (2002).
ISB recommendation on definitions of joint coordinate system of various joints
for the reporting of human joint motion—part I: ankle, hip, and spine. *Journal
of Biomechanics*, 35(4), 543–548.
"""

from __future__ import annotations

import numpy as np

__solution_only__ = ("jcs_angles",)  # a ZXY Rot2Ang from the axes: not in the student edition


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("ni,ni->n", u, v)


def jcs_axes(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The JCS axes ``e1, e2, e3`` (each ``[nframes, 3]``, unit vectors in the lab).

    Parameters
    ----------
    A, B : ndarray, shape (nframes, 3, 3)
        Orientations of the proximal and distal segments (columns: x, y, z).

    Raises
    ------
    ValueError
        ``A`` and ``B`` are not two stacks of the same ``[nframes, 3, 3]`` shape.
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if A.ndim != 3 or A.shape[1:] != (3, 3) or A.shape != B.shape:
        raise ValueError(f"jcs_axes: expected two [nframes, 3, 3] stacks of one shape, got {A.shape} and {B.shape}")
    e1, e3 = A[:, :, 2], B[:, :, 1]
    floating = np.cross(e3, e1)
    return e1, floating / np.linalg.norm(floating, axis=1, keepdims=True), e3


def jcs_angles(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Angles about the JCS axes, from dot products of the axes (no matrix entry is read).

    Flexion ``atan2(e2·A e_y, e2·A e_x)`` (the floating axis turned about ``e1`` from
    the proximal x), ab/adduction ``atan2(e3·e1, e3·(e1 × e2))`` (about ``e2``), and
    rotation ``atan2(e2·B e_z, e2·B e_x)`` (the distal x turned about ``e3`` from the
    floating axis): the ZXY Euler angles of ``R = Aᵀ B`` (same signs; right-hand rule in
    the segment frames; ``lib.given.anatomy.clinical_angles`` maps both to clinical signs).
    Returns the three angles ``[nframes, 3]`` in degrees: about ``e1``, ``e2``, ``e3``.

    Parameters
    ----------
    A, B : ndarray, shape (nframes, 3, 3)
        Orientations of the proximal and distal segments.
    """
    e1, e2, e3 = jcs_axes(A, B)
    flexion = np.arctan2(_dot(e2, A[:, :, 1]), _dot(e2, A[:, :, 0]))
    adduction = np.arctan2(_dot(e3, e1), _dot(e3, np.cross(e1, e2)))
    rotation = np.arctan2(_dot(e2, B[:, :, 2]), _dot(e2, B[:, :, 0]))
    return np.degrees(np.column_stack([flexion, adduction, rotation]))
