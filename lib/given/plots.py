"""Figures of the workbook: joint angles over the gait cycle, static-offset comparison; how a figure is shown.

Plain functions that take arrays and return a matplotlib ``Figure``; the
notebooks call them (no drawing code is copied into notebooks).  Labels are in
English; angles in degrees; the x axis is % of the gait cycle
(:func:`lib.given.events.cycle_percent`), shown from 0 to 100 % (frames of the
neighbouring cycles fall outside and are not shown).

Readable by everyone: the two sides differ in hue, lightness *and* line style
(:data:`SIDE_COLORS`, :data:`SIDE_STYLES`; the pair stays apart under the three
colour-vision deficiencies, ``tests/test_plots.py``) and each curve is labelled
``L``/``R`` where it ends; figures are at most 6.8 in wide (680 px: a page column) with 9-pt text, so
that a page shows them near full size; each builder sets ``fig.alt_text``, a
description of what the figure shows computed from its data, and :func:`show`
displays a figure as a 2x PNG carrying that text.
"""

from __future__ import annotations

import io
import os

import matplotlib.pyplot as plt
import numpy as np

from lib.given.anatomy import CLINICAL_LABELS, JOINTS

#: The student draws 習題三's figure: the edition leaves out the instructor's (``make student``)
__solution_only__ = ("plot_offset", "_arrow_frames")

#: Left and right: Okabe & Ito's blue and orange (apart in hue and lightness for every colour vision) ...
SIDE_COLORS = {"L": "#0072B2", "R": "#E69F00"}
#: ... and a line style each, so that the sides never depend on colour alone.
SIDE_STYLES = {"L": "-", "R": "--"}
FONT = {"font.size": 9}
SIDE_NAMES = {"L": "left", "R": "right"}
#: The three ZXY angles: rotation axis and anatomical plane.
AXES = (("Z", "sagittal"), ("X", "frontal"), ("Y", "transverse"))


def angle_label(joint: str, k: int, lines: int = 1) -> str:
    """Y-axis label of ZXY angle ``k`` of ``joint`` with its clinical sign, e.g. 'flexion (+) / extension (deg)'
    (``lines=2``: broken after the positive direction, for a panel that is wider than tall)."""
    pos, neg = CLINICAL_LABELS[joint][k]
    return f"{pos} (+)" + ("\n" if lines == 2 else " ") + f"/ {neg} (deg)"


def _mark_events(ax, events):
    """Vertical lines at the events (side colour, the event's style); the legend names them."""
    lines = {}
    for label, (x, style) in (events or {}).items():
        line = ax.axvline(x, color=SIDE_COLORS.get(label[:1], "0.5"), ls=style, lw=0.9, alpha=0.9)
        if 0 <= x <= 100:  # the legend names only the events the panels show
            lines[label] = line
    return lines


def _label_end(ax, x, y, side):
    """``L`` or ``R`` beside the last point of a curve, in the side's colour (moved apart later by
    :func:`_spread_end_labels` when two ends meet)."""
    finite = np.flatnonzero(np.isfinite(y))
    if finite.size:
        k = finite[-1]
        return ax.annotate(side, (x[k], y[k]), xytext=(3, 0), textcoords="offset points", va="center", fontsize=9,
                           weight="bold", color=SIDE_COLORS[side])
    return None


def _spread_end_labels(fig, labels) -> None:
    """Move the end labels of one panel apart vertically where they would overlap (``fig`` drawn once with its
    final layout and limits: the labels' offsets move nothing else, so one draw serves every panel)."""
    labels = [a for a in labels if a is not None]
    if len(labels) < 2:
        return
    gap = 1.15 * max(a.get_fontsize() for a in labels) * fig.dpi / 72  # pixels between two labels' centres
    ys = [a.axes.transData.transform(a.xy)[1] for a in labels]
    order = np.argsort(ys)
    placed = [ys[order[0]]]
    for k in order[1:]:
        placed.append(max(ys[k], placed[-1] + gap))
    shift = (np.mean(ys) - np.mean(placed))  # keep the pair centred where the curves end
    for k, y in zip(order, placed):
        labels[k].xyann = (3, (y + shift - ys[k]) * 72 / fig.dpi)


