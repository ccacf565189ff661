"""Every figure and player frame of the notebooks: text readable, inside the image, apart, off the curves; no
empty third.  Measured where matplotlib draws it (lib.given.plots.text_layout), stored with each output."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lib.given.plots import text_layout  # noqa: E402

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
MIN_TEXT_PX = 9.0  # CSS px at the size the page shows a figure (1280 px wide page, or the figure opened)
MIN_FILLED = 0.75  # share of the width and of the height that the content spans


def layouts(path: Path):
    """(where, layout) of every figure and every player in a notebook's stored outputs."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    for k, cell in enumerate(nb["cells"]):
        for out in cell.get("outputs", []):
            meta = out.get("metadata", {}).get("image/png", {})
            if "image/png" in out.get("data", {}):
                yield f"{path.stem} cell {k} figure", meta.get("layout")
            page = "".join(out.get("data", {}).get("text/html", []))
            if 'class="animation"' in page:
                found = re.search(r'data-text-layout="([^"]*)"', page)
                yield f"{path.stem} cell {k} player", json.loads(html.unescape(found.group(1))) if found else None


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_figure_is_laid_out_for_reading(path):
    seen = 0
    for where, layout in layouts(path):
        seen += 1
        assert layout is not None, f"{where}: no layout stored (shown without lib.given.plots.show?)"
        assert layout["min_text_px"] >= MIN_TEXT_PX, (where, layout["min_text_px"])
        assert layout["cut"] == [], (where, "text cut off", layout["cut"])
        assert layout["overlaps"] == [], (where, "texts on each other", layout["overlaps"])
        assert layout["on_curves"] == [], (where, "text on a curve", layout["on_curves"])
        assert min(layout["filled"]) >= MIN_FILLED, (where, "empty space", layout["filled"])
    assert seen or path.stem in ("04_questions",), f"{path.stem}: no figure found"


def test_the_measure_sees_each_defect():
    """The measure itself: a cut title, two labels on each other, a note on a curve, tiny text."""
    with plt.rc_context({"font.size": 9}):
        fig, ax = plt.subplots(figsize=(4, 3), dpi=100)
        x = np.linspace(0, 10, 200)
        ax.plot(x, np.sin(x))
        ax.text(np.pi, 0, "on the curve", ha="center", va="center")  # sin(pi) = 0
        ax.text(6.5, -0.9, "first label")  # sin(6.5) = 0.2: off the curve
        ax.text(6.6, -0.9, "second label")
        ax.set_xlabel("tiny", fontsize=4)
        fig.text(0.5, 1.2, "a title above the figure, far outside", ha="center")  # outside: the tight box keeps it
        layout = text_layout(fig, whole=True)  # as a player frame: the whole figure, no tight box
        plt.close(fig)
    assert "a title above the figure, far outside" in layout["cut"]
    assert ["first label", "second label"] in layout["overlaps"]
    assert "on the curve" in layout["on_curves"] and "first label" not in layout["on_curves"]
    assert layout["min_text_px"] == pytest.approx(4 * 100 / 72, abs=0.01)
    assert layout["filled"][0] > 0.8  # the axes span most of the width
