"""Notebooks 02–05 run to the end on another lab's trial and on another subject, set by the environment alone."""

from __future__ import annotations

import os
from pathlib import Path

import jupytext
import pytest

from lib.given.nbrun import execute

ROOT = Path(__file__).resolve().parents[1]

#: Another lab's Plug-in Gait trial (gaps, 60 Hz, no heel, no static, no body mass), and the course's subject B
#: (no static trial; only the right foot has a complete cycle).
TRIALS = {
    "plugin-gait": {"HMA_TRIAL": "pig_sub_labels.c3d", "HMA_STATIC": "", "HMA_MARKERSET": "plugin-gait"},
    "subject-B": {"HMA_TRIAL": "walking_3fp.c3d", "HMA_STATIC": "", "HMA_MARKERSET": "auto"},
}
NOTEBOOKS = ["02_joint_angles", "03_static_offset", "04_questions", "05_beyond_zxy"]


@pytest.mark.parametrize("notebook", NOTEBOOKS)
@pytest.mark.parametrize("trial", TRIALS)
def test_a_notebook_runs_on_another_trial(trial, notebook, runs_notebooks):
    nb = jupytext.read(ROOT / "notebooks" / f"{notebook}.py")
    nb.metadata.pop("jupytext", None)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    env = {**os.environ, **TRIALS[trial], "MPLBACKEND": "Agg", "PYTHONPATH": str(ROOT)}
    execute(nb, ROOT / "notebooks", env=env, limit=300)  # raises on the first failing cell
    parameters = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(parameters) == 1, "one cell of parameters"
    said = "".join(o.get("text", "") for o in parameters[0].outputs)
    assert f"trial {TRIALS[trial]['HMA_TRIAL']}" in said and "not the course trial" in said, said
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