def _range_note(values, percent) -> str:
    k_max, k_min = int(np.nanargmax(values)), int(np.nanargmin(values))
    return f"{values[k_max]:.0f} deg at {percent[k_max]:.0f}% (largest), {values[k_min]:.0f} at {percent[k_min]:.0f}%"


def content_extent(rgb) -> list[float]:
    """The share of an image's width and height that its content (anything not near-white) spans: ``[w, h]``.

    A figure a third of which is empty space has ``h`` (or ``w``) near 0.67."""
    dark = np.asarray(rgb)[..., :3].sum(axis=-1, dtype=np.uint16) < 3 * 245  # the mean of R, G, B below 245
    rows, cols = np.flatnonzero(dark.any(axis=1)), np.flatnonzero(dark.any(axis=0))
    if rows.size == 0:
        return [0.0, 0.0]
    return [round((cols[-1] - cols[0] + 1) / dark.shape[1], 3), round((rows[-1] - rows[0] + 1) / dark.shape[0], 3)]


def saved_region(fig, renderer):
    """The part of ``fig`` that :func:`show` saves, in display pixels: the tight box, or the figure itself when
    the tight box is wider than the figure (3-D labels far outside)."""
    from matplotlib.transforms import Bbox

    tight = fig.get_tightbbox(renderer)
    if tight.width > fig.get_figwidth() + 1e-6:
        return fig.bbox
    return Bbox(fig.dpi_scale_trans.transform(tight.get_points()))


def text_layout(fig, whole: bool = False) -> dict:
    """Where a figure's text falls: the smallest text, text cut off, and pairs of texts that overlap.

    Every visible, non-empty :class:`matplotlib.text.Text` counts (titles, labels, tick labels, legends,
    annotations, 3-D labels).  Sizes are CSS pixels of the figure shown at its own size (1 pt = 1/72 in at
    the figure's dpi, as :func:`show` displays it).  ``whole``: the image is the whole figure (a player's
    frame), not the part :func:`show` saves.

    Returns
    -------
    layout : dict
        ``min_text_px`` (float), ``cut`` (list of str: texts not wholly inside the saved image),
        ``overlaps`` (list of [str, str]: texts whose boxes share more than a fifth of the smaller one) and
        ``on_curves`` (list of str: texts inside a 2-D plot that a data curve runs through) and ``texts`` (every
        text drawn, once each, in drawing order: what the figure says in words and numbers, which the student
        edition's answer scan reads).
    """
    from matplotlib.text import Text

    drawn, draw = [], Text.draw

    def record(self, renderer):  # only what is drawn counts (tick labels beyond the limits are not), where it is
        draw(self, renderer)  # drawn (a 3-D label's 2-D position holds only while it is drawn)
        if self.get_visible() and self.get_text().strip():
            drawn.append((self, self.get_window_extent(renderer)))

    Text.draw = record
    try:
        fig.canvas.draw()
    finally:
        Text.draw = draw
    renderer = fig.canvas.get_renderer()
    region = fig.bbox if whole else saved_region(fig, renderer)
    texts = []
    for t, box in drawn:
        if box.width <= 0 or box.height <= 0:
            continue
        texts.append((t.get_text().strip().replace("\n", " "), box, t.get_fontsize() * fig.dpi / 72))
    cut = [name for name, box, _ in texts
           if box.x0 < region.x0 - 1 or box.y0 < region.y0 - 1 or box.x1 > region.x1 + 1 or box.y1 > region.y1 + 1]
    overlaps = []
    for i, (a, box_a, _) in enumerate(texts):
        for b, box_b, _ in texts[i + 1:]:
            w = min(box_a.x1, box_b.x1) - max(box_a.x0, box_b.x0)
            h = min(box_a.y1, box_b.y1) - max(box_a.y0, box_b.y0)
            if w > 0 and h > 0 and w * h > 0.2 * min(box_a.width * box_a.height, box_b.width * box_b.height):
                overlaps.append([a, b])
    on_curves = []  # a note or label inside a plot that sits on a data curve (a line of 10 points or more)
    for t, box in drawn:
        ax = t.axes
        if ax is None or ax.name == "3d" or not ax.bbox.contains(*box.get_points().mean(axis=0)):
            continue
        inner = box.expanded(0.9, 0.8)
        for line in ax.get_lines():
            xy = line.get_xydata()
            if not line.get_visible() or len(xy) < 10:
                continue
            points = line.get_transform().transform(xy)
            points = points[np.isfinite(points).all(axis=1)]
            if inner.count_contains(points):
                on_curves.append(t.get_text().strip())
                break
    layout = {"min_text_px": round(min((px for *_, px in texts), default=0.0), 2), "cut": cut, "overlaps": overlaps,
              "on_curves": on_curves, "texts": list(dict.fromkeys(name for name, _, _ in texts))}
    if whole:  # the frame as a player stores it
        layout["filled"] = content_extent(np.asarray(fig.canvas.buffer_rgba()))
    return layout


