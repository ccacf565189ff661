"""Shared fixture: one seeded generator, passed in explicitly to every test that draws."""

from __future__ import annotations

import numpy as np
import pytest

SEED = 20261214


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)
