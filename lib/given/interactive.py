"""Sliders for JupyterLab and kernel-free players for the HTML book.

The explorers wire ipywidgets to the views of :mod:`lib.given.views3d`: one figure is
built, and every slider step updates its artists, renders it to PNG once and
puts the bytes into an ``Image`` widget (no tight bounding box, which would cost
a second draw: bench/bench_views.py measures exactly this step).  The
players run the same views over precomputed values with matplotlib's
``to_jshtml``: a JavaScript player whose controls work in a static page with
no kernel and no network.  The player is made accessible here: every frame has
its alt text (the view's description of it), shown as a caption that a screen
reader announces; the buttons, the slider and the repetition choice are labelled
in zh-TW; the frames are 100-dpi PNGs of 256 colours, so that the smallest text
(9 pt) is 12.5 px and a page stays light.
"""

from __future__ import annotations

import base64
import hashlib
import html
import io
import json
import re
from collections.abc import Sequence

import ipywidgets as widgets
import numpy as np
from IPython.display import HTML
from matplotlib._animation_data import DISPLAY_TEMPLATE, JS_INCLUDE, STYLE_INCLUDE

from lib.given.plots import draft, light_png, text_layout
from lib.given.rotation_tools import SEQUENCES
from lib.given.views3d import EulerFixedView, GimbalView, SubjectView

PLAYER_DPI = 100  # the views are 6.8 in wide: frames of 680 px, shown whole in a page column
#: The player's controls, in the order to_jshtml writes them: English label -> zh-TW label.
CONTROL_LABELS = {"Decrease speed": "減速", "First frame": "第一格", "Previous frame": "上一格",
                  "Play backwards": "倒著播放", "Pause": "暫停", "Play": "播放", "Next frame": "下一格",
                  "Last frame": "最後一格", "Increase speed": "加速"}
MODES = {"Once": "播放一次", "Loop": "循環", "Reflect": "來回"}


def _angle_slider(name: str, value: float) -> widgets.IntSlider:
    return widgets.IntSlider(value=int(value), min=-180, max=180, step=1, description=f"{name} (deg)",
                             continuous_update=True)


def _explorer(view, controls: dict, draw, layout: list) -> widgets.VBox:
    """``layout`` (rows of widgets) above the picture of ``view.fig`` after ``draw(**values of controls)``."""
    image = widgets.Image(format="png")

    def redraw(_=None):
        draw(**{name: w.value for name, w in controls.items()})
        if draft():  # drawn, no picture kept (lib.given.plots.DRAFT)
            view.fig.canvas.draw()
            return
        png = io.BytesIO()
        view.fig.savefig(png, format="png")
        image.value = png.getvalue()

    for w in controls.values():
        w.observe(redraw, names="value")
    redraw()
    return widgets.VBox([widgets.HBox(row) for row in layout] + [image])


def gimbal_explorer(sequence: str = "zxy", t1: float = 30, t2: float = 60, t3: float = 20) -> widgets.VBox:
    """Sequence dropdown and sliders t1, t2, t3 over :class:`lib.given.views3d.GimbalView` (both of your
    ``Rot2Ang``'s solutions printed)."""
    view = GimbalView(solutions=(1, 2))
    controls = {
        "sequence": widgets.Dropdown(options=SEQUENCES, value=sequence, description="sequence"),
        "t1": _angle_slider("t1", t1),
        "t2": _angle_slider("t2", t2),
        "t3": _angle_slider("t3", t3),
    }
    c = controls
    return _explorer(view, controls, view.update, [[c["sequence"]], [c["t1"], c["t2"], c["t3"]]])


def euler_fixed_explorer(sequence: str = "zxy", t1: float = 30, t2: float = 40, t3: float = 20) -> widgets.VBox:
    """Sequence and sliders t1, t2, t3 over :class:`lib.given.views3d.EulerFixedView` (Euler and fixed side by side)."""
    view = EulerFixedView()
    controls = {
        "sequence": widgets.Dropdown(options=SEQUENCES, value=sequence, description="sequence"),
        "t1": _angle_slider("t1", t1),
        "t2": _angle_slider("t2", t2),
        "t3": _angle_slider("t3", t3),
    }
    c = controls
    return _explorer(view, controls, view.update, [[c["sequence"]], [c["t1"], c["t2"], c["t3"]]])