#: ``HMA_FIGURES=draft`` (set by the grader's runs, :func:`lib.given.nbrun.execute_each`, outside the ✏️ cells):
#: :func:`show` draws every figure once and keeps no picture, a player computes every frame and draws the first
#: and the last, a slider's picture is drawn and not encoded -- the drawing code runs on the student's results as
#: always; the PNGs nobody reads are not made.
DRAFT = "HMA_FIGURES"


def draft() -> bool:
    """True in a run whose figures are drawn but not kept (:data:`DRAFT`)."""
    return os.environ.get(DRAFT) == "draft"


def show(fig, alt: str | None = None) -> None:
    """Display ``fig`` in the notebook as a 2x PNG (sharp on high-density screens and when zoomed), shown at
    its own size, with ``alt`` (default ``fig.alt_text``) as the image's text alternative; then close it.

    The alt text travels in the output's metadata (``image/png``), where the
    course site's builder (``tools/build_book.py``) puts it on the ``<img>``.  In a :func:`draft` run the
    figure is drawn once and nothing is displayed.
    """
    from IPython.display import Image, display
    from PIL import Image as PILImage

    if draft():
        fig.canvas.draw()
        plt.close(fig)
        return

    def render(**kwargs):
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=2 * fig.dpi, facecolor="white", **kwargs)
        return PILImage.open(io.BytesIO(buffer.getvalue())).convert("RGB")

    layout = text_layout(fig)  # measured on the figure as saved: the site and the tests read it
    picture = render(bbox_inches="tight")
    if picture.size[0] > 2 * fig.get_figwidth() * fig.dpi:  # text beyond the figure (3-D labels): keep its width
        picture = render()
    plt.close(fig)
    width, height = picture.size
    layout["filled"] = content_extent(picture)
    text = alt if alt is not None else getattr(fig, "alt_text", None)
    meta = {"width": width // 2, "height": height // 2, "layout": layout} | ({"alt": text} if text else {})
    display(Image(data=light_png(picture), format="png"), metadata={"image/png": meta})


def light_png(picture) -> bytes:
    """A PIL image as a PNG of 256 colours (deterministic): line art stays sharp, a page stays light.

    zlib's level 6, not ``optimize`` (level 9): measured on the course's figures, 9 took 8 times as long for
    8 % fewer bytes, and every notebook run (the book, the tests, ``make submit``, grading) pays it."""
    from PIL import Image as PILImage

    out = io.BytesIO()
    picture.convert("RGB").quantize(colors=256, method=PILImage.Quantize.MEDIANCUT,
                                    dither=PILImage.Dither.NONE).save(out, format="png", compress_level=6)
    return out.getvalue()


def plot_gait_angles(percent, angles: dict, events: dict | None = None, title: str | None = None):
    """Hip, knee and ankle angles of both sides against % of the gait cycle.

    Parameters
    ----------
    percent : ndarray, shape (nframes,)
        Each frame's % of the gait cycle.
    angles : dict
        ``(side, joint) -> ndarray [nframes, 3]``: ZXY angles with clinical signs
        (:func:`lib.given.anatomy.clinical_angles`), side ``'L'``/``'R'``.
    events : dict, optional
        ``label -> (percent, linestyle)`` drawn as vertical lines; a label starting
        with ``'L'`` or ``'R'`` takes that side's colour.
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
        A 3 x 3 grid: rows hip, knee, ankle; columns Z (sagittal), X (frontal), Y (transverse).
    """
    with plt.rc_context(FONT):
        fig, axs = plt.subplots(3, 3, figsize=(6.8, 8.4), sharex=True)
        shown = (percent >= 0) & (percent <= 100)
        notes, ends, handles = [], [], {}
        for row, joint in enumerate(JOINTS):
            for col, (axis, plane) in enumerate(AXES):
                ax = axs[row, col]
                panel = []
                for side in "LR":
                    if (side, joint) in angles:
                        y = angles[side, joint][shown, col]
                        handles[SIDE_NAMES[side]] = ax.plot(percent[shown], y, color=SIDE_COLORS[side],
                                                            ls=SIDE_STYLES[side], lw=1.6)[0]
                        panel.append(_label_end(ax, percent[shown], y, side))
                        if col == 0:
                            notes.append(f"{SIDE_NAMES[side]} {joint} {CLINICAL_LABELS[joint][0][0]}: "
                                         + _range_note(y, percent[shown]))
                ends.append(panel)
                ax.axhline(0, color="0.75", lw=0.6)
                handles |= _mark_events(ax, events)
                ax.set_ylabel(f"{joint}\n{angle_label(joint, col)}", fontsize=8)
                if row == 0:
                    ax.set_title(f"{axis}: {plane} plane")
                if row == 2:
                    ax.set_xlabel("% gait cycle")
                ax.set_xlim(0, 100)
        if title:
            fig.suptitle(title)
        fig.tight_layout(rect=(0, 0.06, 1, 1))  # the legend (sides and events) below the grid, off the curves
        fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=3, fontsize=8, handlelength=2.6,
                   frameon=False)
        fig.canvas.draw()  # the limits and the layout, as shown
        for panel in ends:
            _spread_end_labels(fig, panel)
    sides = " and ".join(f"{SIDE_NAMES[s]} ({'solid' if SIDE_STYLES[s] == '-' else 'dashed'}, "
                         f"{'blue' if s == 'L' else 'orange'})" for s in "LR")
    events_text = "; ".join(f"{label} at {x:.0f}%" for label, (x, _) in (events or {}).items())
    fig.alt_text = (f"{title + ': ' if title else ''}a 3 by 3 grid of hip, knee and ankle angles (rows) in the sagittal, "
                    f"frontal and transverse planes (columns) over the gait cycle, {sides} legs. "
                    + ". ".join(notes) + (f". Events: {events_text}." if events_text else "."))
    return fig


