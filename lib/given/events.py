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
from dataclasses import dataclass

import numpy as np

from lib.given.anatomy import SIDES, get_markers, side_prefix
from lib.given.mocap import over_plate
from lib.given.plates import loaded_frames, unloaded_limit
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


#: A foot counts as on a plate when its heel or toe is over the plate and that marker is this close to it (mm).
ON_PLATE_HEIGHT = 100.0


@dataclass(frozen=True)
class PlateContact:
    """One loaded force plate: when, and by which foot.

    Attributes
    ----------
    plate : int
    first, last : int
        The first and last marker frame (0-based) with the load above the limit.
    side : {'L', 'R'} or None
        The foot on the plate: the one whose heel or toe is over the plate and near it in more than
        half of the loaded frames while the other's is not; None when the file gives no plate
        corners or no foot is clearly the one (both feet, or a foot off the plate's edge).
    share : dict of str to float
        Side -> the fraction of the loaded frames with that foot on the plate (empty without corners).
    """

    plate: int
    first: int
    last: int
    side: str | None
    share: dict


def plate_contacts(trial, share_of_weight: float = 0.05) -> tuple[list[PlateContact], str]:
    """The trial's loaded force plates, in the order they were struck, and the loading rule in words.

    A plate is loaded where its vertical load exceeds ``share_of_weight`` of body weight
    (:func:`lib.given.plates.unloaded_limit`: 20 N when the file records no body mass).

    Parameters
    ----------
    trial : Trial
        With the workbook's landmarks (``HEE``, ``TOE`` of each side) in ``trial.markers``.
    share_of_weight : float, default 0.05

    Returns
    -------
    contacts : list of PlateContact
        Empty when the trial has no plates or none is loaded.
    rule : str
    """
    limit, rule = unloaded_limit(trial.body_mass, share_of_weight)
    found = []
    for plate in trial.plates.values():
        frames = loaded_frames(plate.load, limit, trial.point_rate, trial.analog_rate)
        if frames is None:
            continue
        first, last = frames
        share, side = {}, None
        if plate.corners is not None:
            floor = float(np.mean(plate.corners[:, 2]))
            for s in SIDES:
                on = np.zeros(last - first + 1, dtype=bool)
                for name in (f"{s}HEE", f"{s}TOE"):
                    if name in trial.markers:
                        p = trial.markers[name][first:last + 1]
                        on |= over_plate(p, plate.corners) & (p[:, 2] - floor < ON_PLATE_HEIGHT)
                share[s] = float(on.mean())
            best = max(share, key=share.get)
            if share[best] > 0.5 and min(share.values()) < 0.5:
                side = best
        found.append(PlateContact(plate.number, first, last, side, share))
    return sorted(found, key=lambda c: (c.first, c.plate)), rule
