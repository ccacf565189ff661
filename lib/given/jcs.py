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

:func:`draw_jcs` draws one frame's segment axes with the JCS axes (notebook 05, instructor's edition).

References: Grood, E. S., & Suntay, W. J. (1983). A joint coordinate system for the
clinical description of three-dimensional motions: application to the knee.
*Journal of Biomechanical Engineering*, 105(2), 136–144.  Wu, G., et al. (2002).
ISB recommendation on definitions of joint coordinate system of various joints
for the reporting of human joint motion—part I: ankle, hip, and spine. *Journal
of Biomechanics*, 35(4), 543–548.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from lib.given.views3d import TEXT, _detached_figure, _FramePlot

#: The whole module is the instructor's (``make student`` leaves it out): which segment axes the JCS takes and
#: that its angles are the ZXY Euler angles are question 2 (a)'s answer; ``jcs_angles`` is a ZXY ``Rot2Ang``.
__instructor_only__ = True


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


def draw_jcs(A: np.ndarray, B: np.ndarray, origin, title: str = "", length: float = 1.0) -> Figure:
    """One frame's proximal and distal segment axes (faint) and the JCS axes e1, e2, e3 (bold), in 3-D.

    Parameters
    ----------
    A, B : ndarray, shape (3, 3)
        The proximal and distal segments' orientations at that frame.
    origin : array_like, shape (3,)
        Where the axes are drawn from (e.g. the knee's centre), in the lab.
    title : str
    length : float
        Length of the drawn axes (lab units).

    Returns
    -------
    fig : matplotlib.figure.Figure
        With ``fig.alt_text``: the angle between e1 and e3 (90 deg minus the ab/adduction).
    """
    e1, e2, e3 = (v[0] for v in jcs_axes(A[np.newaxis], B[np.newaxis]))
    o = np.asarray(origin, dtype=float)
    fig = _detached_figure((6.0, 4.6), 100)
    ax = fig.add_subplot(projection="3d")
    for R, name, ls, ha in ((A, "proximal", ":", "right"), (B, "distal", "--", "left")):  # labels either side
        plot = _FramePlot(ax, tuple(f" {n} {name} " for n in "xyz"), lw=1.2, alpha=0.6, ls=ls, ha=ha)
        plot.set(R, o, 0.8 * length)
    for v, name, color, ls in ((e1, "e1 = proximal z (flexion)", "black", "-"),
                               (e2, "e2 = floating axis (ab/adduction)", "#CC79A7", "-."),
                               (e3, "e3 = distal y (rotation)", "#0072B2", "--")):
        tip = o + 1.25 * length * v
        ax.plot(*zip(o, tip), color=color, lw=3.0, ls=ls, label=name)
    between = np.degrees(np.arccos(np.clip(e1 @ e3, -1.0, 1.0)))
    # the box around what is drawn (axes tips and their labels), one scale on all three axes: no empty third
    ends = np.vstack([o, *(o + 0.9 * length * R[:, k] for R in (A, B) for k in range(3)),
                      *(o + 1.25 * length * v for v in (e1, e2, e3))])
    low, high = ends.min(axis=0) - 0.1 * length, ends.max(axis=0) + 0.1 * length
    for setter, lo, hi in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), low, high):
        setter(lo, hi)
    ax.set_box_aspect(high - low, zoom=1.25)
    ax.set_axis_off()
    ax.view_init(elev=15, azim=30)
    ax.set_title(title, fontsize=TEXT)
    fig.subplots_adjust(left=0.0, right=1.0, top=0.95, bottom=0.17)
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=TEXT, frameon=False)
    fig.alt_text = (f"{title}: in 3-D, the proximal segment's axes (dotted) and the distal segment's (dashed), and "
                    f"the joint coordinate system: e1 the proximal z, e3 the distal y, and the floating axis e2 "
                    f"normal to both; e1 and e3 are {between:.1f} deg apart (90 deg minus the ab/adduction).")
    return fig
