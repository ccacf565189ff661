"""Tests of lib.segments: the HW1 frames on the course data and on synthetic markers.

``@pytest.mark.checks(<id>, ...)`` marks a test of what those checks judge, with their tolerance: only those
are in the student edition (see tests/test_rotations.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.catalogue import ATOL, ATOL_MM
from lib.given.mocap import course_file, load_trial
from lib.given.anatomy import SEGMENTS
from lib.given.limbs import segment_frames
from lib.segments import (
    CoordFoot,
    CoordG2L,
    CoordL2G,
    CoordPelvis,
    CoordShank,
    CoordThigh,
)
from tests.helpers import random_rotations

TRIALS = ["subcali.c3d", "walking.c3d", "walking_3fp.c3d"]


@pytest.fixture(scope="module")
def trials():
    return {name: load_trial(course_file(name)).markers for name in TRIALS}


@pytest.mark.checks("pelvis", "thigh", "shank", "foot")
@pytest.mark.parametrize("name", TRIALS)
@pytest.mark.parametrize("side", "RL")
def test_frames_are_right_handed_rotations(trials, name, side):
    for segment, (R, V) in segment_frames(trials[name], side).items():
        assert R.shape == (V.shape[0], 3, 3), segment
        np.testing.assert_allclose(R @ np.transpose(R, (0, 2, 1)), np.broadcast_to(np.eye(3), R.shape), atol=ATOL)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=ATOL)


@pytest.mark.checks("pelvis", "thigh", "shank", "foot")
@pytest.mark.parametrize("name", TRIALS)
@pytest.mark.parametrize("side", "RL")
def test_axes_point_as_defined(trials, name, side):
    m = trials[name]
    S = side
    frames = segment_frames(m, side)
    axis = lambda seg, k: frames[seg][0][:, :, k]  # noqa: E731
    dot = lambda a, b: np.einsum("ni,ni->n", a, b)  # noqa: E731
    right = m["RASI"] - m["LASI"]
    assert (dot(axis("pelvis", 2), right) > 0).all()  # pelvis z toward RASI
    assert (dot(axis("pelvis", 0), m[f"{S}ASI"] - m[f"{S}PSI"]) > 0).all()  # x anterior
    knee = (m[f"{S}LFC"] + m[f"{S}MFC"]) / 2
    ankle = (m[f"{S}LMA"] + m[f"{S}MMA"]) / 2
    assert (dot(axis("thigh", 1), m[f"{S}TRO"] - knee) > 0).all()  # thigh y toward the trochanter
    assert (dot(axis("shank", 1), knee - ankle) > 0).all()  # shank y toward the knee
    assert (dot(axis("foot", 0), m[f"{S}FOO"] - m[f"{S}HEE"]) > 0).all()  # foot x toward the toes
    lateral = 1 if side == "R" else -1  # z points to the subject's right on both sides
    for seg, (lat, med) in {"thigh": ("LFC", "MFC"), "shank": ("LMA", "MMA"), "foot": ("TOE", "FOO")}.items():
        assert (lateral * dot(axis(seg, 2), m[f"{S}{lat}"] - m[f"{S}{med}"]) > 0).all(), seg
    # the superior axes stay within 60 degrees of the lab's vertical (z up) in these trials
    for seg in ("pelvis", "thigh", "shank"):
        assert (axis(seg, 1)[:, 2] > 0.5).all(), seg


@pytest.mark.checks("pelvis", "thigh", "shank", "foot")
def test_origins(trials):
    m = trials["walking.c3d"]
    for build, origin in ((CoordPelvis, "LASI"), (CoordThigh, "LTRO"), (CoordShank, "LTT"), (CoordFoot, "LHEE")):
        V = build(m, "L")[1]
        np.testing.assert_allclose(V, m[origin], atol=ATOL_MM)


def test_origins_and_local_coordinates(trials):
    m = trials["walking.c3d"]
    for build, origin in ((CoordPelvis, "LASI"), (CoordThigh, "LTRO"), (CoordShank, "LTT"), (CoordFoot, "LHEE")):
        R, V, local = build(m, "left")
        np.testing.assert_array_equal(V, m[origin])
        np.testing.assert_allclose(local[origin], 0, atol=1e-9)
        for name, p in local.items():
            np.testing.assert_allclose(CoordL2G(R, V, p), m[name], atol=1e-9)
    _, _, local = CoordPelvis(m, "R")
    assert set(local) == {"RASI", "LASI", "RPSI"}


@pytest.mark.checks("pelvis", "thigh", "shank", "foot")
def test_rigid_motion_of_all_markers_moves_every_frame(trials, rng):
    m = trials["walking.c3d"]
    Q = random_rotations(rng, 1)[0]
    t = np.array([100.0, -250.0, 30.0])
    moved = {k: v @ Q.T + t for k, v in m.items()}
    for side in "RL":
        before, after = segment_frames(m, side), segment_frames(moved, side)
        for seg in SEGMENTS:
            np.testing.assert_allclose(after[seg][0], Q @ before[seg][0], atol=ATOL)
            np.testing.assert_allclose(after[seg][1], before[seg][1] @ Q.T + t, atol=ATOL_MM)


@pytest.mark.checks("g2l", "l2g")
def test_g2l_l2g_stack(rng):
    R = random_rotations(rng, 25)
    V = rng.uniform(-2000, 2000, (25, 3))
    P = rng.uniform(-2000, 2000, (25, 3))
    local = CoordG2L(R, V, P)
    np.testing.assert_allclose(local, np.stack([r.T @ (p - v) for r, v, p in zip(R, V, P)]), atol=ATOL_MM)
    np.testing.assert_allclose(CoordL2G(R, V, local), P, atol=ATOL_MM)


def test_g2l_l2g_single_and_stack(rng):
    R = random_rotations(rng, 4)
    V = rng.normal(size=(4, 3))
    P = rng.normal(size=(4, 3))
    local = CoordG2L(R, V, P)
    np.testing.assert_allclose(local, np.stack([r.T @ (p - v) for r, v, p in zip(R, V, P)]), atol=1e-14)
    np.testing.assert_allclose(CoordL2G(R, V, local), P, atol=1e-14)
    assert CoordG2L(R[0], V[0], P[0]).shape == (3,)


@pytest.mark.checks("thigh-gaps")
def test_gaps_give_nan_frames(trials):
    m = {k: v.copy() for k, v in trials["walking.c3d"].items()}
    m["RLFC"][10] = np.nan
    frames = segment_frames(m, "R")
    assert np.isnan(frames["thigh"][0][10]).all() and np.isnan(frames["thigh"][1][10]).all()
    assert np.isfinite(frames["thigh"][0][[9, 11]]).all() and np.isfinite(frames["shank"][0]).all()


def test_missing_markers_are_listed(trials):
    m = {k: v for k, v in trials["walking.c3d"].items() if k not in ("RSHA", "RTT")}
    with pytest.raises(ValueError, match=r"shank: missing marker\(s\) RTT, RSHA; available: .*LASI"):
        CoordShank(m, "R")
    with pytest.raises(ValueError, match="shank: missing"):
        segment_frames(m, "R")
    CoordShank(m | {"RTT": trials["walking.c3d"]["RTT"], "RSHA": trials["walking.c3d"]["RSHA"]}, "R")


def test_bad_side_and_shapes(trials):
    m = trials["walking.c3d"]
    with pytest.raises(ValueError, match="side: expected 'R' or 'L'"):
        CoordFoot(m, "middle")
    with pytest.raises(ValueError, match=r"marker RHEE must have shape \[nframes, 3\]"):
        CoordFoot(m | {"RHEE": np.zeros((159, 2))}, "R")
    with pytest.raises(ValueError, match="different numbers of frames"):
        CoordFoot(m | {"RHEE": m["RHEE"][:10]}, "R")
