"""Each notebook is paired with a py:percent file holding the same cells; outputs are clean."""

from __future__ import annotations

import json
from pathlib import Path

import jupytext
import pytest

from lib.given import course

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def cells(path: Path) -> list[tuple[str, str]]:
    return [(c.cell_type, c.source.strip()) for c in jupytext.read(path).cells]


def test_the_checks_below_cover_every_notebook():
    """The tests below run over NOTEBOOKS: it holds the notebooks a submission holds, and each py:percent
    source has its .ipynb (a .py without one would escape every check of this file)."""
    stems = [p.stem for p in NOTEBOOKS]
    assert set(course.NOTEBOOKS) <= set(stems), f"missing: {sorted(set(course.NOTEBOOKS) - set(stems))}"
    sources = sorted(p.stem for p in (Path(__file__).resolve().parents[1] / "notebooks").glob("*.py"))
    assert stems == sources, f"unpaired: {sorted(set(stems) ^ set(sources))}"


@pytest.mark.parametrize("ipynb", NOTEBOOKS, ids=lambda p: p.name)
def test_pair_has_same_cells(ipynb):
    py = ipynb.with_suffix(".py")
    assert py.exists(), f"{ipynb.name} has no paired {py.name}"
    a, b = cells(ipynb), cells(py)
    assert len(a) == len(b), f"{ipynb.name}: {len(a)} cells, {py.name}: {len(b)} cells"
    for k, (x, y) in enumerate(zip(a, b)):
        assert x == y, f"cell {k} differs between {ipynb.name} and {py.name}"


@pytest.mark.parametrize("ipynb", NOTEBOOKS, ids=lambda p: p.name)
def test_the_pair_opens_in_jupyterlab(ipynb):
    """make notebooks writes the .ipynb after the .py: JupyterLab's jupytext then opens it only when both hold the
    same inputs under jupytext.toml's filters (else a File Load Error)."""
    from tests.jupytext_pairs import load_error

    assert load_error(ipynb.parents[1], ipynb) is None


@pytest.mark.parametrize("ipynb", NOTEBOOKS, ids=lambda p: p.name)
def test_outputs_stored_without_noise(ipynb):
    nb = json.loads(ipynb.read_text(encoding="utf-8"))
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert all(c.get("execution_count") for c in code), "every code cell has been executed and stored"
    assert "widgets" not in nb["metadata"]
    for c in code:
        assert "execution" not in c.get("metadata", {}), "timestamps stored"


@pytest.mark.parametrize("ipynb", NOTEBOOKS, ids=lambda p: p.name)
def test_no_path_hacks_or_star_imports(ipynb):
    src = "\n".join(s for t, s in cells(ipynb) if t == "code")
    assert "sys.path" not in src and "import *" not in src


@pytest.mark.parametrize("ipynb", NOTEBOOKS, ids=lambda p: p.name)
def test_every_figure_output_has_an_image(ipynb):
    """A figure shown as text only (e.g. before the inline backend is loaded) is a broken output."""
    nb = json.loads(ipynb.read_text(encoding="utf-8"))
    for k, cell in enumerate(nb["cells"]):
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            text = "".join(data.get("text/plain", []))
            if text.startswith("<Figure"):
                assert "image/png" in data, f"cell {k}: {text.strip()} has no image"
