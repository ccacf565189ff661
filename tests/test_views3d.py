"""Tests of lib.given.views3d: what the 3-D views show."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.mocap import course_file, load_trial
from lib.given.views3d import EulerFixedView, GimbalView, SubjectView, draw_euler_vs_fixed, draw_gimbal


def test_gimbal_view_lock_status():
    view = GimbalView()
    view.update("zxy", 30, 60, 20)
    assert "lock mask (tol 1e-12): off" in view.text.get_text() and view.status.get_text() == ""
    view.update("zxy", 30, 87, 20)
    assert view.status.get_text().startswith("NEAR GIMBAL LOCK")
    view.update("zxy", 30, 90, 20)
    assert "lock mask (tol 1e-12): ON" in view.text.get_text()
    assert view.status.get_text().startswith("AT GIMBAL LOCK: 1st and 3rd axes coincide")
    assert "(Rot2Ang: t3 = 0, rotation in t1)" in view.status.get_text()
    first, _, third = (np.array(line.get_data_3d())[:, 1] for line in view.rot_axes)
    assert abs(first @ third) == pytest.approx(np.linalg.norm(first) * np.linalg.norm(third))  # they coincide
    view.update("yxy", 10, 0, 25)  # proper Euler: lock at t2 = 0
    assert "ON" in view.text.get_text() and view.status.get_text().startswith("AT GIMBAL LOCK")
    # what the matrix still determines at lock is question 1's: the view does not say it
    assert "determined" not in view.status.get_text() + view.alt_text


def test_gimbal_view_prints_the_solutions_asked_for():
    """By default (a stored player, computed with the reference) only solution 1: the other one answers question 1;
    in a kernel (the explorer) both, from the student's own Rot2Ang."""
    text = GimbalView().update("zxy", 30, 120, -45).text.get_text()
    assert "solution 1: (-150.0,  60.0, 135.0)" in text and "solution 2" not in text
    text = GimbalView(solutions=(1, 2)).update("zxy", 30, 120, -45).text.get_text()
    assert "solution 1: (-150.0,  60.0, 135.0)" in text and "solution 2: (  30.0, 120.0, -45.0)" in text
    assert "-0.000" not in text


def test_euler_fixed_view():
    view = EulerFixedView().update("zxy", 30, 40, 20, show_equivalence=True)
    assert "max |Euler 'zxy' - fixed 'yxz' reversed| = 0e+00" in view.note.get_text()
    assert view.axes[2].get_visible()
    # the third panel's title names its angles, not the product they make (comparison (iii) is the student's)
    assert view.axes[2].get_title() == "fixed 'yxz',\nangles (t3, t2, t1)"
    view.update("zxy", 30, 40, 20)  # off by default
    assert not view.axes[2].get_visible() and "reversed" not in view.note.get_text()
    tip = np.array(view.frames[0].lines[0].get_data_3d())[:, 1]
    from lib.rotations import Ang2Rot

    assert tip == pytest.approx(Ang2Rot([30, 40, 20], "zxy")[:, 0])


def test_subject_view():
    walk = load_trial(course_file("walking.c3d"))
    view = SubjectView(walk.markers, walk.point_rate, cycle=(1, 125), plates=walk.plate_corners)
    view.update(61)
    text = view.text.get_text()
    assert text.startswith("frame 61 (0.508 s), 48% of the cycle")
    dots = np.array(view.dots.get_data_3d())
    assert dots.shape == (3, len(walk.markers))
    with pytest.raises(ValueError, match="frame"):
        view.update(walk.n_frames)


def test_draw_functions_return_figures():
    assert len(draw_gimbal().axes) == 2 and len(draw_euler_vs_fixed().axes) == 3
