"""Gait events from marker data.

Foot strikes follow the coordinate-based rule of Zeni, Richards & Higginson
(2008, *Gait & Posture* 27:710-714): a foot strikes when its heel is farthest
in front of the pelvis, i.e. at a local maximum of the heel's position relative
to the pelvis centre along the pelvis's anterior (x) axis.  The rule needs no
force plate, so it also finds strikes off the plates.  Its authors report it
within two frames of the force-plate strike, with no systematic lead; on the
course data it comes 3-4 frames (about 30 ms) before the force plate.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lib.given.anatomy import get_markers, side_prefix
from lib.segments import CoordPelvis  # the student's


def heel_ahead_of_pelvis(markers: Mapping, side) -> np.ndarray:
    """Distance (mm) of the side's heel in front of the pelvis centre, per frame.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
        Needs RASI, LASI, RPSI, LPSI and the side's HEE.
    side : {'R', 'L'}

    Returns
    -------
    ahead : ndarray, shape (nframes,)
        ``(SHEE - pelvis centre) · x_pelvis``; NaN where a marker is missing.
    """
    S = side_prefix(side)
    rasi, lasi, rpsi, lpsi, heel = get_markers(markers, ["RASI", "LASI", "RPSI", "LPSI", f"{S}HEE"], "foot strikes")
    centre = (rasi + lasi + rpsi + lpsi) / 4
    R, _, _ = CoordPelvis(markers, S)
    return np.einsum("ni,ni->n", heel - centre, R[:, :, 0])


def foot_strikes(markers: Mapping, side) -> np.ndarray:
    """Frames of the foot strikes of one side (Zeni et al. 2008).

    A strike is a frame where the heel is in front of the pelvis centre and
    farther in front than in the frames just before and after it.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
    side : {'R', 'L'}

    Returns
    -------
    frames : ndarray of int
        0-based marker frames, ascending (strikes at the very first or last
        frame cannot be told from the data and are not reported).
    """
    d = heel_ahead_of_pelvis(markers, side)
    k = np.arange(1, d.size - 1)
    peak = (d[k] > 0) & (d[k] >= d[k - 1]) & (d[k] > d[k + 1])  # NaN compares False
    return k[peak]


def first_cycle(markers: Mapping, prefer: str = "L") -> tuple[str, int, int]:
    """The first complete gait cycle: a side with two foot strikes, ``prefer`` first.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
    prefer : {'L', 'R'}
        The side tried first (the course's figures use the left cycle).

    Returns
    -------
    side : {'L', 'R'}
    start, end : int
        The side's first two strikes (0-based frames).

    Raises
    ------
    ValueError
        Neither side has two strikes; the message gives the strikes found.
    """
    first = side_prefix(prefer)
    found = {}
    for side in (first, "R" if first == "L" else "L"):
        found[side] = foot_strikes(markers, side)
        if found[side].size >= 2:
            return side, int(found[side][0]), int(found[side][1])
    raise ValueError("no complete gait cycle: a cycle needs two strikes of one foot, found "
                     + ", ".join(f"{s} {v.tolist()}" for s, v in found.items()))


def cycle_percent(n_frames: int, start_frame: int, end_frame: int) -> np.ndarray:
    """Each frame's position in the gait cycle ``start_frame -> end_frame`` (0 to 100 %).

    Frames outside the cycle get values below 0 or above 100 (they belong to the
    neighbouring cycles), so a plot can clip to ``[0, 100]``.

    Returns
    -------
    percent : ndarray, shape (n_frames,)
    """
    if not 0 <= start_frame < end_frame:
        raise ValueError(f"expected 0 <= start_frame < end_frame, got {start_frame} and {end_frame}")
    return (np.arange(n_frames) - start_frame) * (100.0 / (end_frame - start_frame))
