"""The test tiers: which tests are slow, said by what they use, and kept out of ``make test-fast`` by construction.

A tier is a pytest marker (registered in ``pyproject.toml``). ``tests/conftest.py`` attaches it to a test
through the fixtures the test uses (:data:`FIXTURE_TIERS`: the student edition, a site, a hub, or one of the
declarations ``runs_notebooks``, ``runs_browser``, ``runs_sandbox``), through the skip marks that say a test
needs Chromium or bubblewrap (``tests.browser.needs_chromium``, ``tests.hostile.needs_sandbox``), and to every
nbval cell of ``notebooks/``. A new test lands in its tier by what it uses.

``make test`` runs every tier; ``make test-fast`` (``pytest --fast``) deselects :data:`TIERS` and installs
:func:`guard`: a test left in the fast tier that executes a notebook, starts a kernel, Chromium, bubblewrap,
JupyterLab, a hub or the grader as a program -- in this process or in a program it starts -- fails, saying
which fixture it needs.
"""

from __future__ import annotations

import contextlib
import os
import shlex
import stat
import subprocess
import sys
from pathlib import Path

#: the markers of the slow tiers (registered, with what each means, in pyproject.toml)
TIERS = ("notebooks", "browser", "sandbox", "hub", "grader")

#: fixture -> the tier of every test that uses it (directly or through another fixture)
FIXTURE_TIERS = {
    "student_edition": "notebooks",  # make_student.py executes every notebook twice
    "site": "notebooks",
    "student_site": "notebooks",
    "runs_notebooks": "notebooks",
    "runs_browser": "browser",
    "runs_sandbox": "sandbox",
    "class_hub": "hub",
    "runs_grader": "grader",
}

#: skip marks (module, attribute) that say a test needs a tool: the tool's tier
SKIP_MARK_TIERS = {("tests.browser", "needs_chromium"): "browser", ("tests.hostile", "needs_sandbox"): "sandbox"}

#: what each tier's declaring fixture is called, for the guard's message
DECLARATION = {"notebooks": "runs_notebooks", "browser": "runs_browser", "sandbox": "runs_sandbox",
               "hub": "class_hub", "grader": "runs_grader"}

#: programs the fast tier never starts, and what each means
PROGRAMS = {
    "bwrap": ("bubblewrap (a sandbox)", "sandbox"),
    "chromium": ("Chromium", "browser"),
    "chromium-browser": ("Chromium", "browser"),
    "jupyter": ("jupyter", "notebooks"),
    "jupyter-lab": ("JupyterLab", "browser"),
    "jupyter-nbconvert": ("jupyter nbconvert", "notebooks"),
    "jupyter-execute": ("jupyter execute", "notebooks"),
    "jupyterhub": ("JupyterHub", "hub"),
    "configurable-http-proxy": ("JupyterHub's proxy", "hub"),
}
#: python -m modules the fast tier never runs
MODULES = {"ipykernel_launcher": ("a notebook kernel", "notebooks"), "ipykernel": ("a notebook kernel", "notebooks"),
           "jupyter": ("jupyter", "notebooks"), "nbconvert": ("jupyter nbconvert", "notebooks"),
           "jupyterlab": ("JupyterLab", "browser"), "jupyterhub": ("JupyterHub", "hub")}
#: a script the fast tier never starts: each start of the grader builds every check (about 25 s of CPU)
GRADER = ("the grader as a program (tools/grade.py: it builds every check each time)", "grader")
KERNEL_SHIM = "kernel-in-fast-tier"  # the kernel the guard installs (JUPYTER_PATH): it only reports itself


class MisTiered(AssertionError):
    """A test of the fast tier did what a slower tier does."""


def tiers_of(item) -> set[str]:
    """The tiers of a collected test: from its fixtures, its skip marks, or (an nbval cell) its notebook."""
    if getattr(item, "path", Path()).suffix == ".ipynb":
        return {"notebooks"}
    found = {FIXTURE_TIERS[f] for f in getattr(item, "fixturenames", ()) if f in FIXTURE_TIERS}
    for (module, name), tier in SKIP_MARK_TIERS.items():
        mark = getattr(sys.modules.get(module), name, None)  # imported only where a test file uses it
        if mark is not None and any(m == mark.mark for m in item.iter_markers(mark.name)):
            found.add(tier)
    return found


def message(what: str, tier: str) -> str:
    return (f"this test executes {what}: give it the fixture {DECLARATION[tier]} (tests/conftest.py), which puts "
            f"it in the '{tier}' tier that make test-fast leaves out")


