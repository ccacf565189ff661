"""The modelled mistakes' disk cache (tools/digest_cache.py): an entry reads back what was computed, any change
of the call or the code is another entry, a broken entry is computed again."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # tools/ is a folder of scripts, not a package
import check_cases  # noqa: E402
import digest_cache  # noqa: E402


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("HMA_DIGEST_CACHE", str(tmp_path / "digests"))
    return tmp_path / "digests"


def a_call(check_id: str = "largest-diff"):
    check = next(c for c in check_cases.build(hidden=False) if c.id == check_id)
    return check.function, next(call for call in check.calls if call.model is not None)


def same(a, b) -> bool:
    if a is None or b is None:
        return a is b
    return (a.tags == b.tags and a.shapes == b.shapes and a.seed == b.seed and np.array_equal(a.mask, b.mask)
            and np.array_equal(a.proj, b.proj) and a.mask.dtype == b.mask.dtype)


def test_an_entry_reads_back_what_the_model_computed(cache):
    function, call = a_call()
    fresh = check_cases.model_digests(function, call, 7)
    counted = []

    def compute():
        counted.append(1)
        return check_cases.model_digests(function, call, 7)

    first = digest_cache.cached(function, call, 7, compute)
    again = digest_cache.cached(function, call, 7, compute)
    assert fresh is not None and same(first, fresh) and same(again, fresh)
    assert counted == [1], "the second read computed again"
    assert len(list(cache.rglob("*.npz"))) == 1


def test_another_seed_input_or_code_is_another_entry(cache, monkeypatch):
    function, call = a_call()
    base = digest_cache.key(function, call, 7)
    assert digest_cache.key(function, call, 8) != base
    moved = type(call)(**{**call.__dict__, "args": [np.nextafter(call.args[0], np.inf), *call.args[1:]]})
    assert digest_cache.key(function, moved, 7) != base
    monkeypatch.setattr(digest_cache, "code_version", lambda: "another model")
    assert digest_cache.key(function, call, 7) != base


def test_a_broken_entry_is_computed_again_and_none_is_kept(cache):
    function, call = a_call()
    digest_cache.cached(function, call, 7, lambda: check_cases.model_digests(function, call, 7))
    (entry,) = cache.rglob("*.npz")
    entry.write_bytes(b"not an npz")
    again = digest_cache.cached(function, call, 7, lambda: check_cases.model_digests(function, call, 7))
    assert same(again, check_cases.model_digests(function, call, 7))
    assert digest_cache.cached(function, call, 9, lambda: None) is None
    assert digest_cache.cached(function, call, 9, lambda: pytest.fail("a kept None was computed again")) is None


def test_off_computes_every_time(monkeypatch):
    monkeypatch.setenv("HMA_DIGEST_CACHE", "off")
    function, call = a_call()
    counted = []
    for _ in range(2):
        digest_cache.cached(function, call, 7, lambda: counted.append(1))
    assert counted == [1, 1]


def test_a_function_that_passes_every_check_computes_no_modelled_mistake(cache):
    """The grader's diagnosis of a right function costs nothing: its calls' models are never run."""
    from lib.given import catalogue
    from lib.rotations import Rot2Ang

    checks = [c for c in check_cases.build(hidden=True) if c.function == "Rot2Ang"]
    outcomes = catalogue.diagnose_together([catalogue.running(c, Rot2Ang) for c in checks])
    assert outcomes and all(o.passed for o in outcomes)
    assert all(call.model is not None for c in checks for call in c.calls if call.judge), "a model ran"
    assert not cache.exists() or not any(cache.rglob("*.npz"))
