"""A synthetic subject: markers of the course's set built from known segment frames (instructor's tool).

The public checks of every quantity the handout asks for (joint matrices, their
angles, ``Rs``, ``Rc1``/``Rc2``, segment frames) run on this subject, never on the
homework's own trial: the public data that ships with the student edition is
then no answer key (a student who returns the public expected results learns
nothing about ``walking.c3d`` or ``subcali.c3d``).  The hidden checks may use the
course's trial; they never ship.

How the subject is made
-----------------------
Each segment has a rigid pose per frame, ``P_global = Rg2x @ p_local + o``: the
pelvis moves along the lab's +x at walking speed with small tilt, obliquity and
rotation; the thigh, shank and foot hang from the hip, knee and ankle centres and
turn by gait-like ZXY joint angles (the left leg half a cycle later).  Each
marker of the course's set sits at a fixed place in its segment's coordinates
(the right side's places mirrored through z for the left), displaced by a few
millimetres of seeded "placement" error, and every frame carries a little seeded
measurement noise.  The marker-based frames of ``lib/segments.py`` are then close
to, not equal to, the generating frames, as with real markers; the checks'
expected results are computed from the markers by the reference solution.

Everything is drawn from one :class:`numpy.random.Generator` passed in, so the
subject follows the public seed of ``course.toml``.  Lab axes: x forward, z up
(the course's trial walks along -y instead: nothing of its geometry is reused).
"""

from __future__ import annotations

import numpy as np

#: ZXY angles (degrees, the workbook's signs for the right side) of each joint over one gait cycle, as
#: (mean, [(amplitude, phase in cycles), ...] per harmonic) per column; the left side's x and y are negated.
GAIT = {
    "hip": [(12.0, [(22.0, 0.02), (4.0, 0.3)]), (1.0, [(5.0, 0.15)]), (-3.0, [(5.0, 0.6)])],
    "knee": [(-28.0, [(-23.0, 0.72), (8.0, 0.13)]), (0.5, [(2.5, 0.7)]), (-2.0, [(6.0, 0.55)])],
    "ankle": [(0.0, [(9.0, 0.45), (5.0, 0.8)]), (3.0, [(4.0, 0.35)]), (-4.0, [(4.0, 0.1)])],
    "pelvis": [(4.0, [(2.0, 0.25)]), (0.0, [(4.0, 0.0)]), (0.0, [(5.0, 0.5)])],
}
#: The static trial's posture: ZXY angles (degrees) per joint, standing.
STANDING = {"hip": (6.0, 2.0, -4.0), "knee": (-4.0, 1.0, 3.0), "ankle": (3.0, 2.5, -6.0), "pelvis": (5.0, 0.0, 1.5)}

#: Joint centres (mm): the hips in pelvis coordinates (right side; z mirrored on the left), the knee in the
#: thigh's and the ankle in the shank's.
HIP, KNEE, ANKLE = np.array([-45.0, -80.0, 85.0]), np.array([0.0, -410.0, 0.0]), np.array([0.0, -390.0, 0.0])

#: Each marker's place in its segment (right side; z is lateral there and is mirrored on the left), mm.
#: The pelvis's origin is between the ASISs, the thigh's at the hip centre, the shank's at the knee
#: centre and the foot's at the ankle centre.
PLACES = {
    "pelvis": {"ASI": (0.0, 0.0, 120.0), "PSI": (-155.0, 25.0, 45.0)},
    "thigh": {"TRO": (-5.0, -55.0, 75.0), "LFC": (0.0, -410.0, 48.0), "MFC": (-5.0, -410.0, -44.0)},
    "shank": {"TT": (38.0, -55.0, 6.0), "SHA": (-12.0, -65.0, 42.0), "LMA": (-12.0, -390.0, 37.0),
              "MMA": (6.0, -380.0, -34.0)},
    "foot": {"HEE": (-55.0, -45.0, 0.0), "FOO": (150.0, -62.0, -33.0), "TOE": (128.0, -66.0, 38.0)},
}


def _elemental(axis: int, radians: np.ndarray) -> np.ndarray:
    """R_axis(t) per frame, [nframes, 3, 3] (the handout's Rx, Ry, Rz)."""
    c, s = np.cos(radians), np.sin(radians)
    u, v = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros((len(radians), 3, 3))
    R[:, axis, axis] = 1.0
    R[:, u, u], R[:, u, v], R[:, v, u], R[:, v, v] = c, -s, s, c
    return R


def zxy(degrees: np.ndarray) -> np.ndarray:
    """R_z(t1) R_x(t2) R_y(t3) per frame from ZXY angles ``[nframes, 3]`` in degrees."""
    t = np.deg2rad(np.asarray(degrees, dtype=float))
    return _elemental(2, t[:, 0]) @ _elemental(0, t[:, 1]) @ _elemental(1, t[:, 2])


