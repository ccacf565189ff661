"""Tests of lib.given.interactive: sliders redraw the picture; players embed their frames."""

from __future__ import annotations

from lib.given.interactive import euler_fixed_explorer, euler_fixed_player, gimbal_explorer, gimbal_player, subject_explorer
from lib.given.mocap import course_file, load_trial
from lib.given.views3d import SubjectView


def controls(box):
    return {getattr(w, "description", ""): w for row in box.children[:-1] for w in row.children}


def test_a_slider_step_redraws_the_picture():
    box = gimbal_explorer("zxy", 30, 60, 20)
    image = box.children[-1]
    first = image.value
    assert first[:8] == b"\x89PNG\r\n\x1a\n"
    controls(box)["t2 (deg)"].value = 90
    assert image.value != first
    controls(box)["sequence"].value = "yxy"
    assert image.value[:8] == b"\x89PNG\r\n\x1a\n"


def test_euler_fixed_slider_and_subject_slider():
    box = euler_fixed_explorer()
    before = box.children[-1].value
    # no toggle for a third panel: comparison (iii) is the student's to find, with their own functions
    assert set(controls(box)) == {"sequence", "t1 (deg)", "t2 (deg)", "t3 (deg)"}
    controls(box)["t2 (deg)"].value = 70
    assert box.children[-1].value != before
    walk = load_trial(course_file("walking.c3d"))
    sbox = subject_explorer(SubjectView(walk.markers, walk.point_rate), frame=10)
    start = sbox.children[-1].value
    controls(sbox)["frame"].value = 80
    assert sbox.children[-1].value != start


def test_players_embed_every_frame():
    html = gimbal_player("zxy", 30, 20, t2_values=[0, 45, 90]).data
    assert html.count("data:image/png;base64") == 3 and 'class="anim-slider"' in html
    assert euler_fixed_player(steps=2).data.count("data:image/png;base64") == 1 + 3 * 2
