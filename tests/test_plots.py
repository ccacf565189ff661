"""Tests of lib.given.plots (the gait figure's layout, the offset figure's arrows) and of the student's
largest_difference (where the arrows go)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from matplotlib.colors import to_rgb

from lib.given.plots import SIDE_COLORS, SIDE_STYLES, angle_label, plot_gait_angles, plot_offset
from lib.joints import largest_difference

#: Machado, Oliveira & Fernandes (2009), "A physiologically-based model for simulation of color vision
#: deficiency", IEEE TVCG 15(6): the matrices of severity 1.0, applied to linear RGB.
CVD = {
    "protanopia": [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]],
    "deuteranopia": [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]],
    "tritanopia": [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602], [0.004733, 0.691367, 0.303900]],
}


def lab(rgb) -> np.ndarray:
    """CIELAB (D65) of sRGB values in [0, 1]."""
    rgb = np.asarray(rgb, float)
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = lin @ np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]).T
    xyz = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], axis=-1)


def simulated(rgb, kind: str) -> np.ndarray:
    """sRGB as seen with ``kind`` (Machado 2009, severity 1), back in [0, 1]."""
    rgb = np.asarray(rgb, float)
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    seen = np.clip(lin @ np.array(CVD[kind]).T, 0, 1)
    return np.where(seen <= 0.0031308, 12.92 * seen, 1.055 * seen ** (1 / 2.4) - 0.055)


def delta_e(a, b) -> float:
    """CIE76 colour difference (ΔE*ab): about 2.3 is just noticeable; 20 or more, clearly different colours."""
    return float(np.linalg.norm(lab(a) - lab(b)))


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
    gappy = after[:, 1].copy()
    gappy[[3, 70]] = np.nan  # NaN frames never count
    k, d = largest_difference(before[:, 1], gappy, within=(percent >= 0) & (percent <= 100))
    assert k not in (3, 70) and d == pytest.approx(after[k, 1] - before[k, 1])
    assert largest_difference([0.0, -3.0, 3.0], [0.0, 0.0, 0.0]) == (1, 3.0)  # signed, the first of a tie


@pytest.mark.parametrize("args, kwargs, match", [
    (([0.0, 1.0], [0.0]), {}, "two curves of shape"),
    (([[0.0, 1.0]], [[0.0, 1.0]]), {}, "two curves of shape"),
    (([0.0, 1.0], [0.0, 2.0]), {"within": [1, 0]}, "within must be a bool array"),
    (([0.0, 1.0], [0.0, 2.0]), {"within": np.array([False, False])}, "no frame to compare"),
    (([np.nan, 1.0], [0.0, np.nan]), {}, "no frame to compare"),
])
def test_largest_difference_refuses(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        largest_difference(*args, **kwargs)


def test_offset_figure_marks_the_largest_difference(cycle):
    percent, before, after = cycle
    arrows = [largest_difference(before[:, k], after[:, k], within=(percent >= 0) & (percent <= 100))[0]
              for k in range(3)]
    fig = plot_offset(percent, before, after, "knee", "R", arrows=arrows)
    axes = fig.axes
    titles = [ax.get_title() for ax in axes]
    assert len(axes) == 3 and [t.split(";")[0] for t in titles] == ["Z: sagittal", "X: frontal", "Y: transverse"]
    assert titles[1] == "X: frontal;  arrow: +12.0 deg at 60%"  # the arrow's note in the title, off the curves
    assert [t.get_text() for t in axes[1].texts if t.get_text()] == []
    arrow = [a for a in axes[1].texts if getattr(a, "arrow_patch", None) is not None][0]
    assert arrow.xy == pytest.approx((percent[70], after[70, 1]))
    assert angle_label("knee", 1) == "adduction (varus) (+) / abduction (valgus) (deg)"
    assert axes[1].get_ylabel() == angle_label("knee", 1, lines=2) == "adduction (varus) (+)\n/ abduction (valgus) (deg)"
    assert all(line.get_xdata().min() >= 0 and line.get_xdata().max() <= 100 for line in axes[0].lines
               if len(line.get_xdata()) > 2)
    assert "+12.0 deg at 60%" in fig.alt_text
    plt.close(fig)


def test_offset_figure_draws_arrows_only_where_told(cycle):
    percent, before, after = cycle
    fig = plot_offset(percent, before, after, "hip", "L")
    assert not any(getattr(t, "arrow_patch", None) is not None for ax in fig.axes for t in ax.texts)
    assert "no arrows" in fig.alt_text
    plt.close(fig)
    fig = plot_offset(percent, before, after, "hip", "L", arrows=[None, 30, None])
    marked = [[t for t in ax.texts if getattr(t, "arrow_patch", None) is not None] for ax in fig.axes]
    assert [len(m) for m in marked] == [0, 1, 0] and marked[1][0].xy == pytest.approx((percent[30], after[30, 1]))
    plt.close(fig)
    for bad in ([1, 2], [0, 1, 121], [0, 1.5, 2]):
        with pytest.raises(ValueError, match="arrows"):
            plot_offset(percent, before, after, "hip", "L", arrows=bad)


def test_gait_figure_grid(cycle):
    percent, before, _ = cycle
    angles = {(s, j): before for s in "LR" for j in ("hip", "knee", "ankle")}
    fig = plot_gait_angles(percent, angles, events={"R strike": (48.0, "-"), "L off plate": (120.0, "--")}, title="t")
    assert len(fig.axes) == 9
    assert fig.axes[0].get_xlim() == (0.0, 100.0)
    assert "flexion (+)" in fig.axes[0].get_ylabel() and "dorsiflexion (+)" in fig.axes[6].get_ylabel()
    (legend,) = fig.legends  # one legend for the figure, below the grid: sides and the events shown
    entries = dict(zip([t.get_text() for t in legend.get_texts()], legend.legend_handles))
    assert list(entries) == ["left", "right", "R strike"]  # the event at 120% is not drawn, so not named
    assert {k: (entries[k].get_color(), entries[k].get_linestyle()) for k in ("left", "right")} == {
        "left": (SIDE_COLORS["L"], "-"), "right": (SIDE_COLORS["R"], "--")}  # more than hue: a style each
    ends = {t.get_text(): t for t in fig.axes[4].texts}
    assert set(ends) >= {"L", "R"}  # each curve labelled where it ends ...
    fig.canvas.draw()
    boxes = [ends[s].get_window_extent() for s in "LR"]
    assert not boxes[0].overlaps(boxes[1])  # ... apart, though both curves end at the same value here
    assert "left (solid, blue) and right (dashed, orange)" in fig.alt_text and "knee flexion" in fig.alt_text
    plt.close(fig)


def test_the_sides_stay_apart_for_every_colour_vision(cycle):
    """The side colours as rendered, seen with protanopia, deuteranopia and tritanopia (Machado 2009):
    at least ΔE*ab 20 apart (a clearly different colour); the old red/green pair was not (about 7)."""
    percent, before, _ = cycle
    angles = {(s, j): before + (0 if s == "L" else 20) for s in "LR" for j in ("hip", "knee", "ankle")}
    fig = plot_gait_angles(percent, angles)
    fig.canvas.draw()
    pixels = np.asarray(fig.canvas.buffer_rgba())[..., :3].reshape(-1, 3) / 255.0
    plt.close(fig)
    rendered = {}
    for side, colour in SIDE_COLORS.items():
        near = np.linalg.norm(pixels - np.array(to_rgb(colour)), axis=1) < 0.02
        assert near.sum() > 200, f"{side}: its colour is not in the rendered figure"
        rendered[side] = pixels[near].mean(axis=0)
    for kind in CVD:
        gap = delta_e(simulated(rendered["L"], kind), simulated(rendered["R"], kind))
        print(f"{kind}: left/right ΔE*ab = {gap:.0f}")
        assert gap >= 20, (kind, gap)
    assert delta_e(rendered["L"], rendered["R"]) >= 20
    old = delta_e(simulated(to_rgb("tab:red"), "deuteranopia"), simulated(to_rgb("tab:green"), "deuteranopia"))
    assert old < 10  # the measure sees what a deuteranope sees: red and green run together
    assert SIDE_STYLES["L"] != SIDE_STYLES["R"]