def subject_explorer(view: SubjectView, frame: int = 0) -> widgets.VBox:
    """A time slider (with a play button) over a :class:`lib.given.views3d.SubjectView`."""
    slider = widgets.IntSlider(value=frame, min=0, max=view.n_frames - 1, description="frame")
    play = widgets.Play(value=frame, min=0, max=view.n_frames - 1, interval=int(1000 / view.rate * 4), step=1)
    widgets.jslink((play, "value"), (slider, "value"))
    return _explorer(view, {"frame": slider}, view.update, [[play, slider]])


def jshtml(frames: Sequence[bytes], interval: int) -> str:
    """The page of matplotlib's ``to_jshtml`` (``HTMLWriter``, frames embedded, mode "once") around ``frames``
    (PNG bytes): what ``FuncAnimation(...).to_jshtml(default_mode="once")`` writes, without its three draws
    and two PNG encodings of each frame (the template is matplotlib's own, pinned with it)."""
    fill = "\n" + "".join(f'  frames[{k}] = "data:image/png;base64,{base64.b64encode(png).decode("ascii")}"\n'
                          for k, png in enumerate(frames))
    return JS_INCLUDE + STYLE_INCLUDE + DISPLAY_TEMPLATE.format(
        id="__player__",  # replaced by accessible()
        Nframes=len(frames), fill_frames=fill, interval=1000 // (1000 / interval),
        once_checked="checked", loop_checked="", reflect_checked="")


