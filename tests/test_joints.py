"""Tests of lib.joints (the student's: joint matrices, static averages) and lib.given.anatomy (clinical signs)."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.anatomy import COURSE_NAMES, JOINTS, SEGMENTS, clinical_angles, clinical_signs
from lib.given.limbs import segment_rotations
from lib.given.mocap import course_file, load_trial
from lib.joints import joint_rotations, static_joint_rotations
from lib.rotations import Ang2Rot, Rot2Ang
from lib.segments import CoordFoot, CoordPelvis, CoordShank, CoordThigh
from tests.helpers import random_rotations

BUILDERS = {"pelvis": CoordPelvis, "thigh": CoordThigh, "shank": CoordShank, "foot": CoordFoot}


@pytest.fixture(scope="module")
def static():
    return load_trial(course_file("subcali.c3d")).markers


def place_segments(static, side, frames: dict[str, tuple[np.ndarray, np.ndarray]]):
    """Markers of rigid segments: each segment's static markers (in its own frame) moved to (R, V)."""
    markers = {}
    for segment, build in BUILDERS.items():
        _, _, local = build(static, side)
        R, V = frames[segment]
        for name, p in local.items():
            if name not in markers:  # RASI/LASI serve both pelvis frames: place them once
                markers[name] = np.einsum("nij,nj->ni", R, np.broadcast_to(p, V.shape)) + V
    return markers


@pytest.mark.parametrize("side", "RL")
def test_known_joint_angles_come_back(static, side, rng):
    n = 50
    hip = np.column_stack([rng.uniform(-20, 60, n), rng.uniform(-20, 20, n), rng.uniform(-30, 30, n)])
    knee = np.column_stack([rng.uniform(-70, 5, n), rng.uniform(-10, 10, n), rng.uniform(-20, 20, n)])
    ankle = np.column_stack([rng.uniform(-30, 20, n), rng.uniform(-15, 15, n), rng.uniform(-20, 20, n)])
    R_pelvis = random_rotations(rng, n)
    R_thigh = R_pelvis @ Ang2Rot(hip, "zxy")
    R_shank = R_thigh @ Ang2Rot(knee, "zxy")
    R_foot = R_shank @ Ang2Rot(ankle, "zxy")
    origins = {seg: rng.uniform(-500, 1500, (n, 3)) for seg in BUILDERS}
    frames = {"pelvis": (R_pelvis, origins["pelvis"]), "thigh": (R_thigh, origins["thigh"]),
              "shank": (R_shank, origins["shank"]), "foot": (R_foot, origins["foot"])}
    markers = place_segments(static, side, frames)
    got = joint_rotations(segment_rotations(markers, side))
    for joint, angles in (("hip", hip), ("knee", knee), ("ankle", ankle)):
        np.testing.assert_allclose(Rot2Ang(got[joint], "zxy"), angles, atol=1e-9, err_msg=joint)


def test_joint_matrix_definition(rng):
    Rg2 = {s: random_rotations(rng, 5) for s in SEGMENTS}
    got = joint_rotations(Rg2)
    for joint, (p, d) in JOINTS.items():
        np.testing.assert_allclose(got[joint], np.transpose(Rg2[p], (0, 2, 1)) @ Rg2[d], atol=1e-15)
    one = joint_rotations({s: R[0] for s, R in Rg2.items()})  # one frame [3, 3] is a stack of one
    assert one["knee"].shape == (1, 3, 3)


@pytest.mark.parametrize("bad, match", [
    ("not a dict", "expected a dict of segment matrices"),
    ({"pelvis": np.eye(3)}, "missing segment"),
    ({s: np.zeros((4, 3)) for s in SEGMENTS}, "shape"),
])
def test_joint_rotations_refuses(bad, match):
    with pytest.raises(ValueError, match=match):
        joint_rotations(bad)
    with pytest.raises(ValueError, match="different numbers of frames"):
        joint_rotations({s: np.tile(np.eye(3), (3 if s == "foot" else 2, 1, 1)) for s in SEGMENTS})


