"""Tests of lib.given.checks: the shared validation and its messages."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.checks import ORTHO_TOL, angle_stack, check_rotations, is_rotation_matrix, matrix_stack, rotation_defects
from tests.helpers import random_rotations


def test_matrix_stack_shapes():
    R, single = matrix_stack(np.eye(3))
    assert R.shape == (1, 3, 3) and single
    R, single = matrix_stack(np.zeros((5, 3, 3)))
    assert R.shape == (5, 3, 3) and not single
    with pytest.raises(ValueError, match=r"Rd: expected .*\[nframes, 3, 3\].*got an array of shape \[3\]"):
        matrix_stack(np.zeros(3), "Rd")


def test_angle_stack_shapes_and_values():
    a, single = angle_stack([1, 2, 3])
    assert a.shape == (1, 3) and single and a.dtype == np.float64
    with pytest.raises(ValueError, match="array of numbers"):
        angle_stack([["a", "b", "c"]])
    with pytest.raises(ValueError, match=r"1 frame\(s\) hold infinite"):
        angle_stack([[0, 0, 0], [0, -np.inf, 0]])


def test_rotation_defects_match_definition(rng):
    n = 20_000  # more than one block
    R = random_rotations(rng, n) * rng.uniform(0.9, 1.1, (n, 1, 1))
    err, det = rotation_defects(R)
    ref_err = np.abs(R @ np.transpose(R, (0, 2, 1)) - np.eye(3)).max(axis=(1, 2))
    np.testing.assert_allclose(err, ref_err, atol=1e-14)
    np.testing.assert_allclose(det, np.linalg.det(R), atol=1e-13)


def test_check_rotations_accepts_nan_gaps(rng):
    """A gap (a NaN frame) is accepted as a gap, and hides no bad frame after it."""
    R = random_rotations(rng, 4)
    R[1] = np.nan
    assert check_rotations(R) is None  # accepted
    err, det = rotation_defects(R)
    assert np.isnan(err[1]) and np.isnan(det[1]) and (err[[0, 2, 3]] <= ORTHO_TOL).all()
    R[3] *= 1.01
    with pytest.raises(ValueError, match=r"1 of 4 frame\(s\) are not orthonormal; first is frame 3"):
        check_rotations(R)


def test_check_rotations_messages(rng):
    R = random_rotations(rng, 4)
    R[2, 0, 1] += 10 * ORTHO_TOL
    with pytest.raises(ValueError, match=r"Rot: .*1 of 4 frame\(s\) are not orthonormal; first is frame 2"):
        check_rotations(R)
    R = random_rotations(rng, 4)
    R[0] = -R[0]
    with pytest.raises(ValueError, match=r"det = −1"):
        check_rotations(R, "Rs")


def test_is_rotation_matrix(rng):
    R = random_rotations(rng, 1)[0]
    assert is_rotation_matrix(R)
    assert not is_rotation_matrix(-R)
    assert not is_rotation_matrix(R * 1.01)
    assert not is_rotation_matrix(np.full((3, 3), np.nan))
    assert not is_rotation_matrix(np.eye(4))
    assert not is_rotation_matrix([["a"] * 3] * 3)
