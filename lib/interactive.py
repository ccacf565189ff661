"""Sliders for JupyterLab and kernel-free players for the HTML book.

The explorers wire ipywidgets to the views of :mod:`lib.views3d`: one figure is
built, and every slider step updates its artists, renders it to PNG once and
puts the bytes into an ``Image`` widget (no tight bounding box, which would cost
a second draw: bench/bench_views.py measures exactly this step).  The
players run the same views over precomputed values with matplotlib's
``to_jshtml``: a JavaScript player whose controls work in a static page with
no kernel and no network.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import ipywidgets as widgets
import numpy as np
from IPython.display import HTML
from matplotlib.animation import FuncAnimation

from lib.rotations import SEQUENCES
from lib.views3d import EulerFixedView, GimbalView, SubjectView

PLAYER_DPI = 64  # frames of the players: smaller than the figures, to keep the pages light


def _angle_slider(name: str, value: float) -> widgets.IntSlider:
    return widgets.IntSlider(value=int(value), min=-180, max=180, step=1, description=f"{name} (deg)",
                             continuous_update=True)


def _explorer(view, controls: dict, draw, layout: list) -> widgets.VBox:
    """``layout`` (rows of widgets) above the picture of ``view.fig`` after ``draw(**values of controls)``."""
    image = widgets.Image(format="png")

    def redraw(_=None):
        draw(**{name: w.value for name, w in controls.items()})
        png = io.BytesIO()
        view.fig.savefig(png, format="png")
        image.value = png.getvalue()

    for w in controls.values():
        w.observe(redraw, names="value")
    redraw()
    return widgets.VBox([widgets.HBox(row) for row in layout] + [image])


def gimbal_explorer(sequence: str = "zxy", t1: float = 30, t2: float = 60, t3: float = 20) -> widgets.VBox:
    """Sequence dropdown and sliders t1, t2, t3 over :class:`lib.views3d.GimbalView`."""
    view = GimbalView()
    controls = {
        "sequence": widgets.Dropdown(options=SEQUENCES, value=sequence, description="sequence"),
        "t1": _angle_slider("t1", t1),
        "t2": _angle_slider("t2", t2),
        "t3": _angle_slider("t3", t3),
    }
    c = controls
    return _explorer(view, controls, view.update, [[c["sequence"]], [c["t1"], c["t2"], c["t3"]]])


def euler_fixed_explorer(sequence: str = "zxy", t1: float = 30, t2: float = 40, t3: float = 20) -> widgets.VBox:
    """Sequence, sliders and the Euler = reversed-fixed toggle over :class:`lib.views3d.EulerFixedView`."""
    view = EulerFixedView()
    controls = {
        "sequence": widgets.Dropdown(options=SEQUENCES, value=sequence, description="sequence"),
        "show_equivalence": widgets.Checkbox(value=True, description="show Euler 'abc' = fixed 'cba'"),
        "t1": _angle_slider("t1", t1),
        "t2": _angle_slider("t2", t2),
        "t3": _angle_slider("t3", t3),
    }
    c = controls
    return _explorer(view, controls, view.update,
                     [[c["sequence"], c["show_equivalence"]], [c["t1"], c["t2"], c["t3"]]])


def subject_explorer(view: SubjectView, frame: int = 0) -> widgets.VBox:
    """A time slider (with a play button) over a :class:`lib.views3d.SubjectView`."""
    slider = widgets.IntSlider(value=frame, min=0, max=view.n_frames - 1, description="frame")
    play = widgets.Play(value=frame, min=0, max=view.n_frames - 1, interval=int(1000 / view.rate * 4), step=1)
    widgets.jslink((play, "value"), (slider, "value"))
    return _explorer(view, {"frame": slider}, view.update, [[play, slider]])


def player(view, values: Sequence[tuple], interval: int = 200) -> HTML:
    """A JavaScript player of ``view.update(*v)`` for each ``v`` in ``values`` (works without a kernel).

    Parameters
    ----------
    view : GimbalView, EulerFixedView or SubjectView
    values : sequence of tuple
        Arguments of ``view.update`` for each frame of the player.
    interval : int
        Milliseconds between frames when playing.

    Returns
    -------
    IPython.display.HTML
        The player (frames embedded as PNG).
    """
    view.fig.set_dpi(PLAYER_DPI)
    animation = FuncAnimation(view.fig, lambda k: view.update(*values[k]), frames=len(values),
                              interval=interval, repeat=False)
    return HTML(animation.to_jshtml(default_mode="once"))


def gimbal_player(sequence: str = "zxy", t1: float = 30, t3: float = 20, t2_values=None) -> HTML:
    """t2 sweeping toward the gimbal lock of ``sequence`` (default: 0 to 90 deg, or 90 to 0 for proper Euler)."""
    if t2_values is None:
        lock = 0.0 if sequence[0] == sequence[2] else 90.0
        t2_values = np.linspace(90.0 - lock, lock, 16)
    return player(GimbalView(), [(sequence, t1, float(t2), t3) for t2 in t2_values])


def euler_fixed_player(sequence: str = "zxy", t1: float = 30, t2: float = 40, t3: float = 20,
                       steps: int = 5) -> HTML:
    """The three rotations applied one after the other, Euler and fixed side by side."""
    targets = np.array([t1, t2, t3], dtype=float)
    values = [(sequence, 0.0, 0.0, 0.0, True)]
    for k in range(3):
        for s in np.linspace(0, 1, steps + 1)[1:]:
            angles = np.where(np.arange(3) < k, targets, 0.0)
            angles[k] = s * targets[k]
            values.append((sequence, *angles, True))
    return player(EulerFixedView(), values)


def subject_player(view: SubjectView, frames: Sequence[int]) -> HTML:
    """The subject over the given frames (e.g. every 6th frame of the gait cycle)."""
    return player(view, [(int(f),) for f in frames])