def test_walking_joint_matrices_and_gaps():
    markers = load_trial(course_file("walking.c3d")).markers
    for side in "RL":
        R = joint_rotations(segment_rotations(markers, side))
        assert set(R) == set(JOINTS) and all(r.shape == (159, 3, 3) for r in R.values())
    gappy = dict(markers)
    gappy["LTT"] = markers["LTT"].copy()
    gappy["LTT"][[5, 6]] = np.nan
    R = joint_rotations(segment_rotations(gappy, "L"))
    assert np.isnan(R["knee"][[5, 6]]).all() and np.isnan(R["ankle"][[5, 6]]).all()
    assert np.isfinite(R["hip"]).all() and np.isfinite(R["knee"][[4, 7]]).all()
    theta = Rot2Ang(R["knee"], "zxy")
    assert np.isnan(theta[[5, 6]]).all() and np.isfinite(np.delete(theta, [5, 6], axis=0)).all()


def test_static_joint_rotations(static, rng):
    for side in "RL":
        one = static_joint_rotations(segment_rotations(static, side))
        direct = joint_rotations(segment_rotations(static, side))
        for joint in JOINTS:
            assert one[joint].shape == (3, 3)
            np.testing.assert_allclose(one[joint], direct[joint][0], atol=1e-12)
    # several noisy static frames (and one gap): the mean stays a rotation near the truth
    noisy = {k: v + rng.normal(0, 0.5, (20, 3)) for k, v in static.items()}
    noisy["RHEE"][3] = np.nan
    Rs = static_joint_rotations(segment_rotations(noisy, "R"))
    truth = static_joint_rotations(segment_rotations(static, "R"))
    for joint in JOINTS:
        np.testing.assert_allclose(Rs[joint] @ Rs[joint].T, np.eye(3), atol=1e-12)
        assert np.linalg.det(Rs[joint]) == pytest.approx(1.0)
        assert np.abs(Rs[joint] - truth[joint]).max() < 0.02
    with pytest.raises(ValueError, match="static ankle: no valid frame"):
        static_joint_rotations(segment_rotations(noisy | {"RHEE": np.full((20, 3), np.nan)}, "R"))


def test_clinical_signs_and_names():
    assert clinical_signs("hip", "R").tolist() == [1, 1, 1]
    assert clinical_signs("knee", "L").tolist() == [-1, -1, -1]
    assert clinical_signs("ankle", "left").tolist() == [1, -1, -1]
    np.testing.assert_array_equal(clinical_angles([[10.0, 2.0, -3.0]], "knee", "R"), [[-10.0, 2.0, -3.0]])
    with pytest.raises(ValueError, match="joint"):
        clinical_signs("elbow", "R")
    assert COURSE_NAMES[("L", "hip")] == "lRp2t" and COURSE_NAMES[("R", "ankle")] == "rRs2f"
    assert sorted(COURSE_NAMES.values()) == sorted(["lRp2t", "rRp2t", "lRt2s", "rRt2s", "lRs2f", "rRs2f"])


def test_walking_gait_pattern_is_physiological():
    """Clinical angles of subject A's cycle fall in the textbook ranges of level walking."""
    markers = load_trial(course_file("walking.c3d")).markers
    for side in "RL":
        R = joint_rotations(segment_rotations(markers, side))
        flexion = {j: clinical_angles(Rot2Ang(R[j], "zxy"), j, side)[:, 0] for j in JOINTS}
        assert 45 < flexion["knee"].max() < 75 and flexion["knee"].min() < 15
        assert 30 < np.ptp(flexion["hip"]) < 60
        assert 15 < np.ptp(flexion["ankle"]) < 50


def test_the_mean_of_static_frames_is_the_rotation_nearest_their_mean(rng):
    """static_joint_rotations' averaging (the reference's helper, not in the student edition): the mean of the
    frames without NaN, projected back onto the rotations."""
    from lib.joints import _mean_rotation

    R0 = random_rotations(rng, 1)[0]
    stack = R0 @ Ang2Rot(rng.normal(0, 2, (30, 3)), "zxy")
    stack[4] = np.nan
    M = _mean_rotation(stack, "static hip")
    np.testing.assert_allclose(M @ M.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(M) == pytest.approx(1)
    assert np.abs(Rot2Ang(R0.T @ M, "zxy")).max() < 2
    np.testing.assert_allclose(_mean_rotation(R0[np.newaxis], "one frame"), R0, atol=1e-14)
    with pytest.raises(ValueError, match="static hip: no valid frame"):
        _mean_rotation(np.full((3, 3, 3), np.nan), "static hip")
