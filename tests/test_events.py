"""Tests of lib.given.events: foot strikes by the coordinate rule, cycle percentages."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.events import cycle_percent, foot_strikes, heel_ahead_of_pelvis, plate_contacts
from lib.given.mocap import course_file, load_trial, over_plate, plate_contact
from tests import c3d_variants


@pytest.fixture(scope="module")
def walk():
    return load_trial(course_file("walking.c3d"))


def test_strikes_in_walking(walk):
    assert foot_strikes(walk.markers, "L").tolist() == [1, 125]
    assert foot_strikes(walk.markers, "R").tolist() == [61]


def test_strikes_agree_with_the_force_plates(walk):
    """The coordinate rule leads the force-plate strike by a few frames (left: plate 2, right: plate 1)."""
    for side, plate in (("L", 2), ("R", 1)):
        plate_frame = plate_contact(walk.analogs, plate, walk.body_mass, walk.point_rate, walk.analog_rate)[0]
        assert 0 <= plate_frame - foot_strikes(walk.markers, side)[0] <= 5


def test_left_foot_on_plate_2_right_on_plate_1(walk):
    for plate, side in ((2, "L"), (1, "R")):
        first, last = plate_contact(walk.analogs, plate, walk.body_mass, walk.point_rate, walk.analog_rate)
        share = {}
        for s in "LR":
            heel = walk.markers[f"{s}HEE"][first:last + 1]
            share[s] = np.mean(over_plate(heel, walk.plate_corners[plate]) & (heel[:, 2] < 100))
        assert share[side] > 0.8 > 0.2 > share["R" if side == "L" else "L"]


def test_plate_corners(walk):
    assert set(walk.plate_corners) == {1, 2}
    assert walk.plate_corners[1].shape == (4, 3)
    np.testing.assert_allclose(walk.plate_corners[2][:, 1].min(), 511)
    assert load_trial(course_file("walking_3fp.c3d")).plate_corners == {}
    corners = np.array([[0, 0, 0], [10, 0, 0], [10, 5, 0], [0, 5, 0]], float)
    pts = np.array([[5, 2, 30], [11, 2, 0], [np.nan, 2, 0], [10, 5, 0]], float)
    assert over_plate(pts, corners).tolist() == [True, False, False, True]


def test_strike_rule_on_a_synthetic_walk():
    """A heel swinging ahead of the pelvis at 1 Hz strikes at each maximum ahead of the pelvis."""
    t = np.arange(0, 3, 0.01)
    forward = np.column_stack([np.zeros_like(t), -1000 * t, np.zeros_like(t)])  # walking toward -y
    up = np.array([0, 0, 900.0])
    markers = {
        "RASI": forward + up + [-120, -60, 0], "LASI": forward + up + [120, -60, 0],
        "RPSI": forward + up + [-50, 100, 0], "LPSI": forward + up + [50, 100, 0],
    }
    swing = 400 * np.sin(2 * np.pi * (t - 0.25))  # heel ahead by 400 mm at t = 0.5, 1.5, 2.5 s
    markers["LHEE"] = forward + [100, 0, 50] + np.column_stack([0 * t, -swing, 0 * t])
    ahead = heel_ahead_of_pelvis(markers, "L")
    assert ahead.max() == pytest.approx(400 + 20, abs=1)  # the pelvis centre is 20 mm behind y = 0
    assert foot_strikes(markers, "L").tolist() == [50, 150, 250]


def test_gaps_do_not_make_strikes(walk):
    m = dict(walk.markers)
    m["LHEE"] = walk.markers["LHEE"].copy()
    m["LHEE"][120:130] = np.nan
    assert foot_strikes(m, "L").tolist() == [1]


def test_cycle_percent():
    p = cycle_percent(10, 2, 6)
    np.testing.assert_allclose(p, [-50, -25, 0, 25, 50, 75, 100, 125, 150, 175])
    with pytest.raises(ValueError, match="start_frame < end_frame"):
        cycle_percent(10, 6, 6)


def test_plate_contacts_say_which_foot(tmp_path):
    """The course trial: left on plate 2, then right on plate 1, by 5 % of body weight; without plate corners no
    foot is told apart; without a body mass the limit is 20 N; without plates, no contact (the markers decide)."""
    contacts, rule = plate_contacts(load_trial(course_file("walking.c3d"), "course"))
    assert [(c.plate, c.side) for c in contacts] == [(2, "L"), (1, "R")] and "5% of body weight" in rule
    assert contacts[0].share["L"] == 1.0 and contacts[0].share["R"] < 0.5
    subject_b, rule = plate_contacts(load_trial(course_file("walking_3fp.c3d"), "course"))
    assert [c.plate for c in subject_b] == [3, 2, 1] and all(c.side is None for c in subject_b)
    assert rule.startswith("20 N") and "5% of body weight" in rule  # it says the rule it did not use, too
    vicon = plate_contacts(load_trial(c3d_variants.vicon_cgm(tmp_path / "vicon.c3d"), "plugin-gait"))[0]
    assert [(c.plate, c.side) for c in vicon] == [(1, "L")]
    assert plate_contacts(load_trial(c3d_variants.no_plates(tmp_path / "none.c3d"), "course"))[0] == []
