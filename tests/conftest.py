"""Shared fixtures: one seeded generator, passed in explicitly to every test that draws; one student edition."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SEED = 20261214
ROOT = Path(__file__).resolve().parents[1]


def pytest_configure(config):
    config.addinivalue_line("markers", "checks(*ids): tests what these checks of lib/given/course.py judge, with "
                            "their tolerance; only such tests are in the student edition (tools/contract.py)")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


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
    """The workbook's site (make book's build, the notebooks executed afresh), built once per test run."""
    from tests.test_book import NOTEBOOKS

    def build(folder):
        run = subprocess.run([sys.executable, "tools/build_book.py", "--out", str(folder / "html"),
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
