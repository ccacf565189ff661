"""Runs one student submission for the grader, in its own process.

Started by ``grade.py`` as ``python -I grade_worker.py WORKDIR SUBMISSION``.
Protocol (one JSON object per line): the first reply says whether the
submission imported; then each request ``{"call", "args", "kwargs"}`` (array
arguments as ``{"npy": file}`` in WORKDIR) gets a reply ``{"ok": true, "npy":
file, ...}`` or ``{"ok": false, "error": ...}``.  Results leave as ``.npy``
files written with ``allow_pickle=False`` and as JSON: the grader never
unpickles anything from here, and compares the results in its own process.
"""

from __future__ import annotations

import importlib.util
import json
import os
import sys
import traceback
import warnings


def _quiet_stdout():
    """Keep a private channel to the grader; send the submission's prints to /dev/null."""
    channel = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    sys.stdout = open(os.devnull, "w")
    return channel


def _load(value, workdir):
    import numpy as np

    if isinstance(value, dict) and "npy" in value:
        return np.load(os.path.join(workdir, value["npy"]), allow_pickle=False)
    return value


def _call(module, request, workdir, counter):
    import numpy as np

    func = getattr(module, request["call"], None)
    if not callable(func):
        return {"ok": False, "error": f"the submission defines no function {request['call']!r}"}
    args = [_load(a, workdir) for a in request.get("args", [])]
    kwargs = {k: _load(v, workdir) for k, v in request.get("kwargs", {}).items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = func(*args, **kwargs)
    reply = {"ok": True}
    if request.get("symbolic"):  # RotFormula: report the symbols, evaluate at the grader's points
        import sympy as sp

        if not isinstance(result, sp.MatrixBase):
            return {"ok": False, "error": f"expected a sympy Matrix, got {type(result).__name__}"}
        symbols = sorted(result.free_symbols, key=lambda s: (len(s.name), s.name))
        reply["symbols"] = [s.name for s in symbols]
        reply["matrix_shape"] = list(result.shape)
        points = _load(request["symbolic"], workdir)
        numeric = sp.lambdify(symbols, result, "numpy")
        result = [np.array(numeric(*p[: len(symbols)]), dtype=float) for p in points]
    array = np.asarray(result)
    if array.dtype.kind not in "biuf":
        return {"ok": False, "error": f"expected a numeric array, got {type(result).__name__} of {array.dtype}"}
    name = f"result_{counter}.npy"
    np.save(os.path.join(workdir, name), array.astype(float), allow_pickle=False)
    reply.update(npy=name, shape=list(array.shape))
    return reply


def main() -> None:
    workdir, submission = sys.argv[1], sys.argv[2]
    channel = _quiet_stdout()
    os.chdir(workdir)
    sys.path.insert(0, workdir)  # the student edition's lib (stubs) is here, not the solution
    sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in type(f).__module__.lower()
                        and "editable" not in getattr(f, "__name__", "").lower()]

    def reply(obj):
        channel.write(json.dumps(obj) + "\n")
        channel.flush()

    try:
        spec = importlib.util.spec_from_file_location("submission", submission)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except BaseException as exc:  # noqa: BLE001 - anything the submission raises is its failure
        reply({"ok": False, "error": f"import failed: {type(exc).__name__}: {exc}"})
        return
    reply({"ok": True})
    for counter, line in enumerate(sys.stdin):
        try:
            reply(_call(module, json.loads(line), workdir, counter))
        except BaseException as exc:  # noqa: BLE001
            last = traceback.extract_tb(exc.__traceback__)[-1]
            reply({"ok": False, "error": f"{type(exc).__name__}: {exc} (line {last.lineno})"})


if __name__ == "__main__":
    main()
