"""Shared fixtures: one seeded generator, passed in explicitly to every test that draws; one student edition."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SEED = 20261214
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


@pytest.fixture(scope="session")
def student_edition(tmp_path_factory) -> Path:
    """The student edition, built once per test run by ``tools/make_student.py``."""
    out = tmp_path_factory.mktemp("student") / "edition"
    run = subprocess.run([sys.executable, "tools/make_student.py", "--out", str(out)], cwd=ROOT, check=True,
                         capture_output=True, text=True, timeout=900)
    (out.parent / "make_student.log").write_text(run.stdout + run.stderr, encoding="utf-8")  # for the quiet test
    return out
