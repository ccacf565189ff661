"""Tests of lib.rotations: the handout's functions against their contract and scipy.

A test marked ``@pytest.mark.checks(<id>, ...)`` tests what those checks of the grader judge, with the
checks' tolerance (:data:`lib.given.catalogue.ATOL`), on inputs of its own; only these are in the
student edition (``tools/contract.py``).  The others test the reference solution's own promises
(its messages, warnings, precision and conventions beyond the checks) and stay in the workbook.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import sympy as sp
from scipy.spatial.transform import Rotation

from lib.given.catalogue import ATOL, NEAR_LOCK
from lib.given.rotation_tools import (
    CARDAN_SEQUENCES,
    LOCK_TOL,
    PROPER_EULER_SEQUENCES,
    SEQUENCES,
    GimbalLockWarning,
)
from lib.rotations import (
    Ang2Rot,
    JointAngOffset,
    Rot2Ang,
    RotAngConvert,
    RotAngConvFix,
    RotFormula,
)
from tests.helpers import CHECKED_NEAREST, near_lock_frames, random_rotations

TOL = 1e-12  # the reference's rebuild tolerance (the checks accept ATOL)


def elemental(axis: str, deg: float) -> np.ndarray:
    """The handout's Rx, Ry, Rz, written out independently of the library."""
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def rebuild(theta, seq):
    """Matrices of Euler angles, by scipy (a test of Rot2Ang does not depend on the Ang2Rot beside it)."""
    return Rotation.from_euler(seq.upper(), np.asarray(theta, float), degrees=True).as_matrix()


def lock_key(theta, seq):
    """|cos t2| (Cardan) or |sin t2| (proper Euler) of angles, signed: the handout's branch has it > 0."""
    t2 = np.deg2rad(theta[:, 1])
    return np.cos(t2) if seq in CARDAN_SEQUENCES else np.sin(t2)


def quiet_rot2ang(R, seq, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GimbalLockWarning)
        return Rot2Ang(R, seq, **kw)


# ----------------------------------------------------------------- RotFormula


def test_sequence_lists():
    assert len(SEQUENCES) == 12 == len(set(SEQUENCES))
    assert all(s[0] != s[2] for s in CARDAN_SEQUENCES)
    assert all(s[0] == s[2] for s in PROPER_EULER_SEQUENCES)


@pytest.mark.checks("formula-zxy")
def test_rotformula_zxy_matches_handout():
    t1, t2, t3 = sp.symbols("t1 t2 t3")
    c, s = sp.cos, sp.sin
    handout = sp.Matrix([
        [c(t1) * c(t3) - s(t1) * s(t2) * s(t3), -c(t2) * s(t1), c(t1) * s(t3) + c(t3) * s(t1) * s(t2)],
        [c(t3) * s(t1) + c(t1) * s(t2) * s(t3), c(t1) * c(t2), s(t1) * s(t3) - c(t1) * c(t3) * s(t2)],
        [-c(t2) * s(t3), s(t2), c(t2) * c(t3)],
    ])
    assert sp.simplify(RotFormula("zxy") - handout) == sp.zeros(3, 3)


@pytest.mark.checks("formula-yxy")
def test_rotformula_yxy_matches_handout():
    t1, t2, t3 = sp.symbols("t1 t2 t3")
    c, s = sp.cos, sp.sin
    handout = sp.Matrix([
        [c(t1) * c(t3) - c(t2) * s(t1) * s(t3), s(t1) * s(t2), c(t1) * s(t3) + c(t2) * c(t3) * s(t1)],
        [s(t2) * s(t3), c(t2), -c(t3) * s(t2)],
        [-c(t3) * s(t1) - c(t1) * c(t2) * s(t3), c(t1) * s(t2), c(t1) * c(t2) * c(t3) - s(t1) * s(t3)],
    ])
    assert sp.simplify(RotFormula("yxy") - handout) == sp.zeros(3, 3)


