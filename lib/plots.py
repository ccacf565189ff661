"""Figures of the workbook: joint angles over the gait cycle, static-offset comparison.

Plain functions that take arrays and return a matplotlib ``Figure``; the
notebooks call them (no drawing code is copied into notebooks).  Labels are in
English; angles in degrees; the x axis is % of the gait cycle
(:func:`lib.events.cycle_percent`), shown from 0 to 100 % (frames of the
neighbouring cycles fall outside and are not shown).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from lib.joints import CLINICAL_LABELS, JOINTS

#: Gait-laboratory colour convention: left red, right green.
SIDE_COLORS = {"L": "tab:red", "R": "tab:green"}
SIDE_NAMES = {"L": "left", "R": "right"}
#: The three ZXY angles: rotation axis and anatomical plane.
AXES = (("Z", "sagittal"), ("X", "frontal"), ("Y", "transverse"))


def angle_label(joint: str, k: int) -> str:
    """Y-axis label of ZXY angle ``k`` of ``joint`` with its clinical sign, e.g. 'flexion (+) / extension'."""
    pos, neg = CLINICAL_LABELS[joint][k]
    return f"{pos} (+) / {neg} (deg)"


def _mark_events(ax, events):
    for label, (x, style) in (events or {}).items():
        ax.axvline(x, color=SIDE_COLORS.get(label[:1], "0.5"), ls=style, lw=0.8, alpha=0.8)


def plot_gait_angles(percent, angles: dict, events: dict | None = None, title: str | None = None):
    """Hip, knee and ankle angles of both sides against % of the gait cycle.

    Parameters
    ----------
    percent : ndarray, shape (nframes,)
        Each frame's % of the gait cycle.
    angles : dict
        ``(side, joint) -> ndarray [nframes, 3]``: ZXY angles with clinical signs
        (:func:`lib.joints.clinical_angles`), side ``'L'``/``'R'``.
    events : dict, optional
        ``label -> (percent, linestyle)`` drawn as vertical lines; a label starting
        with ``'L'`` or ``'R'`` takes that side's colour.
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
        A 3 x 3 grid: rows hip, knee, ankle; columns Z (sagittal), X (frontal), Y (transverse).
    """
    fig, axs = plt.subplots(3, 3, figsize=(11, 8.5), sharex=True)
    shown = (percent >= 0) & (percent <= 100)
    for row, joint in enumerate(JOINTS):
        for col, (axis, plane) in enumerate(AXES):
            ax = axs[row, col]
            for side in "LR":
                if (side, joint) in angles:
                    ax.plot(percent[shown], angles[side, joint][shown, col], color=SIDE_COLORS[side],
                            label=SIDE_NAMES[side])
            ax.axhline(0, color="0.75", lw=0.6)
            _mark_events(ax, events)
            ax.set_ylabel(f"{joint}\n{angle_label(joint, col)}", fontsize="small")
            if row == 0:
                ax.set_title(f"{axis}: {plane} plane")
            if row == 2:
                ax.set_xlabel("% gait cycle")
            ax.set_xlim(0, 100)
    axs[0, 0].legend(fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def largest_difference(before: np.ndarray, after: np.ndarray, within=None) -> tuple[int, float]:
    """Frame and value of the largest ``|after - before|``.

    Parameters
    ----------
    before, after : ndarray, shape (nframes,)
    within : ndarray of bool, shape (nframes,), optional
        Frames to consider (default all); NaN frames are ignored.

    Returns
    -------
    frame : int
    difference : float
        ``after - before`` at that frame.
    """
    diff = np.asarray(after, dtype=float) - np.asarray(before, dtype=float)
    size = np.abs(diff)
    if within is not None:
        size = np.where(within, size, np.nan)
    k = int(np.nanargmax(size))
    return k, float(diff[k])


def plot_offset(percent, before: np.ndarray, after: np.ndarray, joint: str, side: str, labels=None):
    """One joint's three ZXY angles without and with the static offset removed.

    Parameters
    ----------
    percent : ndarray, shape (nframes,)
        Each frame's % of the gait cycle.
    before, after : ndarray, shape (nframes, 3)
        Clinical ZXY angles without and with the offset removed.
    joint : {'hip', 'knee', 'ankle'}
    side : {'L', 'R'}
    labels : tuple of str, optional
        Legend entries for ``before`` and ``after``.

    Returns
    -------
    fig : matplotlib.figure.Figure
        Three axes (Z, X, Y); an arrow marks the frame of the largest difference,
        annotated with its value.
    """
    labels = labels or ("without offset", "offset removed")
    fig, axs = plt.subplots(1, 3, figsize=(12, 3.4))
    color = SIDE_COLORS[side]
    in_cycle = (percent >= 0) & (percent <= 100)
    for col, (axis, plane) in enumerate(AXES):
        ax = axs[col]
        ax.plot(percent[in_cycle], before[in_cycle, col], color=color, ls="--", lw=1.2, label=labels[0])
        ax.plot(percent[in_cycle], after[in_cycle, col], color=color, lw=1.8, label=labels[1])
        k, d = largest_difference(before[:, col], after[:, col], within=in_cycle)
        ax.annotate("", xy=(percent[k], after[k, col]), xytext=(percent[k], before[k, col]),
                    arrowprops=dict(arrowstyle="->", color="black", lw=1.2))
        late = percent[k] > 70  # put the text on the side with room
        ax.annotate(f"{d:+.1f} deg at {percent[k]:.0f}%", xy=(percent[k], (before[k, col] + after[k, col]) / 2),
                    xytext=(-6 if late else 6, 0), textcoords="offset points", va="center",
                    ha="right" if late else "left", fontsize="small")
        ax.axhline(0, color="0.75", lw=0.6)
        ax.set_title(f"{axis}: {plane}")
        ax.set_xlabel("% gait cycle")
        ax.set_ylabel(angle_label(joint, col), fontsize="small")
        ax.set_xlim(0, 100)
    axs[0].legend(fontsize="small")
    fig.suptitle(f"{SIDE_NAMES[side]} {joint}")
    fig.tight_layout()
    return fig
