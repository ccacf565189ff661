"""Lower-limb segment coordinate systems of the course (the "HW1" definitions).

Every segment frame is right-handed with **x anterior, y superior (proximal),
z to the subject's right**, on the left side too.  ``Rg2x`` (global to segment
x) has the segment's unit axes as its **columns**, in global coordinates, so
``P_global = Rg2x @ P_local + Vg2x``.  Stacks are ``[nframes, 3, 3]`` and
``[nframes, 3]``.  Markers are given as a mapping name -> ``[nframes, 3]`` (mm);
``S`` below is the side's prefix (``R`` or ``L``).

================  ===========  ===================================================
segment           origin       axes
================  ===========  ===================================================
pelvis            SASI         z = unit(RASI - LASI); y = unit(z x (SASI - SPSI)); x = y x z
thigh             STRO         z = ±unit(SLFC - SMFC); x = unit((STRO - SLFC) x z); y = z x x
shank             STT          x = ±unit((SSHA - SMMA) x (SLMA - SMMA)); z = unit(x x (STT - (SLMA + SMMA)/2)); y = z x x
foot              SHEE         x = unit((SFOO + STOE)/2 - SHEE); y = ±unit(x x (SFOO - STOE)); z = x x y
================  ===========  ===================================================

``±`` is ``+`` for the right side and ``-`` for the left: z points to the
subject's right, which is lateral on the right side and medial on the left.
(This is the course's "right: RLFC - RMFC, left: LMFC - LLFC" written once.)
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lib.given.anatomy import get_markers, side_prefix

#: The student edition (``make student``) keeps these functions' signatures and docstrings
#: and replaces their bodies (they are the students' HW1 functions).
__exercises__ = ("CoordPelvis", "CoordThigh", "CoordShank", "CoordFoot", "CoordG2L", "CoordL2G")
__solution_only__ = ()

#: +1 where the subject's right (+z) is lateral, -1 where it is medial.
_LATERAL = {"R": 1.0, "L": -1.0}


def _unit(v: np.ndarray) -> np.ndarray:
    """Rows of ``v`` scaled to unit length; zero-length rows become NaN (no direction)."""
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm > 0, v / norm, np.nan)


def _segment(axes, origin, names, markers):
    """(Rg2x, Vg2x, markers in local coordinates) from the three axes and the origin.

    ``names``/``markers``: the segment's markers as :func:`get_markers` returned them.
    A frame where any of them is missing is missing as a whole (all of R, the
    origin and the local coordinates are NaN there).
    """
    R = np.stack(axes, axis=-1)  # columns x, y, z
    gaps = np.zeros(R.shape[0], dtype=bool)
    for m in markers:
        gaps |= np.isnan(m).any(axis=1)
    origin = origin.copy()
    R[gaps] = np.nan
    origin[gaps] = np.nan
    local = {name: CoordG2L(R, origin, m) for name, m in zip(names, markers)}
    return R, origin, local


def CoordPelvis(Pcoord: Mapping, side):
    """Pelvis frame of one side (origin at that side's ASIS).

    Parameters
    ----------
    Pcoord : mapping of str to ndarray, shape (nframes, 3)
        Needs RASI, LASI and the side's PSI.
    side : {'R', 'L'}

    Returns
    -------
    Rg2p : ndarray, shape (nframes, 3, 3)
    Vg2p : ndarray, shape (nframes, 3)
    local : dict of str to ndarray, shape (nframes, 3)
        The markers used, in pelvis coordinates.
    """
    S = side_prefix(side)
    names = ["RASI", "LASI", f"{S}ASI", f"{S}PSI"]
    markers = get_markers(Pcoord, names, "pelvis")
    rasi, lasi, asi, psi = markers
    z = _unit(rasi - lasi)
    y = _unit(np.cross(z, asi - psi))
    x = np.cross(y, z)
    return _segment((x, y, z), asi, names, markers)


def CoordThigh(Pcoord: Mapping, side):
    """Thigh frame (origin at the greater trochanter).

    Parameters
    ----------
    Pcoord : mapping of str to ndarray, shape (nframes, 3)
        Needs STRO, SLFC, SMFC.
    side : {'R', 'L'}

    Returns
    -------
    Rg2t : ndarray, shape (nframes, 3, 3)
    Vg2t : ndarray, shape (nframes, 3)
    local : dict of str to ndarray, shape (nframes, 3)
    """
    S = side_prefix(side)
    names = [f"{S}TRO", f"{S}LFC", f"{S}MFC"]
    markers = get_markers(Pcoord, names, "thigh")
    tro, lfc, mfc = markers
    z = _LATERAL[S] * _unit(lfc - mfc)
    x = _unit(np.cross(tro - lfc, z))
    y = np.cross(z, x)
    return _segment((x, y, z), tro, names, markers)


def CoordShank(Pcoord: Mapping, side):
    """Shank frame (origin at the tibial tuberosity).

    Parameters
    ----------
    Pcoord : mapping of str to ndarray, shape (nframes, 3)
        Needs STT, SSHA, SLMA, SMMA.
    side : {'R', 'L'}

    Returns
    -------
    Rg2s : ndarray, shape (nframes, 3, 3)
    Vg2s : ndarray, shape (nframes, 3)
    local : dict of str to ndarray, shape (nframes, 3)
    """
    S = side_prefix(side)
    names = [f"{S}TT", f"{S}SHA", f"{S}LMA", f"{S}MMA"]
    markers = get_markers(Pcoord, names, "shank")
    tt, sha, lma, mma = markers
    x = _LATERAL[S] * _unit(np.cross(sha - mma, lma - mma))
    z = _unit(np.cross(x, tt - (lma + mma) / 2))
    y = np.cross(z, x)
    return _segment((x, y, z), tt, names, markers)


def CoordFoot(Pcoord: Mapping, side):
    """Foot frame (origin at the heel).

    Parameters
    ----------
    Pcoord : mapping of str to ndarray, shape (nframes, 3)
        Needs SHEE, SFOO, STOE.
    side : {'R', 'L'}

    Returns
    -------
    Rg2f : ndarray, shape (nframes, 3, 3)
    Vg2f : ndarray, shape (nframes, 3)
    local : dict of str to ndarray, shape (nframes, 3)
    """
    S = side_prefix(side)
    names = [f"{S}HEE", f"{S}FOO", f"{S}TOE"]
    markers = get_markers(Pcoord, names, "foot")
    hee, foo, toe = markers
    x = _unit((foo + toe) / 2 - hee)
    y = _LATERAL[S] * _unit(np.cross(x, foo - toe))
    z = np.cross(x, y)
    return _segment((x, y, z), hee, names, markers)


def CoordG2L(Rg2l, Vg2l, P_global) -> np.ndarray:
    """Global to local coordinates: ``P_local = Rg2lᵀ (P_global - Vg2l)``.

    Parameters
    ----------
    Rg2l : array_like, shape (nframes, 3, 3) or (3, 3)
    Vg2l : array_like, shape (nframes, 3) or (3,)
    P_global : array_like, shape (nframes, 3) or (3,)

    Returns
    -------
    P_local : ndarray, shape (nframes, 3) or (3,)
    """
    R, V, P = (np.asarray(a, dtype=float) for a in (Rg2l, Vg2l, P_global))
    return np.einsum("...ji,...j->...i", R, P - V)


def CoordL2G(Rg2l, Vg2l, P_local) -> np.ndarray:
    """Local to global coordinates: ``P_global = Rg2l P_local + Vg2l``.

    Parameters
    ----------
    Rg2l : array_like, shape (nframes, 3, 3) or (3, 3)
    Vg2l : array_like, shape (nframes, 3) or (3,)
    P_local : array_like, shape (nframes, 3) or (3,)

    Returns
    -------
    P_global : ndarray, shape (nframes, 3) or (3,)
    """
    R, V, P = (np.asarray(a, dtype=float) for a in (Rg2l, Vg2l, P_local))
    return np.einsum("...ij,...j->...i", R, P) + V
