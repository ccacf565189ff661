"""Runs one student submission for the grader, in its own process.

``grade.py`` starts one *zygote*, ``python -I grade_worker.py --zygote``: a
process that imports numpy and sympy once (and warms sympy's ``lambdify``), then
forks one worker per request line ``{"workdir", "mode", "submission"}`` and
answers ``{"pid": ...}``.  The fork costs milliseconds where a fresh interpreter
costs half a second of CPU, so grading a class is mostly the submissions' own
work.  Mode ``file``: ``submission`` is one ``.py`` defining the functions; mode
``lib``: the student's ``lib/rotations.py`` and ``lib/segments.py`` are already
in WORKDIR's ``lib`` beside the student edition's other modules.  A worker never
sees the grader's ``lib`` (the zygote does not import it), and a module patched
in one worker is copy-on-write, invisible to the zygote and the other workers.
The worker reads requests from the FIFO ``WORKDIR/requests`` and answers on
``WORKDIR/replies``; its own stdout goes to /dev/null, stderr to ``worker.log``.

Protocol (one JSON object per line): the first reply says what imported and which
handout functions are defined; then each request ``{"call", "args", "kwargs",
"output", "data"}`` (arrays as ``{"npy": file}`` in WORKDIR, marker mappings as
``{"mapping": {name: {"npy": file}}}``) gets ``{"ok": true, "npy": [files],
"meta": {...}}`` or ``{"ok": false, "error", "kind"}``.  The result is
normalised here with :func:`lib.catalogue.normalize` (a sympy matrix evaluated
at the given points, a segment frame reduced to ``(R, V)``) and leaves as
``.npy`` files written with ``allow_pickle=False`` and as JSON: the grader never
unpickles anything from here and judges the results in its own process.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import json
import os
import sys
import traceback
import warnings


def _load(value, workdir):
    import numpy as np

    if isinstance(value, dict) and "npy" in value:
        return np.load(os.path.join(workdir, value["npy"]), allow_pickle=False)
    if isinstance(value, dict) and "mapping" in value:
        return {name: _load(v, workdir) for name, v in value["mapping"].items()}
    return value


def _load_modules(workdir: str, mode: str, submission: str | None) -> tuple[dict, dict]:
    """function name -> function (what is defined), and module -> import error (None when it imported)."""
    from lib.catalogue import FUNCTIONS

    if mode == "file":
        spec = importlib.util.spec_from_file_location("submission", submission)
        module = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(module)
        except BaseException as exc:  # noqa: BLE001 - anything the submission raises is its failure
            return {}, {"submission": f"import failed: {type(exc).__name__}: {exc}"}
        return {n: getattr(module, n) for n in FUNCTIONS if callable(getattr(module, n, None))}, {"submission": None}
    functions, status = {}, {}
    for name in sorted(set(FUNCTIONS.values())):
        try:
            module = importlib.import_module(name)
        except BaseException as exc:  # noqa: BLE001
            status[name] = f"import failed: {type(exc).__name__}: {exc}"
            continue
        status[name] = None
        functions |= {n: getattr(module, n) for n, m in FUNCTIONS.items()
                      if m == name and callable(getattr(module, n, None))}
    return functions, status


def _call(functions, request, workdir, counter):
    import numpy as np

    from lib.catalogue import normalize

    func = functions.get(request["call"])
    if func is None:
        return {"ok": False, "error": f"the submission defines no function {request['call']!r}"}
    args = [_load(a, workdir) for a in request.get("args", [])]
    kwargs = {k: _load(v, workdir) for k, v in request.get("kwargs", {}).items()}
    data = {k: _load(v, workdir) for k, v in request.get("data", {}).items()}
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        result = func(*args, **kwargs)
    try:
        got = normalize(result, request.get("output", "array"), data)
    except TypeError as exc:
        return {"ok": False, "error": str(exc), "kind": ""}
    meta, arrays = {}, got
    if isinstance(got, dict):  # a formula: symbols and shape travel as JSON, the values as an array
        meta = {"symbols": got["symbols"], "shape": got["shape"]}
        arrays = (got["values"],)
    elif not isinstance(got, tuple):
        arrays = (got,)
    names = []
    for k, array in enumerate(arrays):
        names.append(f"result_{counter}_{k}.npy")
        np.save(os.path.join(workdir, names[-1]), np.asarray(array, dtype=float), allow_pickle=False)
    return {"ok": True, "npy": names, "meta": meta}


def serve(workdir: str, mode: str, submission: str | None, requests, channel) -> None:
    """Import the submission, then answer each request line of ``requests`` on ``channel``."""
    os.chdir(workdir)
    sys.path.insert(0, workdir)  # the student edition's lib (and the student's modules) is here, not the solution
    sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__.lower()
                        and "editable" not in getattr(f, "__name__", "").lower()]

    def reply(obj):
        channel.write(json.dumps(obj) + "\n")
        channel.flush()

    functions, status = _load_modules(workdir, mode, submission)
    reply({"ok": any(v is None for v in status.values()), "modules": status, "defined": sorted(functions),
           "error": next((v for v in status.values() if v), None)})
    for counter, line in enumerate(requests):
        try:
            reply(_call(functions, json.loads(line), workdir, counter))
        except BaseException as exc:  # noqa: BLE001
            last = traceback.extract_tb(exc.__traceback__)[-1]
            reply({"ok": False, "error": f"{exc} (line {last.lineno})", "kind": type(exc).__name__})


def zygote() -> None:
    """Fork a worker per request line (see the module docstring); never returns in a worker."""
    import signal

    import numpy  # noqa: F401 - imported once, for every worker
    import sympy

    t = sympy.Symbol("t")
    sympy.lambdify([t], sympy.Matrix([[sympy.cos(t)]]), "numpy")(0.0)  # sympy's printers, imported once
    def reap(signum, frame):  # reap finished workers at once: their CPU time is counted, no zombie stays "alive"
        with contextlib.suppress(ChildProcessError):
            while os.waitpid(-1, os.WNOHANG)[0]:
                pass

    signal.signal(signal.SIGCHLD, reap)
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:  # the worker
            try:
                os.setsid()
                requests = open(os.path.join(request["workdir"], "requests"), encoding="utf-8")
                channel = open(os.path.join(request["workdir"], "replies"), "w", buffering=1, encoding="utf-8")
                devnull = os.open(os.devnull, os.O_RDWR)
                for fd in (0, 1):
                    os.dup2(devnull, fd)
                log = os.open(os.path.join(request["workdir"], "worker.log"), os.O_WRONLY | os.O_CREAT | os.O_APPEND)
                os.dup2(log, 2)
                sys.stdout = open(os.devnull, "w")
                signal.signal(signal.SIGCHLD, signal.SIG_DFL)
                serve(request["workdir"], request["mode"], request.get("submission"), requests, channel)
            finally:
                os._exit(0)
        sys.stdout.write(json.dumps({"pid": pid}) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    if sys.argv[1:] != ["--zygote"]:
        raise SystemExit("usage: python -I grade_worker.py --zygote (started by grade.py)")
    zygote()
