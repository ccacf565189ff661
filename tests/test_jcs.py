"""The joint coordinate system from the axes (lib/given/jcs.py) equals the ZXY decomposition; a tilted axis leaks."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.jcs import jcs_angles, jcs_axes
from lib.rotations import Ang2Rot, Rot2Ang
from lib.given.sensitivity import leak


def random_frames(rng, n):
    return Ang2Rot(rng.uniform(-180, 180, (n, 3)), "zxy")


def test_jcs_angles_are_the_zxy_angles(rng):
    A, B = random_frames(rng, 200), random_frames(rng, 200)
    zxy = Rot2Ang(np.transpose(A, (0, 2, 1)) @ B, "zxy")
    assert np.abs((jcs_angles(A, B) - zxy + 180) % 360 - 180).max() < 1e-9


def test_the_floating_axis_is_normal_to_the_other_two(rng):
    A, B = random_frames(rng, 50), random_frames(rng, 50)
    e1, e2, e3 = jcs_axes(A, B)
    assert np.allclose(np.linalg.norm(e2, axis=1), 1.0)
    assert np.abs(np.einsum("ni,ni->n", e1, e2)).max() < 1e-12 and np.abs(np.einsum("ni,ni->n", e3, e2)).max() < 1e-12
    assert np.allclose(e1, A[:, :, 2]) and np.allclose(e3, B[:, :, 1])


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match=r"two \[nframes, 3, 3\] stacks of one shape"):
        jcs_angles(np.eye(3), np.eye(3))


def test_the_leak_of_flexion_about_a_tilted_axis():
    assert leak(0.0, 10.0) == 0.0 and leak(90.0, 10.0) == pytest.approx(10.0)
    # a flexion of 60 deg about an axis tilted by 10 deg about the distal long axis, decomposed in ZXY
    flex, tilt = 60.0, 10.0
    R = Ang2Rot([0.0, 0.0, -tilt], "zxy") @ Ang2Rot([flex, 0.0, 0.0], "zxy") @ Ang2Rot([0.0, 0.0, tilt], "zxy")
    assert abs(Rot2Ang(R, "zxy")[1]) == pytest.approx(leak(flex, tilt), abs=1e-9)
