"""Tests of lib.plots: the gait figure's layout and the offset figure's arrows."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from lib.plots import angle_label, largest_difference, plot_gait_angles, plot_offset


@pytest.fixture
def cycle(rng):
    percent = np.linspace(-10, 110, 121)  # frames of the neighbouring cycles too
    before = rng.normal(0, 5, (121, 3))
    after = before + 2.0
    after[70, 1] += 10.0  # the largest difference of the X angle: frame 70, +12
    after[5, 1] += 50.0  # outside the cycle (-5 %): must not be the one marked
    return percent, before, after


def test_largest_difference(cycle):
    percent, before, after = cycle
    assert largest_difference(before[:, 1], after[:, 1]) == (5, pytest.approx(52.0))
    k, d = largest_difference(before[:, 1], after[:, 1], within=(percent >= 0) & (percent <= 100))
    assert (k, d) == (70, pytest.approx(12.0))


def test_offset_figure_marks_the_largest_difference(cycle):
    percent, before, after = cycle
    fig = plot_offset(percent, before, after, "knee", "R")
    axes = fig.axes
    assert len(axes) == 3 and [ax.get_title() for ax in axes] == ["Z: sagittal", "X: frontal", "Y: transverse"]
    texts = [t.get_text() for t in axes[1].texts]
    assert any(t.startswith("+12.0 deg at 60%") for t in texts)
    arrow = [a for a in axes[1].texts if getattr(a, "arrow_patch", None) is not None][0]
    assert arrow.xy == pytest.approx((percent[70], after[70, 1]))
    assert axes[1].get_ylabel() == angle_label("knee", 1) == "adduction (varus) (+) / abduction (valgus) (deg)"
    assert all(line.get_xdata().min() >= 0 and line.get_xdata().max() <= 100 for line in axes[0].lines
               if len(line.get_xdata()) > 2)
    plt.close(fig)


def test_gait_figure_grid(cycle):
    percent, before, _ = cycle
    angles = {(s, j): before for s in "LR" for j in ("hip", "knee", "ankle")}
    fig = plot_gait_angles(percent, angles, events={"R strike": (48.0, "-")}, title="t")
    assert len(fig.axes) == 9
    assert fig.axes[0].get_xlim() == (0.0, 100.0)
    assert "flexion (+)" in fig.axes[0].get_ylabel() and "dorsiflexion (+)" in fig.axes[6].get_ylabel()
    colors = {line.get_color() for line in fig.axes[4].lines if line.get_label() in ("left", "right")}
    assert colors == {"tab:red", "tab:green"}
    plt.close(fig)
