"""3-D views of rotations and of the subject: the figures behind the sliders.

Each view builds one matplotlib figure (closed in pyplot at once, so pyplot never
shows it by itself) and changes only the data of its artists in ``update``; that keeps
a slider step (compute and redraw) well under 100 ms.  The plain functions
``draw_gimbal``, ``draw_euler_vs_fixed`` and ``draw_subject`` return the figure
for one set of values; :mod:`lib.given.interactive` wires the same views to sliders
and to kernel-free players.  Frames are drawn as their axes: x red, y green,
z blue.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from lib.given.anatomy import JOINTS, SEGMENTS, clinical_angles
from lib.given.events import cycle_percent
from lib.given.limbs import segment_frames
from lib.given.rotation_tools import LOCK_TOL, GimbalLockWarning
from lib.joints import joint_rotations  # the student's
from lib.rotations import Ang2Rot, Rot2Ang, RotAngConvFix

#: x, y, z: Okabe & Ito's vermillion, bluish green and blue, apart for every colour vision (and labelled).
AXIS_COLORS = ("#D55E00", "#009E73", "#0072B2")
#: Every text of the views: at 100 dpi and 6.8 in wide (a page column), 9 pt is 12.5 px, shown whole.
TEXT = 9
#: ``|cos t2|`` (or ``|sin t2|``) below which the explorer says the lock is near.
NEAR_LOCK = float(np.sin(np.deg2rad(5.0)))


def _detached_figure(figsize, dpi) -> Figure:
    """A figure made through pyplot, then closed there.

    Going through pyplot loads the backend, which in a notebook registers the
    inline PNG display (a bare ``Figure()`` shown before any pyplot figure would
    display as text only); closing it keeps pyplot from showing it again at the
    end of the cell.  ``display(fig)`` and the players still draw it.
    """
    fig = plt.figure(figsize=figsize, dpi=dpi)
    plt.close(fig)
    return fig


def _segments_line(starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, ...]:
    """x, y, z of line pieces start->end joined in one Line3D (NaN between pieces)."""
    pts = np.stack([starts, ends, np.full_like(starts, np.nan)], axis=1).reshape(-1, 3)
    return pts[:, 0], pts[:, 1], pts[:, 2]


def _unit_cube(ax, half: float = 1.0) -> None:
    """Equal axes around the origin, without matplotlib's panes and ticks (the views draw their own axes)."""
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_zlim(-half, half)
    ax.set_box_aspect((1, 1, 1), zoom=1.45)
    ax.set_axis_off()  # panes, grid and ticks cost about 40 ms per redraw
    ax.view_init(elev=22, azim=35)


class _FramePlot:
    """A coordinate frame in a 3-D axes: three coloured axes with labels, updated in place."""

    def __init__(self, ax, names=("x", "y", "z"), lw=2.5, alpha=1.0, ls="-", ha="left"):
        self.lines = [ax.plot([0, 0], [0, 0], [0, 0], color=c, lw=lw, alpha=alpha, ls=ls)[0] for c in AXIS_COLORS]
        self.labels = [ax.text(0, 0, 0, n, color=c, fontsize=TEXT, alpha=alpha, ha=ha)
                       for n, c in zip(names, AXIS_COLORS)]

    def set(self, R: np.ndarray, origin=(0.0, 0.0, 0.0), length: float = 1.0) -> None:
        o = np.asarray(origin, dtype=float)
        for k, (line, label) in enumerate(zip(self.lines, self.labels)):
            tip = o + length * R[:, k]
            line.set_data_3d([o[0], tip[0]], [o[1], tip[1]], [o[2], tip[2]])
            label.set_position_3d(o + 1.12 * length * R[:, k])

    def set_visible(self, visible: bool) -> None:
        for artist in self.lines + self.labels:
            artist.set_visible(visible)


# --------------------------------------------------------------------------- gimbal lock