@pytest.mark.checks("formula-12", "formula-any")
@pytest.mark.parametrize("seq", SEQUENCES + ("x", "xyzx", "zzy", "yxzyx"))
def test_rotformula_equals_numeric_product(seq, rng):
    R = RotFormula(seq)
    symbols = sp.symbols(f"t1:{len(seq) + 1}")
    assert R.free_symbols == set(symbols)
    f = sp.lambdify(symbols, R, "numpy")
    for _ in range(5):
        deg = rng.uniform(-180, 180, len(seq))
        expected = np.eye(3)
        for axis, a in zip(seq, deg):
            expected = expected @ elemental(axis, a)
        np.testing.assert_allclose(f(*np.deg2rad(deg)), expected, atol=ATOL)


@pytest.mark.parametrize("bad", ["", "xya", "x y", 3, None, ["z", "x", "y"]])
def test_rotformula_rejects_bad_sequence(bad):
    with pytest.raises(ValueError, match="sequence"):
        RotFormula(bad)


# ----------------------------------------------------------------- Ang2Rot


@pytest.mark.checks("ang2rot-12")
@pytest.mark.parametrize("seq", SEQUENCES)
def test_ang2rot_definition_and_scipy(seq, rng):
    theta = rng.uniform(-180, 180, (50, 3))
    R = Ang2Rot(theta, seq)
    assert R.shape == (50, 3, 3)
    by_hand = np.stack([elemental(seq[0], a) @ elemental(seq[1], b) @ elemental(seq[2], c) for a, b, c in theta])
    np.testing.assert_allclose(R, by_hand, atol=ATOL)
    # scipy: upper-case letters = intrinsic (rotating) axes, active rotations
    np.testing.assert_allclose(R, rebuild(theta, seq), atol=ATOL)
    wide = rng.uniform(-720, 720, (20, 3))  # angles beyond one turn are angles too
    np.testing.assert_allclose(Ang2Rot(wide, seq), rebuild(wide, seq), atol=ATOL)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_ang2rot_is_exact(seq, rng):
    theta = rng.uniform(-180, 180, (50, 3))
    np.testing.assert_allclose(Ang2Rot(theta, seq), rebuild(theta, seq), atol=1e-14)


def test_ang2rot_single_radians_uppercase():
    theta = np.array([30.0, -45.0, 60.0])
    R = Ang2Rot(theta, "ZXY")
    assert R.shape == (3, 3)
    np.testing.assert_allclose(Ang2Rot(np.deg2rad(theta), "zxy", degrees=False), R, atol=1e-15)
    np.testing.assert_allclose(R, elemental("z", 30) @ elemental("x", -45) @ elemental("y", 60), atol=1e-15)


@pytest.mark.checks("ang2rot-gaps")
def test_ang2rot_nan_frames_stay_nan():
    theta = np.array([[10.0, 20.0, 30.0], [np.nan, 0.0, 0.0], [1.0, 2.0, 3.0]])
    R = Ang2Rot(theta, "zxy")
    assert np.isnan(R[1]).all()
    assert np.isfinite(R[[0, 2]]).all()


@pytest.mark.parametrize(
    "theta, match",
    [
        (np.zeros((4, 2)), r"shape \[nframes, 3\].*\[4, 2\]"),
        (np.zeros((2, 3, 3)), r"\[2, 3, 3\]"),
        (np.zeros(4), r"\[4\]"),
        ([[1.0, np.inf, 0.0]], "infinite"),
        ("abc", "array of numbers"),
    ],
)
def test_ang2rot_bad_theta(theta, match):
    with pytest.raises(ValueError, match=match):
        Ang2Rot(theta, "zxy")


@pytest.mark.parametrize("seq", ["xxy", "zyy", "xy", "xyzx", "abc", ""])
def test_three_angle_functions_reject_bad_sequences(seq):
    for call in (lambda: Ang2Rot(np.zeros(3), seq), lambda: Rot2Ang(np.eye(3), seq),
                 lambda: RotAngConvFix(np.zeros((2, 3)), seq)):
        with pytest.raises(ValueError, match="sequence"):
            call()


# ----------------------------------------------------------------- Rot2Ang


