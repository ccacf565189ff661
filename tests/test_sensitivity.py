"""A turned flexion axis and marker noise on the course's walk (lib/given/sensitivity.py), and their figures."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.events import cycle_percent, foot_strikes
from lib.given.mocap import course_file, load_trial
from lib.given.plots import plot_angle_sets
from lib.given.sensitivity import KneeAxisView, knee_angles, noisy_knee_angles, turned_epicondyles
from lib.given.jcs import draw_jcs


@pytest.fixture(scope="module")
def walk():
    return load_trial(course_file("walking.c3d"))


def test_turning_keeps_the_epicondyles_apart_and_centred(walk):
    turned = turned_epicondyles(walk.markers, "R", 10.0)
    for before, after in ((walk.markers, turned),):
        width = np.linalg.norm(before["RLFC"] - before["RMFC"], axis=1)
        assert np.allclose(np.linalg.norm(after["RLFC"] - after["RMFC"], axis=1), width)
        assert np.allclose((after["RLFC"] + after["RMFC"]) / 2, (before["RLFC"] + before["RMFC"]) / 2)
    assert turned["RTRO"] is walk.markers["RTRO"] and turned["LLFC"] is walk.markers["LLFC"]
    assert np.allclose(turned_epicondyles(walk.markers, "R", 0.0)["RLFC"], walk.markers["RLFC"])


def test_a_turned_axis_shifts_rotation_and_leaks_into_adduction(walk):
    start, end = foot_strikes(walk.markers, "L")[:2]
    inside = (lambda p: (p >= 0) & (p <= 100))(cycle_percent(walk.n_frames, start, end))
    ref = knee_angles(walk.markers, "R")
    turned = knee_angles(turned_epicondyles(walk.markers, "R", 10.0), "R")
    change = np.abs(turned - ref)[inside]
    assert 8 < change[:, 2].max() < 12  # the thigh frame turned: rotation by about the turn
    flexed = ref[inside, 0] > 50
    assert change[flexed, 1].min() > 5 and change[~flexed & (ref[inside, 0] < 10), 1].max() < 3  # grows with flexion


def test_marker_noise_is_seeded_and_small(walk, rng):
    runs = noisy_knee_angles(walk.markers, "R", 1.0, 5, rng)
    assert runs.shape == (5, walk.n_frames, 3)
    again = noisy_knee_angles(walk.markers, "R", 1.0, 5, np.random.default_rng(20261214))
    assert np.array_equal(runs, again)  # the same seed, the same runs (tests/conftest.py's SEED)
    assert 0 < runs.std(axis=0).mean() < 2


def test_the_figures_say_what_they_show(walk):
    start, end = foot_strikes(walk.markers, "L")[:2]
    percent = cycle_percent(walk.n_frames, start, end)
    view = KneeAxisView(walk.markers, "R", percent).update(5)
    assert "turned by +5 deg" in view.alt_text and view.fig.axes[0].get_xlim() == (0.0, 100.0)
    ref = knee_angles(walk.markers, "R")
    fig = plot_angle_sets(percent, {"a": ref, "b": ref + 1.0}, "knee", "R")
    assert "largest spread" in fig.axes[0].get_title() and "1.0 deg in Z" in fig.alt_text
    with pytest.raises(ValueError, match="at most 6|1 to 6"):
        plot_angle_sets(percent, {str(k): ref for k in range(7)}, "knee", "R")
    eye = np.eye(3)
    assert "90.0 deg apart" in draw_jcs(eye, eye, (0, 0, 0), "t").alt_text
