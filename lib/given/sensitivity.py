"""How much the knee angles move when the markers do: a turned flexion axis and marker noise (notebook 05).

The thigh's z axis -- the knee's flexion axis -- runs through the two femoral
epicondyle markers (``SLFC``, ``SMFC``, :mod:`lib.segments`).
:func:`turned_epicondyles` turns those two markers about the thigh's long axis
(its y axis through their midpoint), as a palpation error would;
:func:`knee_angles` gives the clinical knee angles of a set of markers (through the
student's functions); :func:`noisy_knee_angles` a seeded Monte-Carlo of marker
noise; :class:`KneeAxisView` the figure a slider and a player redraw.  What the
angles do and why is for the notebook to show.

Reference: Piazza, S. J., & Cavanagh, P. R. (2000). Measurement of the screw-home
motion of the knee is sensitive to errors in axis alignment. *Journal of
Biomechanics*, 33(8), 1029–1034.
"""

from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np

from lib.given.anatomy import clinical_angles, side_prefix
from lib.given.limbs import segment_rotations
from lib.given.plots import AXES, FONT, SIDE_COLORS, SIDE_NAMES, angle_label
from lib.joints import joint_rotations  # the student's
from lib.rotations import Rot2Ang
from lib.segments import CoordThigh  # the student's

__solution_only__ = ("leak",)  # it answers notebook 03's question: not in the student edition


def turned_epicondyles(markers: Mapping, side, degrees: float) -> dict:
    """The markers with the side's two epicondyles turned by ``degrees`` about the thigh's long axis.

    The axis is the thigh's y (from :func:`lib.segments.CoordThigh`) through the
    epicondyles' midpoint, frame by frame; positive is the right-hand rule about y
    (the flexion axis turns from lateral toward anterior on the right side).
    Every other marker is the same array.
    """
    S = side_prefix(side)
    R, _, _ = CoordThigh(markers, side)
    lateral, medial = (np.asarray(markers[f"{S}{m}FC"], dtype=float) for m in ("L", "M"))
    centre = (lateral + medial) / 2
    y = R[:, :, 1]
    # Rodrigues about each frame's unit y: v' = v cos + (y x v) sin + y (y . v)(1 - cos)
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))

    def turn(p):
        v = p - centre
        return centre + v * c + np.cross(y, v) * s + y * np.einsum("ni,ni->n", y, v)[:, None] * (1 - c)

    return dict(markers) | {f"{S}LFC": turn(lateral), f"{S}MFC": turn(medial)}


def knee_angles(markers: Mapping, side) -> np.ndarray:
    """Clinical ZXY knee angles ``[nframes, 3]`` (flexion, adduction/varus, internal rotation; degrees)."""
    return clinical_angles(Rot2Ang(joint_rotations(segment_rotations(markers, side))["knee"], "zxy"), "knee", side)


def noisy_knee_angles(markers: Mapping, side, sigma_mm: float, trials: int, rng: np.random.Generator) -> np.ndarray:
    """Knee angles ``[trials, nframes, 3]`` with independent N(0, sigma) noise (mm) on every marker coordinate."""
    out = []
    for _ in range(trials):
        noisy = {name: np.asarray(p, dtype=float) + rng.normal(0.0, sigma_mm, np.shape(p)) for name, p in markers.items()}
        out.append(knee_angles(noisy, side))
    return np.stack(out)


def leak(flexion_deg, tilt_deg) -> np.ndarray:
    """The ab/adduction that a flexion ``flexion_deg`` about an axis tilted by ``tilt_deg`` shows in ZXY:
    ``asin(sin(flexion) sin(tilt))`` (degrees)."""
    return np.degrees(np.arcsin(np.sin(np.radians(flexion_deg)) * np.sin(np.radians(tilt_deg))))


class KneeAxisView:
    """The knee's three angles over the gait cycle with the flexion axis turned by an error (a slider redraws it).

    ``percent``: each frame's % of the gait cycle; the curve without error is drawn
    grey for reference, the one with ``error`` in the side's colour.
    """

    def __init__(self, markers: Mapping, side, percent: np.ndarray, figsize=(6.8, 6.0), dpi=100):
        self.markers, self.side, self.percent = markers, side, np.asarray(percent, dtype=float)
        self.shown = (self.percent >= 0) & (self.percent <= 100)
        self.reference = knee_angles(markers, side)
        with plt.rc_context(FONT):
            self.fig, self.axs = plt.subplots(3, 1, figsize=figsize, dpi=dpi, sharex=True)
            plt.close(self.fig)  # driven by its own updates, never by pyplot's display
            x = self.percent[self.shown]
            self.lines = []
            for k, (ax, (axis, plane)) in enumerate(zip(self.axs, AXES)):
                ax.plot(x, self.reference[self.shown, k], color="0.55", lw=1.4, ls="--", label="axis as placed")
                self.lines.append(ax.plot(x, self.reference[self.shown, k], color=SIDE_COLORS[side], lw=2.0,
                                          label="axis turned")[0])
                ax.set_ylabel(angle_label("knee", k, lines=2), fontsize=8)
                ax.set_title(f"{axis}: {plane}", fontsize=9)
                ax.axhline(0, color="0.8", lw=0.6)
                ax.set_xlim(0, 100)
            self.axs[-1].set_xlabel("% gait cycle")
            self.title = self.fig.suptitle("")
            self.fig.tight_layout(rect=(0, 0.05, 1, 1))  # the legend below the panels, off the curves
            self.fig.legend(*self.axs[0].get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8,
                            handlelength=2.6, frameon=False)

    def update(self, error: float = 0.0) -> KneeAxisView:
        """Redraw with the flexion axis turned by ``error`` degrees about the thigh's long axis."""
        angles = knee_angles(turned_epicondyles(self.markers, self.side, error), self.side)
        spans = []
        for k, (ax, line) in enumerate(zip(self.axs, self.lines)):
            y = angles[self.shown, k]
            line.set_ydata(y)
            both = np.concatenate([y, self.reference[self.shown, k]])
            pad = 0.08 * (both.max() - both.min() + 1.0)
            ax.set_ylim(both.min() - pad, both.max() + pad)
            spans.append(float(np.abs(y - self.reference[self.shown, k]).max()))
        self.title.set_text(f"{SIDE_NAMES[self.side]} knee, flexion axis turned by {error:+.0f} deg")
        self.alt_text = (f"{SIDE_NAMES[self.side]} knee angles over the gait cycle with the flexion axis turned by "
                         f"{error:+.0f} deg (solid) against the axis as placed (dashed grey): flexion changes by up to "
                         f"{spans[0]:.1f} deg, ab/adduction by up to {spans[1]:.1f} deg, rotation by up to "
                         f"{spans[2]:.1f} deg.")
        return self