@pytest.mark.checks("rot2ang-12", "rot2ang-branch")
@pytest.mark.parametrize("seq", SEQUENCES)
def test_rot2ang_rebuilds_random_rotations_on_the_handouts_branch(seq, rng):
    R = random_rotations(rng, 2000)
    theta = Rot2Ang(R, seq)
    assert theta.shape == (2000, 3)
    assert np.abs(rebuild(theta, seq) - R).max() <= ATOL
    key = lock_key(theta, seq)
    assert (key[np.abs(key) > NEAR_LOCK] > 0).all()  # solution 1 (off gimbal lock, where both are one)


@pytest.mark.parametrize("seq", SEQUENCES)
@pytest.mark.parametrize("solution", [1, 2])
def test_rot2ang_round_trip_random(seq, solution, rng):
    R = random_rotations(rng, 2000)
    theta = Rot2Ang(R, seq, solution=solution)
    assert theta.shape == (2000, 3)
    assert np.abs(Ang2Rot(theta, seq) - R).max() <= TOL
    assert (theta > -180).all() and (theta <= 180).all()
    t2 = np.deg2rad(theta[:, 1])
    key = np.cos(t2) if seq in CARDAN_SEQUENCES else np.sin(t2)
    assert (key > 0).all() if solution == 1 else (key < 0).all()


@pytest.mark.parametrize("seq", SEQUENCES)
def test_rot2ang_agrees_with_scipy(seq, rng):
    R = random_rotations(rng, 1000)
    ref = Rotation.from_matrix(R).as_euler(seq.upper(), degrees=True)
    diff = (Rot2Ang(R, seq) - ref + 180) % 360 - 180  # same branch as scipy; wrap ±180
    assert np.abs(diff).max() < 1e-9


@pytest.mark.parametrize("seq", SEQUENCES)
def test_rot2ang_solutions_are_related(seq, rng):
    R = random_rotations(rng, 500)
    a, b = Rot2Ang(R, seq, solution=1), Rot2Ang(R, seq, solution=2)
    wrap = lambda x: (x + 180) % 360 - 180  # noqa: E731
    np.testing.assert_allclose(wrap(b[:, [0, 2]] - a[:, [0, 2]] - 180), 0, atol=1e-9)
    expected_t2 = 180 - a[:, 1] if seq in CARDAN_SEQUENCES else -a[:, 1]
    np.testing.assert_allclose(wrap(b[:, 1] - expected_t2), 0, atol=1e-9)


@pytest.mark.checks("rot2ang-near", "rot2ang-lock")
@pytest.mark.parametrize("seq", SEQUENCES)
def test_rot2ang_rebuilds_at_and_near_gimbal_lock(seq, rng):
    """As near gimbal lock as the checks go (the reference's exactness nearer still: the test after this)."""
    angles = near_lock_frames(rng, seq, nearest=CHECKED_NEAREST)
    R = rebuild(angles, seq)
    theta = quiet_rot2ang(R, seq)
    err = np.abs(rebuild(theta, seq) - R).max(axis=(1, 2))
    assert err.max() <= ATOL, f"worst rebuild error {err.max():.2e}"


@pytest.mark.parametrize("seq", SEQUENCES)
@pytest.mark.parametrize("solution", [1, 2])
def test_rot2ang_exact_at_and_near_gimbal_lock(seq, solution, rng):
    angles = near_lock_frames(rng, seq)
    R = Ang2Rot(angles, seq)
    theta = quiet_rot2ang(R, seq, solution=solution)
    err = np.abs(Ang2Rot(theta, seq) - R).max(axis=(1, 2))
    assert err.max() <= TOL, f"worst rebuild error {err.max():.2e}"


def test_naive_formula_fails_near_lock_where_ours_does_not(rng):
    """The reason for the algorithm: asin + three independent atan2 loses the matrix."""
    angles = np.column_stack([rng.uniform(-180, 180, 200), np.full(200, 90 - 1e-9), rng.uniform(-180, 180, 200)])
    R = Ang2Rot(angles, "zxy")
    t2 = np.arcsin(np.clip(R[:, 2, 1], -1, 1))
    t1 = np.arctan2(-R[:, 0, 1], R[:, 1, 1])
    t3 = np.arctan2(-R[:, 2, 0], R[:, 2, 2])
    naive = np.rad2deg(np.column_stack([t1, t2, t3]))
    assert np.abs(Ang2Rot(naive, "zxy") - R).max() > 10 * TOL
    assert np.abs(Ang2Rot(Rot2Ang(R, "zxy"), "zxy") - R).max() <= TOL


