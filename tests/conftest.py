"""Shared fixtures: one seeded generator, passed in explicitly to every test that draws; one student edition.

And the run's tiers (``tests/tiers.py``): each test's marker from the fixtures it uses, ``--fast`` (``make
test-fast``) for the fast tier alone, guarded; and the run's CPU time printed at its end.  The student edition's
``tests/conftest.py`` is this file down to :data:`EDITION_CUT` (``tools/make_student.py``): the seeded generator
and the ``checks`` marker, none of the instructor's fixtures.
"""

from __future__ import annotations

import numpy as np
import pytest

SEED = 20261214


def pytest_configure(config):
    config.addinivalue_line("markers", "checks(*ids): tests what these checks of lib/given/course.py judge, with "
                            "their tolerance; only such tests are in the student edition (tools/contract.py)")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


# --------------------------------------------------------------------------- the instructor's (not in the edition)

import os  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from tests import tiers  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# the modelled mistakes' digests (tools/digest_cache.py): one folder for every grader the tests start, copies of
# the workbook in temporary folders too (the key holds the code, so a copy with other code has other keys)
os.environ.setdefault("HMA_DIGEST_CACHE", str(ROOT / "build" / "cache" / "digests"))


@pytest.fixture(scope="session")
def student_edition(tmp_path_factory, worker_id) -> Path:
    """The student edition, built once per test run by ``tools/make_student.py``.

    Under pytest-xdist the first worker that needs it builds it in the run's shared temporary folder (under a
    lock); every worker then works on a copy of its own, so no test sees another's changes.
    """
    import fcntl
    import shutil

    shared = tmp_path_factory.getbasetemp() if worker_id == "master" else tmp_path_factory.getbasetemp().parent
    built = shared / "student-edition-built"
    with open(shared / "student-edition.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (built / "done").exists():
            shutil.rmtree(built, ignore_errors=True)
            run = subprocess.run([sys.executable, "tools/make_student.py", "--out", str(built / "edition")], cwd=ROOT,
                                 check=True, capture_output=True, text=True, timeout=900)
            (built / "make_student.log").write_text(run.stdout + run.stderr, encoding="utf-8")  # for the quiet test
            (built / "done").write_text("ok")
    out = tmp_path_factory.mktemp("student") / "edition"
    shutil.copytree(built / "edition", out, symlinks=True)
    shutil.copy2(built / "make_student.log", out.parent / "make_student.log")
    shutil.copy2(built / "edition.zip", out.parent / "edition.zip")
    return out


def _built_once(tmp_path_factory, worker_id, name: str, build) -> Path:
    """``build(folder)`` run once per test run (under pytest-xdist: by the first worker that needs it, under a
    lock, in the run's shared temporary folder); every caller gets the same folder, to read only."""
    import fcntl

    shared = tmp_path_factory.getbasetemp() if worker_id == "master" else tmp_path_factory.getbasetemp().parent
    folder = shared / f"{name}-built"
    with open(shared / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (folder / "done").exists():
            import shutil

            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            build(folder)
            (folder / "done").write_text("ok")
    return folder


@pytest.fixture(scope="session")
def site(tmp_path_factory, worker_id) -> Path:
    """The workbook's site, built once per test run as make book builds it but from the notebooks' stored outputs
    (``--no-execute``): strict nbval checks in the same ``make test`` that a fresh run gives those outputs, so the
    notebooks are not executed a second time here; that make book executes them afresh is
    ``tests/test_book.py::test_make_book_executes_each_notebook_afresh_in_its_folder``."""
    from tests.test_book import NOTEBOOKS

    def build(folder):
        run = subprocess.run([sys.executable, "tools/build_book.py", "--out", str(folder / "html"), "--no-execute",
                              *[f"notebooks/{n}.ipynb" for n in NOTEBOOKS]], cwd=ROOT, capture_output=True,
                             text=True, timeout=900)
        assert run.returncode == 0, run.stderr[-3000:]
        assert "WARNING" not in run.stdout, run.stdout  # Sphinx's warnings are printed: there must be none

    return _built_once(tmp_path_factory, worker_id, "site", build) / "html"


@pytest.fixture(scope="session")
def student_site(student_edition, tmp_path_factory, worker_id) -> Path:
    """The student edition's site, built as make student builds it (not executed), once per test run."""
    def build(folder):
        run = subprocess.run([sys.executable, "tools/build_book.py", "--out", str(folder / "html"), "--no-execute",
                              "--edition", "student",
                              *sorted(str(p) for p in (student_edition / "notebooks").glob("*.ipynb"))],
                             cwd=ROOT, capture_output=True, text=True, timeout=900)
        assert run.returncode == 0, run.stderr[-3000:]

    return _built_once(tmp_path_factory, worker_id, "student-site", build) / "html"


# --------------------------------------------------------------------------- tiers (tests/tiers.py)


@pytest.fixture(scope="session")
def runs_notebooks() -> None:
    """Declares that a test executes notebooks (a kernel) itself: it is in the ``notebooks`` tier."""


@pytest.fixture(scope="session")
def runs_browser() -> None:
    """Declares that a test drives Chromium or JupyterLab itself: it is in the ``browser`` tier."""


@pytest.fixture(scope="session")
def runs_sandbox() -> None:
    """Declares that a test runs bubblewrap sandboxes (the grader's) itself: it is in the ``sandbox`` tier."""


@pytest.fixture(scope="session")
def runs_grader() -> None:
    """Declares that a test starts the grader as a program (``tools/grade.py`` builds every check each time, about
    25 s of CPU): it is in the ``grader`` tier."""


def pytest_addoption(parser):
    parser.addoption("--fast", action="store_true",
                     help=f"the fast tier alone (make test-fast): deselect the tests marked {', '.join(tiers.TIERS)} "
                          "and fail a test that does what they do")


def pytest_collection_modifyitems(config, items):
    slow = []
    for item in items:
        found = tiers.tiers_of(item)
        for tier in sorted(found):
            item.add_marker(tier)
        if found:
            slow.append(item)
    if config.getoption("--fast") and slow:
        config.hook.pytest_deselected(items=slow)
        items[:] = [item for item in items if item not in set(slow)]


@pytest.fixture(scope="session", autouse=True)
def _fast_tier_guard(request, tmp_path_factory):
    """Under ``--fast``: no notebook, kernel, browser, sandbox or hub, in this process or in what it starts."""
    if not request.config.getoption("--fast"):
        yield None
        return
    with tiers.guard(tmp_path_factory.mktemp("fast-tier-guard")) as log:
        yield log


@pytest.fixture(autouse=True)
def _fast_tier_check(_fast_tier_guard):
    """Under ``--fast``: a program this test started ran what the fast tier never runs: the test fails."""
    if _fast_tier_guard is None:
        yield
        return
    since = _fast_tier_guard.stat().st_size
    yield
    if (why := tiers.reported(_fast_tier_guard, since)) is not None:
        pytest.fail(why, pytrace=False)


# --------------------------------------------------------------------------- the run's CPU time

def _cpu_seconds(who: int) -> float:
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def pytest_sessionfinish(session):
    if hasattr(session.config, "workerinput"):  # an xdist worker: its own and its children's, to the controller
        session.config.workeroutput["cpu_seconds"] = (_cpu_seconds(resource.RUSAGE_SELF) +
                                                      _cpu_seconds(resource.RUSAGE_CHILDREN))


_WORKERS_CPU = []


@pytest.hookimpl(optionalhook=True)  # an xdist hook
def pytest_testnodedown(node, error):
    _WORKERS_CPU.append(getattr(node, "workeroutput", {}).get("cpu_seconds", 0.0))


def _minutes(seconds: float) -> str:
    return f"{int(seconds // 60)} m {seconds % 60:04.1f} s"


def pytest_terminal_summary(terminalreporter, config):
    """One line: the run's CPU time, this process's and that of every process it waited for (the xdist workers,
    which have exited by now, and what each waited for: kernels, tools, browsers)."""
    if hasattr(config, "workerinput"):
        return
    own, children = _cpu_seconds(resource.RUSAGE_SELF), _cpu_seconds(resource.RUSAGE_CHILDREN)
    workers = f"; the {len(_WORKERS_CPU)} xdist workers reported {_minutes(sum(_WORKERS_CPU))}" if _WORKERS_CPU else ""
    terminalreporter.write_line(f"CPU time {_minutes(own + children)} (this process {_minutes(own)}, the processes "
                                f"it waited for {_minutes(children)}{workers})")