def accessible(page: str, alts: Sequence[str], title: str) -> str:
    """The HTML of a ``to_jshtml`` player made accessible (see the module docstring).

    ``alts``: a text alternative per frame; ``title``: what the player shows,
    the accessible name of its image and of its controls' group.
    """
    uid = re.search(r'id="_anim_img(\w+)"', page).group(1)
    # matplotlib's id is random: one from the player's own content instead, so that an unchanged notebook is
    # written byte for byte the same (the student edition's history, nbgitpuller's merges)
    stable = hashlib.sha256((title + page.replace(uid, "")).encode()).hexdigest()[:32]
    page, uid = page.replace(uid, stable), stable
    page = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]*font-awesome[^"]*"\s*/?>', "", page)
    for english, chinese in CONTROL_LABELS.items():
        page = page.replace(f'title="{english}" aria-label="{english}"', f'title="{chinese}" aria-label="{chinese}"')
    for english, chinese in MODES.items():
        page = page.replace(f">{english}</label>", f">{chinese}</label>")
    name = html.escape(title, quote=True)
    page = page.replace(f'<img id="_anim_img{uid}">',
                        f'<img id="_anim_img{uid}" lang="en" alt="{html.escape(alts[0], quote=True)}">'
                        f'<p class="anim-caption" id="_anim_caption{uid}" lang="en" aria-live="off">'
                        f'{html.escape(alts[0])}</p>')
    page = page.replace(f'<input id="_anim_slider{uid}" type="range" class="anim-slider"',
                        f'<input id="_anim_slider{uid}" type="range" class="anim-slider" '
                        f'aria-label="幀(播放器:{name})"')
    page = page.replace(f'<div class="anim-buttons">', f'<div class="anim-buttons" role="group" aria-label="播放控制:{name}">', 1)
    page = page.replace('<form title="Repetition mode" aria-label="Repetition mode"',
                        f'<form role="radiogroup" aria-label="重複方式:{name}"')
    # the player object is made in a setTimeout(0) of its own: wrap its set_frame once it exists.  The caption
    # is a live region only when the frame stops (a step, the end, a pause): while it plays, each frame's
    # caption would be read out and cut off by the next one; when it stops, the frame shown is read once.
    script = (f'<script>(function wrap() {{ var a = window.anim{uid}, alts = {json.dumps(list(alts), ensure_ascii=False)};'
              f' if (!a) {{ setTimeout(wrap, 10); return; }}'
              f' var img = document.getElementById("_anim_img{uid}"),'
              f' cap = document.getElementById("_anim_caption{uid}"), last = img.alt;'
              ' function announce() { cap.setAttribute("aria-live", "polite");'
              ' if (last !== img.alt) { cap.textContent = img.alt; last = img.alt; } }'
              ' var set = a.set_frame.bind(a); a.set_frame = function(k) { set(k); img.alt = alts[k] || alts[0];'
              ' if (a.timer) { cap.setAttribute("aria-live", "off"); cap.textContent = img.alt; last = null; }'
              ' else { announce(); } };'
              ' var pause = a.pause_animation.bind(a); a.pause_animation = function() { var was = !!a.timer;'
              ' pause(); if (was) { setTimeout(announce, 60); } }; })();</script>')
    return page + script


def player(view, values: Sequence[tuple], interval: int = 200, title: str = "") -> HTML:
    """A JavaScript player of ``view.update(*v)`` for each ``v`` in ``values`` (works without a kernel).

    Parameters
    ----------
    view : GimbalView, EulerFixedView or SubjectView
    values : sequence of tuple
        Arguments of ``view.update`` for each frame of the player.
    interval : int
        Milliseconds between frames when playing.
    title : str
        What the player shows (its accessible name).

    Returns
    -------
    IPython.display.HTML
        The player (frames embedded as PNG, each with the view's ``alt_text`` of it); in a
        :func:`lib.given.plots.draft` run, every frame computed, the first and last drawn, and a line saying so.
    """
    from PIL import Image as PILImage

    view.fig.set_dpi(PLAYER_DPI)
    alts, layouts, frames, drafting = [], [], [], draft()
    for k, value in enumerate(values):  # one draw per frame: the layout is measured on the pixels kept
        view.update(*value)
        alts.append(f"{k + 1}/{len(values)}: {view.alt_text}")
        if drafting:  # every frame computed, the first and the last drawn
            if k in (0, len(values) - 1):
                view.fig.canvas.draw()
            continue
        layouts.append(text_layout(view.fig, whole=True))
        canvas = view.fig.canvas
        frames.append(light_png(PILImage.frombuffer("RGBA", canvas.get_width_height(physical=True),
                                                    canvas.buffer_rgba(), "raw", "RGBA", 0, 1)))
    if drafting:
        return HTML(f"<p>{html.escape(title)}: {len(values)} frames computed, none kept (a draft run)</p>")
    page = jshtml(frames, interval)
    worst = {"min_text_px": min(L["min_text_px"] for L in layouts),
             "filled": [min(L["filled"][k] for L in layouts) for k in range(2)]}
    for key in ("cut", "overlaps", "on_curves", "texts"):  # over all frames, each text or pair once
        worst[key] = list({json.dumps(x): x for L in layouts for x in L[key]}.values())
    page = page.replace('<div class="animation">',
                        f'<div class="animation" data-text-layout="{html.escape(json.dumps(worst), quote=True)}">', 1)
    return HTML(accessible(page, alts, title or type(view).__name__))


def gimbal_player(sequence: str = "zxy", t1: float = 30, t3: float = 20, t2_values=None) -> HTML:
    """t2 sweeping toward the gimbal lock of ``sequence`` (default: 0 to 90 deg, or 90 to 0 for proper Euler)."""
    if t2_values is None:
        lock = 0.0 if sequence[0] == sequence[2] else 90.0
        t2_values = np.linspace(90.0 - lock, lock, 16)
    return player(GimbalView(), [(sequence, t1, float(t2), t3) for t2 in t2_values],
                  title=f"'{sequence}':t2 逐步接近萬向鎖")


def euler_fixed_player(sequence: str = "zxy", t1: float = 30, t2: float = 40, t3: float = 20,
                       steps: int = 5, show_equivalence: bool = False) -> HTML:
    """The three rotations applied one after the other, Euler and fixed side by side (``show_equivalence``: the
    third panel of :class:`lib.given.views3d.EulerFixedView` too)."""
    targets = np.array([t1, t2, t3], dtype=float)
    values = [(sequence, 0.0, 0.0, 0.0, show_equivalence)]
    for k in range(3):
        for s in np.linspace(0, 1, steps + 1)[1:]:
            angles = np.where(np.arange(3) < k, targets, 0.0)
            angles[k] = s * targets[k]
            values.append((sequence, *angles, show_equivalence))
    return player(EulerFixedView(), values, title=f"尤拉角與固定角 '{sequence}':三次旋轉依序進行")


def subject_player(view: SubjectView, frames: Sequence[int]) -> HTML:
    """The subject over the given frames (e.g. every 6th frame of the gait cycle)."""
    return player(view, [(int(f),) for f in frames], title="受試者在步態週期中的動作")


def knee_axis_explorer(view, error: float = 0.0) -> widgets.VBox:
    """A slider for the flexion-axis error (degrees) over a :class:`lib.given.sensitivity.KneeAxisView`."""
    slider = widgets.IntSlider(value=int(error), min=-15, max=15, step=1, description="axis error (deg)",
                               style={"description_width": "initial"})
    return _explorer(view, {"error": slider}, view.update, [[slider]])


def knee_axis_player(view, errors: Sequence[float]) -> HTML:
    """The knee curves redrawn for each flexion-axis error in ``errors`` (works without a kernel)."""
    return player(view, [(float(e),) for e in errors], interval=400, title="膝屈曲軸放偏時的膝角度")