@pytest.mark.parametrize("seq", ["zxy", "yxy"])
def test_gimbal_lock_convention_and_single_warning(seq, rng):
    t2 = 90.0 if seq == "zxy" else 0.0
    angles = np.array([[30.0, t2, 20.0], [10.0, 40.0, 5.0], [-50.0, t2, -70.0], [0.0, t2 + 1e-6, 0.0]])
    R = Ang2Rot(angles, seq)
    with pytest.warns(GimbalLockWarning, match=r"2 of 4 frame\(s\) at gimbal lock for '%s'" % seq) as rec:
        theta = Rot2Ang(R, seq)
    assert len([w for w in rec if issubclass(w.category, GimbalLockWarning)]) == 1
    locked = np.array([True, False, True, False])  # the frames built at t2 = lock
    assert (theta[locked, 2] == 0).all()  # t3 = 0 by convention
    # zxy at +90: R = Rz(t1 + t3) Rx(90); yxy at 0: R = Ry(t1 + t3)
    np.testing.assert_allclose(theta[locked, 0], angles[locked, 0] + angles[locked, 2], atol=1e-9)
    np.testing.assert_allclose(theta[locked, 1], t2, atol=1e-9)
    assert np.abs(Ang2Rot(theta, seq) - R).max() <= TOL


def test_no_warning_away_from_lock(rng):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Rot2Ang(Ang2Rot(np.array([[10.0, 45.0, 10.0]]), "zxy"), "zxy")


@pytest.mark.checks("rot2ang-gaps")
def test_rot2ang_nan_frames_give_nan_angles(rng):
    R = random_rotations(rng, 6)
    R[2] = np.nan
    R[4, 0, 0] = np.nan  # an element the zxy angles do not read: the frame is still a gap
    theta = Rot2Ang(R, "zxy")
    assert np.isnan(theta[[2, 4]]).all()
    good = [0, 1, 3, 5]
    np.testing.assert_allclose(rebuild(theta[good], "zxy"), R[good], atol=ATOL)


def test_rot2ang_single_and_radians(rng):
    R = random_rotations(rng, 1)[0]
    theta = Rot2Ang(R, "zxy")
    assert theta.shape == (3,)
    np.testing.assert_allclose(Rot2Ang(R, "zxy", degrees=False), np.deg2rad(theta), atol=1e-15)


def test_rot2ang_range_includes_180_not_minus_180():
    R = Ang2Rot(np.array([[180.0, 0.0, 0.0]]), "zxy")
    assert Rot2Ang(R, "zxy")[0, 0] == 180.0


def test_rot2ang_bad_shape():
    with pytest.raises(ValueError, match=r"\[nframes, 3, 3\].*\[4, 3\]"):
        Rot2Ang(np.zeros((4, 3)), "zxy")
    with pytest.raises(ValueError, match=r"\[2, 2, 3, 3\]"):
        Rot2Ang(np.zeros((2, 2, 3, 3)), "zxy")


def test_rot2ang_not_orthonormal(rng):
    R = random_rotations(rng, 5)
    R[3] *= 1.01
    with pytest.raises(ValueError, match=r"1 of 5 frame\(s\) are not orthonormal; first is frame 3"):
        Rot2Ang(R, "zxy")
    R[3] /= 1.01
    R[3, 0, 0] += 1e-7  # within the documented tolerance
    Rot2Ang(R, "zxy")
    with pytest.raises(ValueError, match="not orthonormal"):
        Rot2Ang(R, "zxy", ortho_tol=1e-9)


def test_rot2ang_reflection(rng):
    R = random_rotations(rng, 3)
    R[1, :, 2] *= -1
    with pytest.raises(ValueError, match=r"det = −1.*frame 1"):
        Rot2Ang(R, "zxy")


def test_rot2ang_bad_solution():
    with pytest.raises(ValueError, match="solution: expected 1 or 2, got 3"):
        Rot2Ang(np.eye(3), "zxy", solution=3)


# ----------------------------------------------------------------- RotAngConvert / RotAngConvFix