class GimbalView:
    """The rotated frame, its three rotation axes, the matrix and the angles ``Rot2Ang`` recovers from it.

    The rotation axes of ``sequence = 'abc'`` are the fixed ``a`` axis, the ``b``
    axis after the first rotation and the ``c`` axis after the first two.
    ``solutions``: which of ``Rot2Ang``'s solutions the panel prints (``(1,)``, or ``(1, 2)``
    in a kernel, where they are the student's own).
    """

    def __init__(self, figsize=(6.8, 4.2), dpi=100, solutions=(1,)):
        self.solutions = tuple(solutions)
        self.fig = _detached_figure(figsize, dpi)
        grid = self.fig.add_gridspec(1, 2, width_ratios=(1.0, 1.05))
        self.ax = self.fig.add_subplot(grid[0], projection="3d")
        _unit_cube(self.ax, 1.2)
        for k, name in enumerate("XYZ"):
            end = np.eye(3)[k]
            self.ax.plot([0, end[0]], [0, end[1]], [0, end[2]], color="0.7", lw=1)
            self.ax.text(*(1.1 * end), name + " ", color="0.35", fontsize=TEXT, ha="right")  # left of its tip
        self.frame = _FramePlot(self.ax, ("x'", "y'", "z'"))  # right of its tip: a coinciding pair stays apart
        styles = (("black", "--", "1st axis"), ("#E69F00", "-.", "2nd axis"), ("#CC79A7", ":", "3rd axis"))
        self.rot_axes = [self.ax.plot([0, 0], [0, 0], [0, 0], color=c, ls=ls, lw=1.8, label=n)[0]
                         for c, ls, n in styles]
        self.ax.legend(loc="upper left", fontsize=TEXT, handlelength=2.6)
        self.panel = self.fig.add_subplot(grid[1])
        self.panel.axis("off")
        self.text = self.panel.text(0.0, 0.97, "", family="monospace", fontsize=TEXT, va="top")
        self.status = self.panel.text(0.0, 0.03, "", family="monospace", fontsize=TEXT, va="bottom", weight="bold")
        self.fig.subplots_adjust(left=0.0, right=0.99, top=0.93, bottom=0.02, wspace=0.0)

    def update(self, sequence: str = "zxy", t1: float = 30.0, t2: float = 60.0, t3: float = 20.0) -> GimbalView:
        """Draw the rotation ``R_a(t1) R_b(t2) R_c(t3)`` of ``sequence`` (angles in degrees)."""
        angles = np.array([t1, t2, t3], dtype=float)
        R = Ang2Rot(angles, sequence)
        a, b, c = ("xyz".index(ch) for ch in sequence.lower())
        axis1 = np.eye(3)[a]
        axis2 = Ang2Rot(np.array([t1, 0.0, 0.0]), sequence) @ np.eye(3)[b]
        axis3 = Ang2Rot(np.array([t1, t2, 0.0]), sequence) @ np.eye(3)[c]
        self.frame.set(R)
        for line, v in zip(self.rot_axes, (axis1, axis2, axis3)):
            line.set_data_3d([-1.2 * v[0], 1.2 * v[0]], [-1.2 * v[1], 1.2 * v[1]], [-1.2 * v[2], 1.2 * v[2]])

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", GimbalLockWarning)
            found = {k: Rot2Ang(R, sequence, solution=k) for k in self.solutions}
        proper = a == c
        key = abs(np.sin(np.deg2rad(t2))) if proper else abs(np.cos(np.deg2rad(t2)))
        locked, near = key <= LOCK_TOL, key <= NEAR_LOCK  # from the angle drawn, not from the matrix
        between = np.degrees(np.arccos(np.clip(abs(axis1 @ axis3), 0.0, 1.0)))
        shown = np.round(R, 3) + 0.0  # + 0.0 turns -0.0 into 0.0
        rows = "\n".join("  [" + "  ".join(f"{v:+.3f}" for v in row) + "]" for row in shown)
        recovered = "".join(f"{'Rot2Ang solution' if k == self.solutions[0] else '        solution'} {k}: "
                            f"({v[0]:6.1f},{v[1]:6.1f},{v[2]:6.1f})\n" for k, v in found.items())
        self.text.set_text(
            f"sequence '{sequence}'\n(t1, t2, t3) = ({t1:.0f}, {t2:.0f}, {t3:.0f}) deg\n\n"
            f"R = R_{sequence[0]}(t1) R_{sequence[1]}(t2) R_{sequence[2]}(t3) =\n{rows}\n\n{recovered}\n"
            f"{'|sin t2|' if proper else '|cos t2|'} = {key:.4f}\n"
            f"angle between 1st and 3rd axis: {between:.1f} deg\n"
            f"lock mask (tol {LOCK_TOL:g}): {'ON' if locked else 'off'}"
        )
        if locked or near:
            what = "AT GIMBAL LOCK" if locked else "NEAR GIMBAL LOCK"
            self.status.set_text(f"{what}: 1st and 3rd axes {'coincide' if locked else 'almost coincide'}"
                                 + ("\n(Rot2Ang: t3 = 0, rotation in t1)" if locked and caught else ""))
            self.status.set_color("#B00020" if locked else "#8A4B00")
        else:
            self.status.set_text("")
        state = ("at gimbal lock: the 1st and 3rd axes coincide" if locked
                 else f"near gimbal lock: the 1st and 3rd axes are {between:.0f} deg apart" if near
                 else f"the 1st and 3rd axes are {between:.0f} deg apart")
        sol1 = found[self.solutions[0]]
        self.alt_text = (f"3-D view of the frame rotated by '{sequence}' with (t1, t2, t3) = ({t1:.0f}, {t2:.0f}, "
                         f"{t3:.0f}) deg and its three rotation axes (1st black dashed, 2nd orange dash-dot, "
                         f"3rd pink dotted); {state}. Beside it the matrix and the angles Rot2Ang recovers, "
                         f"solution {self.solutions[0]} ({sol1[0]:.1f}, {sol1[1]:.1f}, {sol1[2]:.1f}) deg.")
        self.ax.set_title(f"'{sequence}': rotated frame x'y'z'\nand the three rotation axes", fontsize=TEXT)
        return self


