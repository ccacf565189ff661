"""Execute notebooks reproducibly: no timestamps, no widget state, no kernel noise.

Used to store the workbook's outputs (``tools/execute_notebooks.py``), to build
the book and the student edition, by the student's ``make submit`` and by the
grader.  The kernel is a separate process: ``env`` sets its environment (e.g.
``PYTHONPATH`` to the folder whose ``lib`` it should import) and ``limit`` bounds
the whole notebook's run time.  :func:`execute_each` runs several notebooks in
turn in one kernel (``make submit``, the grader), each as if in a fresh one
(:data:`FRESH`, :data:`RESET`): a kernel's start and the imports of numpy,
matplotlib and sympy are paid once, not once per notebook.
"""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError, DeadKernelError

DRAFT = "HMA_FIGURES"  # lib.given.plots.DRAFT (not imported: this module runs before matplotlib is wanted)

KERNEL = "python3"
TIMEOUT = 600  # seconds per cell


def clean(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Drop what changes from run to run without being content; one output per run of a stream (the kernel
    splits what a cell prints into messages as its buffer fills, differently from run to run)."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("collapsed", None)
        cell.metadata.pop("scrolled", None)
        merged = []
        for out in cell.get("outputs", []):
            if (out.get("output_type") == "stream" and merged and merged[-1].get("output_type") == "stream"
                    and merged[-1].get("name") == out.get("name")):
                merged[-1]["text"] = "".join(merged[-1]["text"]) + "".join(out["text"])
            else:
                merged.append(out)
        if "outputs" in cell:
            cell.outputs = merged
    return nb


#: Run (silently, out of the history) when a kernel starts: what a fresh kernel has, for :data:`RESET`; and
#: autoreload made a no-op (a batch run: no file changes while it runs; each cell stat-ed every module, 1 s of 10).
FRESH = """\
def _hma_fresh(ip=get_ipython()):
    import os, sys, warnings
    import numpy
    from IPython.extensions import autoreload
    # no file changes while a batch run runs: %autoreload's stat of every module before each cell is moot
    autoreload.ModuleReloader.check = lambda self, *args, **kwargs: None
    ip._hma_fresh = {"cwd": os.getcwd(), "path": list(sys.path), "environ": dict(os.environ),
                     "filters": list(warnings.filters), "numpy": (numpy.geterr(), numpy.get_printoptions()),
                     "extensions": set(ip.extension_manager.loaded)}
_hma_fresh()
del _hma_fresh
"""
#: Run between two notebooks in one kernel: the next one starts as in a fresh kernel.  Every name is gone
#: (``%reset -f``), every figure closed; the working directory, ``sys.path``, the environment, the warnings
#: filters, numpy's error and print settings and the execution count are those of the fresh kernel, and an
#: IPython extension a notebook loaded is unloaded with the cell hooks it registered (``%load_ext autoreload``
#: loads it again).  What stays is what a notebook cannot reach by its names: the modules already imported
#: (the same files) and matplotlib's settings.
RESET = """\
def _hma_reset(ip=get_ipython()):
    import gc, os, sys, warnings
    import numpy
    fresh = ip._hma_fresh
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
    collect, gc.collect = gc.collect, lambda generation=2: 0  # %reset -f without its full collections (a
    try:  # second after sympy's objects): what refcounting frees is freed now, the rest by the next collection
        ip.reset(new_session=False)
    finally:
        gc.collect = collect
    os.chdir(fresh["cwd"])
    sys.path[:] = fresh["path"]
    os.environ.clear()
    os.environ.update(fresh["environ"])
    warnings.filters[:] = fresh["filters"]
    warnings._filters_mutated()
    numpy.seterr(**fresh["numpy"][0])
    numpy.set_printoptions(**fresh["numpy"][1])
    gone = tuple(ip.extension_manager.loaded - fresh["extensions"])
    ip.extension_manager.loaded.intersection_update(fresh["extensions"])
    for found in ip.events.callbacks.values() if gone else ():
        found[:] = [f for f in found if not (getattr(f, "__module__", None) or "").startswith(gone)]
    ip.execution_count = 1
_hma_reset()  # its own name went with %reset
"""


def _client(nb, cwd: Path, allow_errors: bool, deadline: list) -> NotebookClient:
    return NotebookClient(
        nb,
        kernel_name=KERNEL,
        timeout=TIMEOUT,
        timeout_func=lambda cell: TIMEOUT if deadline[0] is None else max(1, int(deadline[0] - time.monotonic())),
        record_timing=False,
        allow_errors=allow_errors,
        resources={"metadata": {"path": str(cwd)}},
    )


def _kernel(env: dict | None) -> dict:
    """How the kernel is started: ``env`` (default: this process's), its own output to /dev/null -- its stderr is
    noise here (its TCP warning, a ZMQ traceback when a timed-out kernel is killed): what a cell prints reaches
    the notebook through the kernel's messages, not this stream."""
    return {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, **({} if env is None else {"env": env})}


def _silent(client: NotebookClient, code: str) -> bool:
    """Run ``code`` in the client's kernel, out of the history and with no output; True when it raised nothing."""
    reply = client.wait_for_reply(client.kc.execute(code, silent=True, store_history=False))
    return reply is not None and reply["content"].get("status") == "ok"


def execute_each(nbs, cwd: Path, allow_errors: bool = False, env: dict | None = None, limit: float | None = None,
                 full_figures=None):
    """Run the notebooks ``nbs`` in turn in one kernel, each as if in a fresh one (:data:`RESET`).

    Parameters as for :func:`execute`; ``limit`` is per notebook.  ``full_figures`` (a function of a notebook:
    the indices of its cells whose figures are kept) makes a draft run: every other cell draws its figures but
    keeps no picture (:data:`lib.given.plots.DRAFT`).

    Yields
    ------
    k, nb, stopped
        The index of each notebook in ``nbs`` as it ends, the notebook (executed in place and cleaned) and
        None, or the ``CellTimeoutError`` (its limit) or ``DeadKernelError`` that stopped it; after either,
        and when a reset fails, the next notebook gets a new kernel.
    """
    if full_figures is not None:
        env = {**(os.environ if env is None else env), DRAFT: "draft"}
    pending = list(enumerate(nbs))
    while pending:
        deadline = [None]
        client = _client(pending[0][1], cwd, allow_errors, deadline)
        with client.setup_kernel(**_kernel(env)):
            info = client.wait_for_reply(client.kc.kernel_info())
            if not _silent(client, FRESH):
                raise RuntimeError("the kernel could not record its fresh state")
            while pending:
                k, nb = pending.pop(0)
                clean(nb)
                client.nb = nb
                client.reset_execution_trackers()
                if info is not None and "language_info" in info["content"]:
                    nb.metadata["language_info"] = info["content"]["language_info"]
                deadline[0] = None if limit is None else time.monotonic() + limit
                full, drafting = set() if full_figures is None else set(full_figures(nb)), full_figures is not None
                try:
                    for index, cell in enumerate(nb.cells):
                        if full_figures is not None and drafting == (index in full) and cell.cell_type == "code":
                            drafting = not drafting
                            _silent(client, f"__import__('os').environ[{DRAFT!r}] = 'draft'" if drafting
                                    else f"__import__('os').environ.pop({DRAFT!r}, None)")
                        client.execute_cell(cell, index)
                except (CellTimeoutError, DeadKernelError) as exc:
                    yield k, clean(nb), exc
                    break  # a new kernel for the rest
                yield k, clean(nb), None
                if pending and not _silent(client, RESET):
                    break


def execute(nb: nbformat.NotebookNode, cwd: Path, allow_errors: bool = False, env: dict | None = None,
            limit: float | None = None) -> nbformat.NotebookNode:
    """Run every cell of ``nb`` with the working directory ``cwd``; return the cleaned notebook.

    Parameters
    ----------
    nb : NotebookNode
        Executed in place.
    cwd : Path
        The kernel's working directory.
    allow_errors : bool
        Keep going past failing cells (their error is stored as their output).
    env : dict, optional
        The kernel's whole environment (default: this process's).
    limit : float, optional
        Seconds for the whole notebook; a cell still running then is stopped and
        ``nbclient.exceptions.CellTimeoutError`` raised (the kernel is shut down).
    """
    clean(nb)
    _client(nb, cwd, allow_errors, [None if limit is None else time.monotonic() + limit]).execute(**_kernel(env))
    return clean(nb)