@pytest.mark.checks("convert-m2a", "convert-a2m", "convert-twice")
@pytest.mark.parametrize("seq", SEQUENCES)
def test_convert_matrices_to_angles_and_back(seq, rng):
    R = random_rotations(rng, 300)
    theta = RotAngConvert(R, seq)
    np.testing.assert_allclose(rebuild(theta, seq), R, atol=ATOL)
    np.testing.assert_allclose(RotAngConvert(theta, seq), rebuild(theta, seq), atol=ATOL)
    np.testing.assert_allclose(RotAngConvert(RotAngConvert(R, seq), seq), R, atol=ATOL)


@pytest.mark.checks("fix-m2a", "fix-a2m")
@pytest.mark.parametrize("seq", SEQUENCES)
def test_fixed_matrices_to_angles_and_back(seq, rng):
    R = random_rotations(rng, 300)
    fixed = RotAngConvFix(R, seq)
    np.testing.assert_allclose(Rotation.from_euler(seq, fixed, degrees=True).as_matrix(), R, atol=ATOL)
    np.testing.assert_allclose(RotAngConvFix(RotAngConvFix(R, seq), seq), R, atol=ATOL)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_convert_round_trips(seq, rng):
    R = random_rotations(rng, 300)
    np.testing.assert_allclose(RotAngConvert(RotAngConvert(R, seq), seq), R, atol=TOL)
    np.testing.assert_allclose(RotAngConvFix(RotAngConvFix(R, seq), seq), R, atol=TOL)


@pytest.mark.checks("fix-a2m")
@pytest.mark.parametrize("seq", SEQUENCES)
def test_fixed_angles_definition_and_scipy(seq, rng):
    theta = rng.uniform(-180, 180, (40, 3))
    R = RotAngConvFix(theta, seq)
    a, b, c = seq
    by_hand = np.stack([elemental(c, t3) @ elemental(b, t2) @ elemental(a, t1) for t1, t2, t3 in theta])
    np.testing.assert_allclose(R, by_hand, atol=ATOL)
    # scipy: lower-case letters = extrinsic (fixed) axes
    np.testing.assert_allclose(R, Rotation.from_euler(seq, theta, degrees=True).as_matrix(), atol=ATOL)


@pytest.mark.checks("convert-twice")
def test_handout_identity_1_convert_twice(rng):
    rRp2t = random_rotations(rng, 100)
    back = RotAngConvert(RotAngConvert(rRp2t, "zxy"), "zxy")
    assert np.abs(back - rRp2t).max() <= ATOL


def test_handout_identity_2_transpose_reverses_and_negates(rng):
    rRp2t = random_rotations(rng, 100)
    rRt2p = np.transpose(rRp2t, (0, 2, 1))
    zxy = RotAngConvert(rRp2t, "zxy")  # columns z, x, y
    yxz = RotAngConvert(rRt2p, "yxz")  # columns y, x, z
    np.testing.assert_allclose(yxz[:, ::-1], -zxy, atol=1e-9)  # by axis: z, x, y


def test_handout_identity_3_euler_equals_fixed_reversed(rng):
    rRg2t = random_rotations(rng, 100)
    euler = RotAngConvert(rRg2t, "zxy")  # z, x, y
    fixed = RotAngConvFix(rRg2t, "yxz")  # y, x, z
    np.testing.assert_allclose(fixed[:, ::-1], euler, atol=1e-9)


@pytest.mark.checks("convert-three", "fix-three")
def test_convert_three_frames_of_angles_are_angles(rng):
    for theta in (rng.uniform(-90, 90, (3, 3)), np.eye(3)):  # three frames, not a matrix (the identity too)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a [3, 3] that is also a rotation may be warned about: not graded
            out, fixed = RotAngConvert(theta, "zxy"), RotAngConvFix(theta, "yxz")
        np.testing.assert_allclose(out, rebuild(theta, "zxy"), atol=ATOL)
        np.testing.assert_allclose(fixed, Rotation.from_euler("yxz", theta, degrees=True).as_matrix(), atol=ATOL)