def draw_gimbal(sequence: str = "zxy", t1: float = 30.0, t2: float = 60.0, t3: float = 20.0) -> Figure:
    """Figure of :class:`GimbalView` for one rotation (angles in degrees); ``fig.alt_text`` describes it."""
    view = GimbalView().update(sequence, t1, t2, t3)
    view.fig.alt_text = view.alt_text
    return view.fig


# --------------------------------------------------------------------------- Euler vs fixed


class EulerFixedView:
    """The same three angles applied about rotating axes (Euler) and about fixed axes.

    Panels: Euler ``sequence`` (``R_a R_b R_c``), fixed ``sequence``
    (``R_c R_b R_a``) and, when ``show_equivalence`` is on, fixed
    ``reversed(sequence)`` with the angles in reverse order (the instructor's
    notebook 01 shows it). Faint frames show the intermediate steps.
    """

    def __init__(self, figsize=(6.8, 3.4), dpi=100):
        self.fig = _detached_figure(figsize, dpi)
        self.axes = [self.fig.add_subplot(1, 3, k + 1, projection="3d") for k in range(3)]
        self.frames, self.steps = [], []
        for ax in self.axes:
            _unit_cube(ax, 1.1)
            for k in range(3):
                end = np.eye(3)[k]
                ax.plot([0, end[0]], [0, end[1]], [0, end[2]], color="0.75", lw=1)
            self.steps.append([_FramePlot(ax, ("", "", ""), lw=1.4, alpha=0.45, ls="--") for _ in range(2)])
            self.frames.append(_FramePlot(ax))
        self.note = self.fig.text(0.5, 0.01, "", ha="center", va="bottom", fontsize=TEXT, linespacing=1.3)
        self.caption = self.fig.text(0.5, 0.09, "dashed: the frame after the first and after the second rotation",
                                     ha="center", va="bottom", fontsize=TEXT, color="0.3")
        self.fig.subplots_adjust(left=0.0, right=1.0, top=0.86, bottom=0.1, wspace=0.0)

    def update(self, sequence: str = "zxy", t1: float = 30.0, t2: float = 40.0, t3: float = 20.0,
               show_equivalence: bool = False) -> EulerFixedView:
        """Draw both readings of ``(t1, t2, t3)`` for ``sequence`` (degrees)."""
        theta = np.array([t1, t2, t3], dtype=float)
        reverse = sequence[::-1]
        partial = [np.array([t1, 0.0, 0.0]), np.array([t1, t2, 0.0])]
        panels = [
            (Ang2Rot(theta, sequence), [Ang2Rot(p, sequence) for p in partial],
             f"Euler '{sequence}' (rotating axes)\nR = R{sequence[0]}(t1) R{sequence[1]}(t2) R{sequence[2]}(t3)"),
            (RotAngConvFix(theta, sequence), [RotAngConvFix(p, sequence) for p in partial],
             f"fixed '{sequence}' (fixed axes)\nR = R{sequence[2]}(t3) R{sequence[1]}(t2) R{sequence[0]}(t1)"),
            (RotAngConvFix(theta[::-1], reverse), [RotAngConvFix(np.r_[t3, 0.0, 0.0], reverse),
                                                   RotAngConvFix(np.r_[t3, t2, 0.0], reverse)],
             f"fixed '{reverse}',\nangles (t3, t2, t1)"),
        ]
        for k, (R, steps, title) in enumerate(panels):
            self.frames[k].set(R)
            for plot, S in zip(self.steps[k], steps):
                plot.set(S)
            self.axes[k].set_title(title, fontsize=TEXT)
            self.axes[k].set_visible(k < 2 or show_equivalence)
            width = 1 / 3 if show_equivalence else 1 / 2  # two panels share the width when the third is off
            bottom = 0.19 if show_equivalence else 0.13  # above the caption and the one or two lines of the note
            self.axes[k].set_position([k * width, bottom, width, 0.86 - bottom])
        self.caption.set_y(0.135 if show_equivalence else 0.075)
        same = np.abs(panels[0][0] - panels[2][0]).max()
        differ = np.abs(panels[0][0] - panels[1][0]).max()
        self.note.set_text(  # the third panel's comparison on a line of its own: one line would not fit
            f"(t1, t2, t3) = ({t1:.0f}, {t2:.0f}, {t3:.0f}) deg;  max |Euler - fixed '{sequence}'| = {differ:.3f}"
            + (f"\nmax |Euler '{sequence}' - fixed '{reverse}' reversed| = {same:.0e}" if show_equivalence else "")
        )
        self.alt_text = (f"Frames rotated by (t1, t2, t3) = ({t1:.0f}, {t2:.0f}, {t3:.0f}) deg, in 3-D: as Euler angles "
                         f"'{sequence}' (about the rotating axes) and as fixed angles '{sequence}' (about the fixed "
                         f"axes), which differ by up to {differ:.2f} in a matrix entry"
                         + (f"; and as fixed angles '{reverse}' with the angles in reverse order, which differ from "
                            f"the Euler view by {same:.0e}" if show_equivalence else "")
                         + ". Dashed: the frame after the first and after the second rotation.")
        return self


