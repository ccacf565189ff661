"""What the hostile-submission tests share (tests/test_sandbox.py, tests/test_sandbox_round2.py).

``needs_sandbox``: the mark that skips a test where bubblewrap cannot make its
namespaces, and fails instead under ``REQUIRE_SANDBOX=1`` (``.ci/run``); the
``grader`` and ``few_checks`` fixtures; :func:`write` for a submission's source.
"""

from __future__ import annotations

import os
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import sandbox  # noqa: E402

REASON = sandbox.unavailable()
if REASON and os.environ.get("REQUIRE_SANDBOX") == "1":
    raise RuntimeError(f"REQUIRE_SANDBOX=1 but the sandbox tests cannot run: {REASON}")
needs_sandbox = pytest.mark.skipif(REASON is not None, reason=f"no sandbox here: {REASON}")

REFERENCE = (ROOT / "lib" / "rotations.py").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def grader():
    import grade

    return grade


@pytest.fixture(scope="module")
def few_checks(grader):
    """Two quick checks of functions every attack defines: enough to see whether a cheat passes."""
    return [c for c in grader.build_checks() if c.id in ("ang2rot-12", "offset-rc1")]


def write(tmp_path, name, source):
    path = tmp_path / name
    path.write_text(textwrap.dedent(source), encoding="utf-8")
    return path
