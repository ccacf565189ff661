"""One side's four segment frames at once, from the student's ``lib/segments.py`` (given).

These only call the student's ``CoordPelvis`` … ``CoordFoot``; they compute
nothing of their own.  Stacks are ``[nframes, 3, 3]`` and ``[nframes, 3]``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lib.given.anatomy import SEGMENTS


def _builders() -> dict:
    from lib import segments  # the student's file, imported when first used

    return {"pelvis": segments.CoordPelvis, "thigh": segments.CoordThigh, "shank": segments.CoordShank,
            "foot": segments.CoordFoot}


def segment_frames(markers: Mapping, side) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """All four segment frames of one side.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
    side : {'R', 'L'}

    Returns
    -------
    frames : dict
        ``'pelvis'``, ``'thigh'``, ``'shank'``, ``'foot'`` -> ``(Rg2x [nframes, 3, 3], Vg2x [nframes, 3])``.
    """
    builders = _builders()
    return {name: builders[name](markers, side)[:2] for name in SEGMENTS}


def segment_rotations(markers: Mapping, side) -> dict[str, np.ndarray]:
    """The four ``Rg2x`` of one side: ``'pelvis'`` … ``'foot'`` -> ndarray (nframes, 3, 3)."""
    return {name: R for name, (R, _) in segment_frames(markers, side).items()}
