"""Notebooks 02–06 on other labs' trials, set by the environment alone: they run to the end, say which trial
they ran on, and no number their prose states is contradicted by their own outputs.

Each notebook is executed once per trial (:func:`run`, cached for the module's tests); the course trial's
run is the notebook's stored outputs (strict nbval keeps them current).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import jupytext
import nbformat
import pytest

from lib.given.nbrun import execute
from tests import c3d_variants
from tests.prose_numbers import contradicted

ROOT = Path(__file__).resolve().parents[1]

#: A pyCGM2/Vicon trial (Vicon's force channel names, one plate, a body mass, float storage, three models side
#: by side; built by tests/c3d_variants.py) and the course's subject B (no static trial, plates without corners,
#: only the right foot has a complete cycle).  Neither has a static trial.
TRIALS = {
    "vicon-cgm": {"HMA_TRIAL": "{vicon_cgm}", "HMA_STATIC": "", "HMA_MARKERSET": "plugin-gait"},
    "subject-B": {"HMA_TRIAL": "walking_3fp.c3d", "HMA_STATIC": "", "HMA_MARKERSET": "auto"},
}
#: Notebook 06 reads a file with model outputs: the Vicon trial has them; subject B has none, so 06 would run on
#: its own sample, the stored run.
RUNS = [(t, n) for t in TRIALS for n in ("02_joint_angles", "03_static_offset", "04_questions", "05_beyond_zxy",
                                          "06_your_lab_data") if not (t == "subject-B" and n.startswith("06"))]


@functools.lru_cache(maxsize=1)
def _files() -> dict[str, str]:
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="hma-other-trials-"))
    return {"vicon_cgm": str(c3d_variants.vicon_cgm(folder / "vicon_cgm.c3d"))}


def environment(trial: str) -> dict[str, str]:
    return {k: v.format(**_files()) for k, v in TRIALS[trial].items()}


@functools.lru_cache(maxsize=None)
def run(trial: str, notebook: str) -> nbformat.NotebookNode:
    """The notebook executed once on ``trial`` (errors are raised at the first failing cell)."""
    nb = jupytext.read(ROOT / "notebooks" / f"{notebook}.py")
    nb.metadata.pop("jupytext", None)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    env = {**os.environ, **environment(trial), "MPLBACKEND": "Agg", "PYTHONPATH": str(ROOT)}
    env.pop("HMA_LAB_FILE", None)
    env.pop("HMA_LAB_MARKERSET", None)
    execute(nb, ROOT / "notebooks", env=env, limit=300)
    return nb


@pytest.mark.parametrize("trial, notebook", RUNS)
def test_a_notebook_runs_on_another_trial_and_says_which(trial, notebook, runs_notebooks):
    nb = run(trial, notebook)
    parameters = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(parameters) == 1, "one cell of parameters"
    said = "".join(o.get("text", "") for o in parameters[0].outputs)
    expected = Path(environment(trial)["HMA_TRIAL"]).name
    assert expected in said and "not the course" in said, said  # 06: "not the course's sample"
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors


@pytest.mark.parametrize("trial, notebook", RUNS)
def test_no_number_in_the_prose_is_contradicted_by_the_outputs(trial, notebook, runs_notebooks):
    stored = nbformat.read(ROOT / "notebooks" / f"{notebook}.ipynb", as_version=4)  # the course trial's run
    problems = contradicted(stored, run(trial, notebook))
    assert not problems, f"{notebook} on {trial}: the prose states the course trial's numbers:\n" + "\n".join(problems)