def _program(argv) -> tuple[str, str] | None:
    """(what, tier) when ``argv`` starts a program or ``python -m`` module of a slow tier."""
    if isinstance(argv, (str, bytes)):
        argv = shlex.split(os.fsdecode(argv))
    elif isinstance(argv, os.PathLike):
        argv = [argv]
    argv = [os.fsdecode(a) if isinstance(a, (bytes, os.PathLike)) else str(a) for a in argv]
    if not argv:
        return None
    name = Path(argv[0]).name
    if name in PROGRAMS:
        return PROGRAMS[name]
    if name == KERNEL_SHIM:
        return MODULES["ipykernel_launcher"]
    if name.startswith("python") and len(argv) > 1 and Path(argv[1]).as_posix().endswith("tools/grade.py"):
        return GRADER
    if name.startswith("python") and "-m" in argv[1:-1]:
        module = argv[argv.index("-m") + 1].split(".")[0]
        if module in MODULES:
            return MODULES[module]
    return None


def _record(log: Path, what: str, tier: str) -> None:
    with open(log, "a", encoding="utf-8") as f:
        f.write(f"{tier}\t{what}\n")


def _shim(folder: Path, name: str, log: Path, what: str, tier: str) -> Path:
    """An executable ``folder/name`` that records that it was started in ``log``, says why on stderr, fails."""
    path = folder / name
    line = f"{tier}\t{what}, in a program the test started"
    path.write_text(f"#!/bin/sh\necho {shlex.quote(line)} >> {shlex.quote(str(log))}\n"
                    f"echo {shlex.quote('make test-fast: ' + name + ' is not started in the fast tier')} >&2\n"
                    "exit 3\n")
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return path


@contextlib.contextmanager
def guard(folder: Path):
    """While active, the slow tiers' work fails: in this process at once (:class:`MisTiered`), in the programs
    this process starts through shims; each refusal is recorded in a log (:func:`reported` reads it), so a test
    fails even where the code it calls catches the error.

    In process: :func:`lib.given.nbrun.execute`, ``nbclient.NotebookClient.execute``, starting a kernel
    (``jupyter_client``), launching Chromium (Playwright), and any subprocess of bubblewrap, Chromium, jupyter,
    a kernel, a hub or ``tools/grade.py``. In the programs started (which inherit the environment): ``bwrap``,
    ``chromium``, ``jupyter`` ... on ``PATH`` are shims, and the kernel ``python3`` (``JUPYTER_PATH``) is one.
    """
    import json

    import pytest

    bin_dir, log = folder / "bin", folder / "started.log"
    bin_dir.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    for name, (what, tier) in PROGRAMS.items():
        _shim(bin_dir, name, log, what, tier)
    kernel = folder / "jupyter" / "kernels" / "python3"
    kernel.mkdir(parents=True, exist_ok=True)
    (kernel / "kernel.json").write_text(json.dumps({
        "argv": [str(_shim(bin_dir, KERNEL_SHIM, log, *MODULES["ipykernel_launcher"])), "{connection_file}"],
        "display_name": "Python 3 (not in make test-fast)", "language": "python"}))

    def refuse(what, tier):
        def refused(*args, **kwargs):
            _record(log, what, tier)
            raise MisTiered(message(what, tier))
        return refused

    real_popen_init = subprocess.Popen.__init__

    def popen_init(self, args, *rest, **kwargs):
        found = _program(args)
        if found:
            _record(log, *found)
            raise MisTiered(message(*found))
        real_popen_init(self, args, *rest, **kwargs)

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
        mp.setenv("JUPYTER_PATH", f"{folder / 'jupyter'}{os.pathsep}{os.environ.get('JUPYTER_PATH', '')}")
        mp.setattr(subprocess.Popen, "__init__", popen_init)
        import jupyter_client
        import nbclient

        import lib.given.nbrun

        mp.setattr(lib.given.nbrun, "execute", refuse("a notebook (lib.given.nbrun.execute)", "notebooks"))
        mp.setattr(nbclient.NotebookClient, "execute", refuse("a notebook (nbclient.NotebookClient.execute)",
                                                              "notebooks"))
        mp.setattr(nbclient.NotebookClient, "async_execute", refuse("a notebook (nbclient)", "notebooks"))
        mp.setattr(jupyter_client.KernelManager, "start_kernel", refuse("a notebook kernel", "notebooks"))
        mp.setattr(jupyter_client.AsyncKernelManager, "start_kernel", refuse("a notebook kernel", "notebooks"))
        with contextlib.suppress(ImportError):
            from playwright._impl._browser_type import BrowserType

            mp.setattr(BrowserType, "launch", refuse("Chromium (Playwright)", "browser"))
        yield log


def reported(log: Path, since: int) -> str | None:
    """The guard's message for the first refusal recorded after byte ``since`` of the log, if any."""
    with open(log, encoding="utf-8") as f:
        f.seek(since)
        first = f.readline().rstrip("\n")
    if not first:
        return None
    tier, what = first.split("\t", 1)
    return message(what, tier)
