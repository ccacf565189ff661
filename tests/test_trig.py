"""Tests of lib.given.trig.atan2 against numpy.arctan2."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.trig import atan2


def test_agrees_with_numpy_over_all_quadrants_and_scales(rng):
    n = 200_000
    y = rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, n)
    x = rng.normal(size=n) * 10.0 ** rng.integers(-300, 300, n)
    ref = np.arctan2(y, x)
    assert np.abs(atan2(y, x) - ref).max() <= 4.5e-16
    # unit-scale points: within one unit in the last place of the result
    y, x = rng.normal(size=n), rng.normal(size=n)
    ref = np.arctan2(y, x)
    assert (np.abs(atan2(y, x) - ref) <= np.spacing(np.abs(ref))).all()


@pytest.mark.parametrize("y, x", [(0.0, 1.0), (-0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0), (-1.0, 0.0),
                                  (1.0, -0.0), (1.0, 1.0), (-1.0, -1.0), (1e-310, -1.0), (3.0, -1e-300)])
def test_axes_diagonals_and_signed_zeros(y, x):
    got = atan2(np.array([y]), np.array([x]))[0]
    ref = np.arctan2(y, x)
    assert got == ref  # exact on the axes, the diagonals and next to ±pi
    assert np.signbit(got) == np.signbit(ref)


def test_next_to_pi_within_one_ulp(rng):
    """Close to ±pi, pi - tiny is rounded once from the double pi (libm uses the exact pi)."""
    y = rng.uniform(-1e-15, 1e-15, 10_000)
    x = -rng.uniform(0.5, 2.0, 10_000)
    assert np.abs(atan2(y, x) - np.arctan2(y, x)).max() <= np.spacing(np.pi)


def test_nan_in_nan_out():
    assert np.isnan(atan2(np.array([np.nan, 1.0]), np.array([1.0, np.nan]))).all()