def _arrow_frames(arrows, n_frames: int) -> list:
    """``arrows`` of :func:`plot_offset` checked: three frame indices (or None) in ``[0, n_frames)``."""
    if arrows is None:
        return [None, None, None]
    marks = list(arrows)
    if len(marks) != 3:
        raise ValueError(f"arrows: expected one frame per axis (3), got {len(marks)}")
    for k in marks:
        if k is not None and not (isinstance(k, (int, np.integer)) and 0 <= k < n_frames):
            raise ValueError(f"arrows: expected frame indices 0 to {n_frames - 1} (or None), got {k!r}")
    return [None if k is None else int(k) for k in marks]


def plot_offset(percent, before: np.ndarray, after: np.ndarray, joint: str, side: str, arrows=None, labels=None):
    """One joint's three ZXY angles without and with the static offset removed.

    Parameters
    ----------
    percent : ndarray, shape (nframes,)
        Each frame's % of the gait cycle.
    before, after : ndarray, shape (nframes, 3)
        Clinical ZXY angles without and with the offset removed.
    joint : {'hip', 'knee', 'ankle'}
    side : {'L', 'R'}
    arrows : sequence of 3 int or None, optional
        For each axis (Z, X, Y), the frame where an arrow goes from ``before`` to
        ``after``, annotated with ``after - before`` there; None (default) or a None
        entry: no arrow on that axis.  The figure draws them where it is told.
    labels : tuple of str, optional
        Legend entries for ``before`` and ``after``.

    Returns
    -------
    fig : matplotlib.figure.Figure
        Three axes (Z, X, Y); ``fig.alt_text`` describes the curves and the arrows.

    Raises
    ------
    ValueError
        ``arrows`` is not three frame indices (or None) within the trial.
    """
    labels = labels or ("without offset", "offset removed")
    marks = _arrow_frames(arrows, len(before))
    color = SIDE_COLORS[side]
    in_cycle = (percent >= 0) & (percent <= 100)
    notes = []
    with plt.rc_context(FONT):
        fig, axs = plt.subplots(3, 1, figsize=(6.4, 7.0), sharex=True)
        for col, (axis, plane) in enumerate(AXES):
            ax = axs[col]
            ax.plot(percent[in_cycle], before[in_cycle, col], color=color, ls="--", lw=1.3, label=labels[0])
            ax.plot(percent[in_cycle], after[in_cycle, col], color=color, lw=2.0, label=labels[1])
            k = marks[col]
            title = f"{axis}: {plane}"
            if k is not None:
                d = after[k, col] - before[k, col]
                ax.annotate("", xy=(percent[k], after[k, col]), xytext=(percent[k], before[k, col]),
                            arrowprops=dict(arrowstyle="->", color="black", lw=1.2))
                title += f";  arrow: {d:+.1f} deg at {percent[k]:.0f}%"  # the note in the title, off the curves
                notes.append(f"{axis} ({CLINICAL_LABELS[joint][col][0]}) {d:+.1f} deg at {percent[k]:.0f}%")
            ax.axhline(0, color="0.75", lw=0.6)
            ax.set_title(title, fontsize=9)
            ax.set_ylabel(angle_label(joint, col, lines=2), fontsize=8)
            ax.set_xlim(0, 100)
        axs[-1].set_xlabel("% gait cycle")
        fig.suptitle(f"{SIDE_NAMES[side]} {joint}")
        fig.tight_layout(rect=(0, 0.05, 1, 1))
        fig.legend(*axs[0].get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8, handlelength=2.6,
                   frameon=False)
    fig.alt_text = (f"{SIDE_NAMES[side]} {joint}: its three ZXY angles over the gait cycle, {labels[0]} (dashed) "
                    f"and {labels[1]} (solid)" + (f"; arrows at: {', '.join(notes)}." if notes else "; no arrows."))
    return fig