def test_convert_warns_when_3x3_is_also_a_rotation(rng):
    R = random_rotations(rng, 1)[0]
    with pytest.warns(UserWarning, match=r"read as three frames of angles.*kind='matrix'"):
        out = RotAngConvert(R, "zxy")
    assert out.shape == (3, 3, 3)
    assert RotAngConvert(R, "zxy", kind="matrix").shape == (3,)
    assert RotAngConvert(R[np.newaxis], "zxy").shape == (1, 3)
    with pytest.warns(UserWarning, match="RotAngConvFix"):
        RotAngConvFix(R, "zxy")
    np.testing.assert_allclose(RotAngConvFix(R, "zxy", kind="matrix"), RotAngConvFix(R[None], "zxy")[0])


def test_convert_single_frame_of_angles():
    assert RotAngConvert(np.array([1.0, 2.0, 3.0]), "zxy").shape == (3, 3)
    assert RotAngConvFix(np.array([1.0, 2.0, 3.0]), "zxy").shape == (3, 3)


@pytest.mark.parametrize("bad", [np.zeros((4, 4)), np.zeros((2, 3, 4)), np.zeros(5), np.zeros((1, 1, 3, 3))])
def test_convert_rejects_other_shapes(bad):
    for func in (RotAngConvert, RotAngConvFix):
        with pytest.raises(ValueError, match=r"\[nframes, 3, 3\] or angles \[nframes, 3\]"):
            func(bad, "zxy")


def test_convert_bad_kind():
    with pytest.raises(ValueError, match="kind"):
        RotAngConvert(np.zeros((2, 3)), "zxy", kind="quaternion")


# ----------------------------------------------------------------- JointAngOffset


@pytest.mark.checks("offset-rc1", "offset-rc2")
def test_joint_ang_offset_both_methods(rng):
    Rs = random_rotations(rng, 1)[0]
    Rd = random_rotations(rng, 20)
    Rc1 = JointAngOffset(Rs, Rd)
    Rc2 = JointAngOffset(Rs, Rd, method=2)
    assert Rc1.shape == Rc2.shape == (20, 3, 3)
    np.testing.assert_allclose(Rc1, np.stack([Rs.T @ r for r in Rd]), atol=ATOL)
    np.testing.assert_allclose(Rc2, np.stack([r @ Rs.T for r in Rd]), atol=ATOL)
    np.testing.assert_allclose(JointAngOffset(Rs, Rs[None]), np.eye(3)[None], atol=ATOL)
    assert np.abs(Rc1 - Rc2).max() > 1e-3  # they differ in general


@pytest.mark.checks("offset-gaps")
def test_joint_ang_offset_keeps_nan_frames(rng):
    Rs = random_rotations(rng, 1)[0]
    Rd = random_rotations(rng, 3)
    Rd[1] = np.nan
    out = JointAngOffset(Rs, Rd)
    assert np.isnan(out[1]).all()
    np.testing.assert_allclose(out[[0, 2]], Rs.T @ Rd[[0, 2]], atol=ATOL)


def test_joint_ang_offset_errors(rng):
    Rs = random_rotations(rng, 1)[0]
    Rd = random_rotations(rng, 3)
    with pytest.raises(ValueError, match="method"):
        JointAngOffset(Rs, Rd, method=3)
    with pytest.raises(ValueError, match=r"Rs: expected one static matrix of shape \[3, 3\]"):
        JointAngOffset(Rd, Rd)
    with pytest.raises(ValueError, match="Rs: .*not orthonormal"):
        JointAngOffset(2 * Rs, Rd)
    with pytest.raises(ValueError, match="Rs: the static matrix holds NaN"):
        JointAngOffset(np.full((3, 3), np.nan), Rd)
    with pytest.raises(ValueError, match=r"Rd: expected rotation matrices of shape"):
        JointAngOffset(Rs, np.zeros((3, 4)))


def test_wrap180_folds_differences_into_the_half_open_turn():
    from lib.given.rotation_tools import wrap180

    assert wrap180(179.9 - (-179.9)) == pytest.approx(-0.2)
    assert wrap180(-180.0) == 180.0 and wrap180(180.0) == 180.0 and wrap180(540.0) == 180.0
    assert np.isnan(wrap180([np.nan, 10.0])).tolist() == [True, False]
