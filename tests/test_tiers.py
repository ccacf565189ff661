"""The test tiers (tests/tiers.py): a test's tier follows from what it uses, and the fast tier's guard stops what
the slow tiers do, in the test's process and in the programs it starts; and the CPU time a run prints."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from tests import tiers

ROOT = Path(__file__).resolve().parents[1]


class _Item:
    """What :func:`tiers.tiers_of` reads of a collected test."""

    def __init__(self, path="tests/test_x.py", fixturenames=(), marks=()):
        self.path, self.fixturenames, self.marks = Path(path), list(fixturenames), list(marks)

    def iter_markers(self, name=None):
        return (m for m in self.marks if name is None or m.name == name)


def test_a_test_lands_in_its_tier_by_what_it_uses():
    from tests.browser import needs_chromium

    assert tiers.tiers_of(_Item(fixturenames=["rng", "tmp_path"])) == set()
    assert tiers.tiers_of(_Item(fixturenames=["edition", "student_edition"])) == {"notebooks"}  # through a fixture
    assert tiers.tiers_of(_Item(fixturenames=["class_hub", "student_edition"])) == {"hub", "notebooks"}
    assert tiers.tiers_of(_Item(fixturenames=["runs_grader"])) == {"grader"}
    assert tiers.tiers_of(_Item(marks=[needs_chromium.mark])) == {"browser"}
    assert tiers.tiers_of(_Item(marks=[pytest.mark.skipif(False, reason="another reason").mark])) == set()
    assert tiers.tiers_of(_Item(path="notebooks/01_rotation_formulas.ipynb")) == {"notebooks"}  # an nbval cell


def test_every_tier_is_a_registered_marker_with_its_declaring_fixture(pytestconfig, request):
    registered = {line.split(":")[0] for line in pytestconfig.getini("markers")}
    assert set(tiers.TIERS) <= registered
    assert set(tiers.FIXTURE_TIERS.values()) == set(tiers.DECLARATION) == set(tiers.TIERS)
    for tier, fixture in tiers.DECLARATION.items():
        assert tiers.FIXTURE_TIERS[fixture] == tier
        if fixture.startswith("runs_"):  # the declarations cost nothing
            assert request.getfixturevalue(fixture) is None


def test_the_fast_tiers_guard_stops_a_notebook_a_sandbox_a_browser_and_the_grader(tmp_path):
    import nbclient

    import lib.given.nbrun

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print(1)")])
    before = lib.given.nbrun.execute, subprocess.Popen.__init__
    with tiers.guard(tmp_path / "guard") as log:
        with pytest.raises(tiers.MisTiered, match=r"executes a notebook .*give it the fixture runs_notebooks"):
            lib.given.nbrun.execute(nb, tmp_path)
        with pytest.raises(tiers.MisTiered, match="runs_notebooks"):
            nbclient.NotebookClient(nb).execute()
        with pytest.raises(tiers.MisTiered, match=r"executes bubblewrap .*runs_sandbox"):
            subprocess.run(["bwrap", "--version"], capture_output=True)
        with pytest.raises(tiers.MisTiered, match="runs_browser"):
            subprocess.run(["/usr/bin/chromium", "--version"], capture_output=True)
        with pytest.raises(tiers.MisTiered, match=r"tools/grade.py.*runs_grader"):
            subprocess.run([sys.executable, "tools/grade.py", "--help"], cwd=ROOT, capture_output=True)
        assert tiers.reported(log, 0).startswith("this test executes a notebook")  # recorded, even if caught
        # a program the test starts: bubblewrap on its PATH is a shim that says so and fails
        since = log.stat().st_size
        run = subprocess.run(["sh", "-c", "bwrap --version"], capture_output=True, text=True)
        assert run.returncode == 3 and "not started in the fast tier" in run.stderr
        assert "bubblewrap (a sandbox), in a program the test started" in tiers.reported(log, since)
        # ... and its kernel python3 is one too (so a notebook it executes fails at once)
        since = log.stat().st_size
        run = subprocess.run([sys.executable, "-c", "from jupyter_client.kernelspec import KernelSpecManager as K\n"
                              "import subprocess\nargv = K().get_kernel_spec('python3').argv\n"
                              "print(subprocess.run(argv[:1] + ['connection.json']).returncode)"],
                             capture_output=True, text=True, timeout=60)
        assert run.stdout.split() == ["3"], run.stderr
        assert "runs_notebooks" in tiers.reported(log, since)
        assert subprocess.run(["sh", "-c", "exit 0"]).returncode == 0  # everything else runs
    assert (lib.given.nbrun.execute, subprocess.Popen.__init__) == before  # put back


def test_a_run_prints_its_cpu_time_with_its_xdist_workers():
    """The run's CPU time (tests/conftest.py) counts the xdist workers: they have exited, and been waited for,
    before the summary is printed, so what the controller's children used covers what they reported."""
    run = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-p", "no:nbval", "-q", "-n", "2",
                          "tests/test_trig.py"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:]
    line = next(ln for ln in run.stdout.splitlines() if ln.startswith("CPU time "))

    def seconds(text):
        m, s = re.fullmatch(r"(\d+) m (\d+\.\d) s", text).groups()
        return 60 * int(m) + float(s)

    total, own, children, workers = map(seconds, re.findall(r"\d+ m \d+\.\d s", line))
    assert "the 2 xdist workers reported" in line and workers > 0, line
    assert children >= workers and abs(total - own - children) < 0.11, line
