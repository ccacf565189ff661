"""gimbal_lock_mask: the instructor's helper (solution-only: the student edition does not ship it)."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.rotation_tools import LOCK_TOL
from lib.rotations import Ang2Rot, gimbal_lock_mask


def test_gimbal_lock_mask_tolerance_and_single():
    R = Ang2Rot(np.array([[0.0, 89.0, 0.0], [0.0, 90.0, 0.0]]), "xyz")
    assert gimbal_lock_mask(R, "xyz").tolist() == [False, True]
    assert gimbal_lock_mask(R, "xyz", tol=np.sin(np.deg2rad(2))).tolist() == [True, True]
    assert gimbal_lock_mask(R[1], "xyz").shape == ()
    assert LOCK_TOL <= 1e-12


@pytest.mark.parametrize("seq", ["zxy", "yxy"])
def test_the_mask_finds_the_frames_at_lock(seq):
    t2 = 90.0 if seq == "zxy" else 0.0
    R = Ang2Rot(np.array([[30.0, t2, 20.0], [10.0, 40.0, 5.0], [-50.0, t2, -70.0], [0.0, t2 + 1e-6, 0.0]]), seq)
    assert gimbal_lock_mask(R, seq).tolist() == [True, False, True, False]


@pytest.mark.parametrize("seq", ["xxy", "zyy", "xy", "xyzx", "abc", ""])
def test_the_mask_rejects_bad_sequences(seq):
    with pytest.raises(ValueError, match="sequence"):
        gimbal_lock_mask(np.eye(3), seq)