#: Curves of one figure told apart by colour (Okabe & Ito's palette) and line style together.
PALETTE = ("#000000", "#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00")
STYLES = ("-", "--", "-.", ":", (0, (6, 2, 1, 2, 1, 2)), (0, (1, 1)))


def plot_angle_sets(percent, sets: dict, joint: str, side: str, title: str | None = None):
    """Several versions of one joint's three clinical ZXY angles over the gait cycle, one figure.

    Parameters
    ----------
    percent : ndarray, shape (nframes,)
    sets : dict
        ``label -> ndarray [nframes, 3]`` (clinical angles), at most six; each gets
        its own colour *and* line style.
    joint : {'hip', 'knee', 'ankle'}
    side : {'L', 'R'}
    title : str, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
        Three axes (Z, X, Y); ``fig.alt_text`` names the curves and the largest
        spread between them on each axis.
    """
    if not 1 <= len(sets) <= len(STYLES):
        raise ValueError(f"sets: expected 1 to {len(STYLES)} curves, got {len(sets)}")
    shown = (percent >= 0) & (percent <= 100)
    stack = np.stack(list(sets.values()))[:, shown]  # [curves, frames, 3]
    spread = np.nanmax(np.nanmax(stack, axis=0) - np.nanmin(stack, axis=0), axis=0)
    with plt.rc_context(FONT):
        fig, axs = plt.subplots(3, 1, figsize=(6.8, 7.0), sharex=True)
        for col, (axis, plane) in enumerate(AXES):
            ax = axs[col]
            for k, (label, angles) in enumerate(sets.items()):
                ax.plot(percent[shown], angles[shown, col], color=PALETTE[k], ls=STYLES[k], lw=1.7, label=label)
            ax.axhline(0, color="0.8", lw=0.6)
            ax.set_title(f"{axis}: {plane} (largest spread {spread[col]:.1f} deg)", fontsize=9)
            ax.set_ylabel(angle_label(joint, col, lines=2), fontsize=8)
            ax.set_xlim(0, 100)
        axs[-1].set_xlabel("% gait cycle")
        fig.suptitle(title or f"{SIDE_NAMES[side]} {joint}")
        rows = (len(sets) + 1) // 2
        fig.tight_layout(rect=(0, 0.035 * rows + 0.01, 1, 1))  # the legend below, off the curves
        fig.legend(*axs[0].get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8, handlelength=3.2,
                   frameon=False)
    fig.alt_text = (f"{title or SIDE_NAMES[side] + ' ' + joint}: the three ZXY angles of the {SIDE_NAMES[side]} {joint} "
                    f"over the gait cycle, {len(sets)} versions ({', '.join(sets)}); the largest spread between them "
                    f"is {spread[0]:.1f} deg in Z, {spread[1]:.1f} in X and {spread[2]:.1f} in Y.")
    return fig