def _curve(spec, phase: np.ndarray) -> np.ndarray:
    mean, harmonics = spec
    return mean + sum(a * np.sin(2 * np.pi * (k + 1) * (phase - p)) for k, (a, p) in enumerate(harmonics))


#: Lab axes of the pelvis at rest: anterior = lab +x, superior = lab +z, right = lab -y.
_HEADING = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_MIRROR = {"R": np.array([1.0, 1.0, 1.0]), "L": np.array([1.0, 1.0, -1.0])}
_SIGNS = {"R": np.array([1.0, 1.0, 1.0]), "L": np.array([1.0, -1.0, -1.0])}


def _jitter(rng: np.random.Generator, perturb: float = 1.0) -> np.ndarray:
    """Small per-subject changes of the curves' angles (degrees)."""
    return rng.normal(0.0, perturb, 3)


def _markers(rng: np.random.Generator, angles: dict, pelvis_angles: np.ndarray, origin: np.ndarray,
             noise_mm: float, placement: dict) -> dict[str, np.ndarray]:
    n = len(origin)
    pelvis = _HEADING @ zxy(pelvis_angles)
    markers = {}
    for side in "RL":
        mirror = _MIRROR[side]
        thigh = pelvis @ zxy(angles[side]["hip"])
        shank = thigh @ zxy(angles[side]["knee"])
        foot = shank @ zxy(angles[side]["ankle"])
        hip = origin + np.einsum("fij,j->fi", pelvis, HIP * mirror)
        knee = hip + np.einsum("fij,j->fi", thigh, KNEE)
        ankle = knee + np.einsum("fij,j->fi", shank, ANKLE)
        poses = {"pelvis": (pelvis, origin), "thigh": (thigh, hip), "shank": (shank, knee), "foot": (foot, ankle)}
        for segment, places in PLACES.items():
            R, o = poses[segment]
            for name, place in places.items():
                local = np.asarray(place) * mirror + placement[side + name]
                markers[side + name] = o + np.einsum("fij,j->fi", R, local) + rng.normal(0.0, noise_mm, (n, 3))
    return markers


def _placement(rng: np.random.Generator, mm: float = 3.0) -> dict[str, np.ndarray]:
    return {side + name: rng.normal(0.0, mm, 3) for side in "RL" for places in PLACES.values() for name in places}


def subject(rng: np.random.Generator, nframes: int = 60, noise_mm: float = 0.3, static_frames: int = 1):
    """A walking trial and a static standing trial of one synthetic subject.

    Parameters
    ----------
    rng : numpy.random.Generator
        Every random choice (the curves' small changes, the markers' placement, the noise).
    nframes : int
        Frames of the walk: one gait cycle of the right leg, from its foot strike.
    noise_mm : float
        Standard deviation of each marker coordinate's noise (mm).
    static_frames : int
        Frames of the static trial (the same posture, each with its own noise).

    Returns
    -------
    walk, static : dict of str to ndarray, shape (nframes, 3) and (static_frames, 3)
        Marker name (the course's, ``RASI`` … ``LTOE``) -> lab coordinates (mm).
    """
    placement = _placement(rng)
    phase = np.arange(nframes) / nframes
    angles = {}
    for side, shift in (("R", 0.0), ("L", 0.5)):
        angles[side] = {joint: np.column_stack([_curve(spec, phase - shift) for spec in GAIT[joint]])
                        * _SIGNS[side] + _jitter(rng) for joint in ("hip", "knee", "ankle")}
    pelvis_angles = np.column_stack([_curve(spec, phase) for spec in GAIT["pelvis"]])
    speed = rng.uniform(1000.0, 1300.0)  # mm per cycle-second: a cycle of about 1.1 s
    origin = np.column_stack([speed * 1.1 * phase + rng.uniform(-500, 500), np.full(nframes, rng.uniform(-200, 200)),
                              930.0 + 18.0 * np.sin(4 * np.pi * phase)])
    walk = _markers(rng, angles, pelvis_angles, origin, noise_mm, placement)
    stand = {side: {joint: np.tile(np.asarray(STANDING[joint]) * _SIGNS[side] + _jitter(rng, 0.5),
                                   (static_frames, 1)) for joint in ("hip", "knee", "ankle")} for side in "RL"}
    pelvis_stand = np.tile(STANDING["pelvis"], (static_frames, 1))
    origin_stand = np.tile([rng.uniform(-300, 300), rng.uniform(-300, 300), 915.0], (static_frames, 1))
    static = _markers(rng, stand, pelvis_stand, origin_stand, noise_mm, placement)
    return walk, static