def draw_euler_vs_fixed(sequence: str = "zxy", t1: float = 30.0, t2: float = 40.0, t3: float = 20.0,
                        show_equivalence: bool = False) -> Figure:
    """Figure of :class:`EulerFixedView` for one angle triple (degrees); ``fig.alt_text`` describes it."""
    view = EulerFixedView().update(sequence, t1, t2, t3, show_equivalence)
    view.fig.alt_text = view.alt_text
    return view.fig


# --------------------------------------------------------------------------- the subject


def _stick(S: str) -> list[tuple[str, str]]:
    """Stick-figure pieces of one leg as pairs of point names."""
    return [(f"{S}ASI", f"{S}TRO"), (f"{S}TRO", f"{S}KNEE"), (f"{S}KNEE", f"{S}ANKLE"),
            (f"{S}ANKLE", f"{S}HEE"), (f"{S}HEE", f"{S}MTH"), (f"{S}MTH", f"{S}ANKLE")]


class SubjectView:
    """Markers, a stick figure and the segment frames of both legs at one frame.

    Everything is computed once for the whole trial in ``__init__``; ``update``
    only moves the artists.  ``cycle`` = (start, end) frames of the gait cycle
    for the % shown; ``plates`` = ``Trial.plate_corners``, outlined on the floor.
    """

    def __init__(self, markers: Mapping, rate: float, cycle: tuple[int, int] | None = None,
                 plates: Mapping | None = None, figsize=(6.8, 3.8), dpi=100, axis_length: float = 120.0):
        self.markers = {k: np.asarray(v, dtype=float) for k, v in markers.items()}
        self.n_frames = next(iter(self.markers.values())).shape[0]
        self.rate = rate
        self.percent = cycle_percent(self.n_frames, *cycle) if cycle else None
        self.frames = {side: segment_frames(self.markers, side) for side in "LR"}
        self.angles = {(side, joint): clinical_angles(Rot2Ang(R, "zxy"), joint, side)
                       for side in "LR" for joint, R in joint_rotations({s: R for s, (R, _) in self.frames[side].items()}).items()}
        points = dict(self.markers)
        for S in "LR":
            points[f"{S}KNEE"] = (points[f"{S}LFC"] + points[f"{S}MFC"]) / 2
            points[f"{S}ANKLE"] = (points[f"{S}LMA"] + points[f"{S}MMA"]) / 2
            points[f"{S}MTH"] = (points[f"{S}FOO"] + points[f"{S}TOE"]) / 2
        self.points = points
        self.axis_length = axis_length
        pelvis = ["RASI", "LASI", "LPSI", "RPSI", "RASI"]
        self.pieces = {"pelvis": list(zip(pelvis[:-1], pelvis[1:]))} | {S: _stick(S) for S in "LR"}

        self.fig = _detached_figure(figsize, dpi)
        grid = self.fig.add_gridspec(1, 2, width_ratios=(1.3, 1.0))
        self.ax = self.fig.add_subplot(grid[0], projection="3d")
        stack = np.stack(list(self.markers.values()))  # [markers, frames, 3]; gaps are NaN
        finite = np.isfinite(stack)
        spread = np.where(finite, stack, -np.inf).max(axis=0) - np.where(finite, stack, np.inf).min(axis=0)
        spread = np.where(np.isfinite(spread), spread, 0.0)  # a frame with no marker at all spreads nothing
        self.half = 0.5 * spread.max(axis=0) + 120.0  # per axis, over the whole trial (mm)
        self.ax.set_box_aspect(2 * self.half, zoom=1.3)  # one scale on all axes, a box the subject's shape
        self.ax.set_axis_off()  # panes, grid and ticks cost about 40 ms per redraw
        self.ax.view_init(elev=12, azim=20)  # mostly from the subject's left: the sagittal plane
        self.plate_labels = []
        for number, corners in (plates or {}).items():
            ring = np.vstack([corners, corners[:1]])
            self.ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="0.6", lw=1)
            centre = corners.mean(axis=0)
            self.plate_labels.append((centre, self.ax.text(*centre, f"plate {number}", color="0.35", fontsize=TEXT,
                                                           ha="center")))
        self.dots = self.ax.plot([], [], [], ls="none", marker=".", ms=4, color="0.35")[0]
        styles = {"pelvis": ("0.15", "-"), "L": ("0.15", "-"), "R": ("0.45", "--")}
        self.sticks = {key: self.ax.plot([], [], [], color=styles[key][0], ls=styles[key][1], lw=2)[0]
                       for key in self.pieces}
        self.axes_lines = [self.ax.plot([], [], [], color=c, lw=1.5)[0] for c in AXIS_COLORS]
        self.panel = self.fig.add_subplot(grid[1])
        self.panel.axis("off")
        self.text = self.panel.text(0.0, 0.97, "", family="monospace", fontsize=TEXT, va="top")
        self.fig.subplots_adjust(left=0.0, right=0.99, top=0.99, bottom=0.01, wspace=0.0)

    def update(self, frame: int = 0) -> SubjectView:
        """Draw frame ``frame`` (0-based)."""
        if not 0 <= frame < self.n_frames:
            raise ValueError(f"frame: expected 0 <= frame < {self.n_frames}, got {frame}")
        xyz = np.array([m[frame] for m in self.markers.values()])
        self.dots.set_data_3d(xyz[:, 0], xyz[:, 1], xyz[:, 2])
        for key, pairs in self.pieces.items():
            starts = np.array([self.points[a][frame] for a, _ in pairs])
            ends = np.array([self.points[b][frame] for _, b in pairs])
            self.sticks[key].set_data_3d(*_segments_line(starts, ends))
        for k, line in enumerate(self.axes_lines):
            origins = np.array([self.frames[s][seg][1][frame] for s in "LR" for seg in SEGMENTS])
            dirs = np.array([self.frames[s][seg][0][frame][:, k] for s in "LR" for seg in SEGMENTS])
            line.set_data_3d(*_segments_line(origins, origins + self.axis_length * dirs))
        centre = np.nanmean(xyz, axis=0)
        for setter, c, half in zip((self.ax.set_xlim, self.ax.set_ylim, self.ax.set_zlim), centre, self.half):
            setter(c - half, c + half)
        for where, label in self.plate_labels:  # a plate's name only while the plate is in view (never cut off)
            label.set_visible(bool(np.all(np.abs(where[:2] - centre[:2]) < 0.7 * self.half[:2])))
        when = f"frame {frame} ({frame / self.rate:.3f} s)"
        if self.percent is not None:
            when += f", {self.percent[frame]:.0f}% of the cycle"
        lines = [when, "", "joint angles (deg)   L       R"]
        names = {"hip": ("flexion", "adduction", "int. rot."), "knee": ("flexion", "adduction", "int. rot."),
                 "ankle": ("dorsiflexion", "inversion", "int. rot.")}
        for joint in JOINTS:
            for k, label in enumerate(names[joint]):
                left, right = self.angles["L", joint][frame, k], self.angles["R", joint][frame, k]
                lines.append(f"{joint:5s} {label:13s}{left:7.1f} {right:7.1f}")
        lines += ["", "segment axes: x vermillion,", "  y green, z blue", "left leg solid, right dashed"]
        self.text.set_text("\n".join(lines))
        knee = [self.angles[s, "knee"][frame, 0] for s in "LR"]
        hip = [self.angles[s, "hip"][frame, 0] for s in "LR"]
        self.alt_text = (f"The subject in 3-D at {when}: markers, the stick figure (left leg solid, right leg dashed) "
                         f"and the x, y, z axes of the pelvis, thighs, shanks and feet. Hip flexion left {hip[0]:.0f}, "
                         f"right {hip[1]:.0f} deg; knee flexion left {knee[0]:.0f}, right {knee[1]:.0f} deg "
                         "(all nine angles of both sides in the table beside it).")
        return self


def draw_subject(markers: Mapping, rate: float, frame: int = 0, cycle: tuple[int, int] | None = None,
                 plates: Mapping | None = None) -> Figure:
    """Figure of :class:`SubjectView` at one frame (``plates``: ``Trial.plate_corners``, drawn on the floor);
    ``fig.alt_text`` describes it."""
    view = SubjectView(markers, rate, cycle, plates).update(frame)
    view.fig.alt_text = view.alt_text
    return view.fig