def plot_differences(frames, differences: dict, step: float | None = None, title: str = ""):
    """Differences of angles from a reference (e.g. a model's), per frame, one panel per angle component.

    Parameters
    ----------
    frames : ndarray, shape (nframes,)
        The x axis (frame numbers).
    differences : dict
        ``label -> ndarray [nframes, 3]`` in degrees (flexion, adduction, rotation), at most six curves.
    step : float, optional
        The reference's resolution (degrees); a grey band of ± half a step is drawn.
    title : str

    Returns
    -------
    fig : matplotlib.figure.Figure
        ``fig.alt_text`` gives the largest difference of each component.
    """
    if not 1 <= len(differences) <= len(STYLES):
        raise ValueError(f"differences: expected 1 to {len(STYLES)} curves, got {len(differences)}")
    names = ("flexion", "adduction", "rotation")
    largest = np.nanmax(np.abs(np.stack(list(differences.values()))), axis=(0, 1))
    with plt.rc_context(FONT):
        fig, axs = plt.subplots(3, 1, figsize=(6.8, 6.4), sharex=True)
        for col, ax in enumerate(axs):
            if step:
                ax.axhspan(-step / 2, step / 2, color="0.88", lw=0, label=f"± half the file's step ({step:.2f} deg)")
            for k, (label, d) in enumerate(differences.items()):
                ax.plot(frames, d[:, col], color=PALETTE[k], ls=STYLES[k], lw=1.2, label=label)
            ax.set_ylabel(f"{names[col]}\ndifference (deg)", fontsize=8)
            ax.set_title(f"{names[col]}: largest |difference| {largest[col]:.2f} deg", fontsize=9)
        axs[-1].set_xlabel("frame")
        fig.suptitle(title)
        fig.tight_layout(rect=(0, 0.07, 1, 1))
        fig.legend(*axs[0].get_legend_handles_labels(), fontsize=7, ncol=3, loc="lower center", frameon=False)
    fig.alt_text = (f"{title}: differences per frame of {', '.join(differences)}; the largest is "
                    f"{largest[0]:.2f} deg in flexion, {largest[1]:.2f} in adduction, {largest[2]:.2f} in rotation"
                    + (f", against a file resolution of {step:.2f} deg." if step else "."))
    return fig
