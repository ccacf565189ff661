"""Exercise 3 without a static trial: the trial's quietest standing window, or none (never a walking frame)."""

from __future__ import annotations

import numpy as np
import pytest

from lib.given.mocap import Trial, course_file, load_trial
from lib.given.trials import (STANDING_MM, STANDING_SECONDS, TrialParameters, describe_posture, standing_window,
                              static_posture)


@pytest.fixture(scope="module")
def walk() -> Trial:
    return load_trial(course_file("walking.c3d"), "course")


def _with_standing(walk: Trial, posture: dict, frames: int, rng, sway_mm: float = 0.3) -> Trial:
    """``frames`` of ``posture`` (one frame per landmark) with a little sway, then the walk."""
    markers = {n: np.concatenate([posture[n] + rng.normal(0, sway_mm, (frames, 3)), m]) for n, m in walk.markers.items()}
    return Trial(markers=markers, point_rate=walk.point_rate, name="stand-then-walk.c3d", markerset=walk.markerset)


def test_a_walk_never_stands(walk):
    """No half second of the course's walk stands still: refused, with what the quietest one was, and why."""
    with pytest.raises(ValueError) as caught:
        standing_window(walk)
    message = str(caught.value)
    assert message.startswith("walking.c3d: no standing window: in the stillest 0.5 s")
    assert f"within {STANDING_MM:g} mm" in message
    with pytest.raises(ValueError, match="no standing window"):
        static_posture(walk)
    said = describe_posture(walk, None)
    assert said.startswith("no static trial, and no standing window") and "Rs = I" in said


def test_the_standing_window_is_found(walk, rng):
    """The subject standing (the static trial's posture, swaying 0.3 mm) for 0.75 s before walking: its frames."""
    static = load_trial(course_file("subcali.c3d"), "course")
    trial = _with_standing(walk, static.markers, 90, rng)
    first, last, spread = standing_window(trial)
    n = int(np.ceil(STANDING_SECONDS * walk.point_rate))
    assert 0 <= first and last < 90 and last - first + 1 == n and spread < 2.0  # the sway: about a millimetre
    posture = static_posture(trial)
    assert posture.n_frames == n and posture.name == f"stand-then-walk.c3d frames {first}-{last}"
    np.testing.assert_allclose(np.nanmean(posture.markers["LTRO"], axis=0), static.markers["LTRO"][0], atol=0.2)
    assert describe_posture(trial, posture).startswith(f"no static trial: stand-then-walk.c3d stands still in frames {first}-")


def test_quiet_but_not_standing_is_refused(walk, rng):
    """Holding still on one foot (a frame of swing), or standing for less than half a second: not standing."""
    swing = {n: m[100:101] for n, m in walk.markers.items()}  # the left foot in the air
    with pytest.raises(ValueError, match="a foot off the floor"):
        standing_window(_with_standing(walk, swing, 90, rng))
    static = load_trial(course_file("subcali.c3d"), "course")
    with pytest.raises(ValueError, match="no standing window"):
        standing_window(_with_standing(walk, static.markers, int(0.3 * walk.point_rate), rng))


def test_a_static_trial_is_used_as_it_is():
    params = TrialParameters(dynamic=course_file("walking.c3d"), static=course_file("subcali.c3d"), markerset="course")
    walk, static = params.load()
    assert static.name == "subcali.c3d" and describe_posture(walk, static) == "static trial subcali.c3d: 1 frame(s)"
