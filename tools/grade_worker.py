"""Runs one student submission's functions for the grader, inside its sandbox (``tools/sandbox.py``).

``grade.py`` starts ``python grade_worker.py MODE BOX [SUBMISSION]`` in the
submission's box: ``BOX`` holds ``lib/`` (the student edition's modules, the
student's ``rotations.py`` / ``segments.py`` over them); a call's arrays come
with its request, never before.  Mode ``file``: ``SUBMISSION`` is one ``.py`` defining the
functions; mode ``lib``: the functions are imported from ``lib``.

Protocol, one JSON object per line: requests on standard input; replies on a
private copy of the original standard output (the submission's own prints go
to /dev/null).  The first reply says what imported, which handout functions
are defined and which modules are loaded; ``{"loaded": true}`` asks for the
loaded modules again (after the checks).  Each request ``{"call", "args", "kwargs", "output", "data"}``
(arrays inline as ``{"b64": <.npy bytes>, "key": k}``, or ``{"ref": k}`` for one
sent before -- a copy each time, so a function that changes its input in place
changes no later call's; marker mappings as
``{"mapping": {name: value}}``, an earlier reply's first result as
``{"result": k}``) gets ``{"ok": true, "arrays": [base64 .npy], "meta": {...}}``
or ``{"ok": false, "error", "kind"}``.  The result is normalised here with
:func:`lib.given.catalogue.normalize` (a sympy matrix evaluated at the given points,
a segment frame reduced to ``(R, V)``) and sent as ``.npy`` bytes written
with ``allow_pickle=False``: the grader reads them without pickle, checks
their size and kind, and judges them in its own process.
"""

from __future__ import annotations

import base64
import importlib
import importlib.util
import io
import json
import os
import sys
import traceback
import warnings


ARRAYS: dict = {}  # inputs sent with a key, kept for later requests that name them ({"ref": key})


def _load(value, inputs, results):
    import numpy as np

    if isinstance(value, dict) and "b64" in value:
        array = np.load(io.BytesIO(base64.b64decode(value["b64"])), allow_pickle=False)
        if "key" in value:
            ARRAYS[value["key"]] = array
        return array.copy() if "key" in value else array
    if isinstance(value, dict) and "ref" in value:  # an input this worker was sent before
        return ARRAYS[value["ref"]].copy()
    if isinstance(value, dict) and "result" in value:
        return np.array(results[int(value["result"])], dtype=float)
    if isinstance(value, dict) and "mapping" in value:
        return {name: _load(v, inputs, results) for name, v in value["mapping"].items()}
    return value


def _load_modules(mode: str, submission: str | None) -> tuple[dict, dict]:
    """function name -> function (what is defined), and module -> import error (None when it imported)."""
    from lib.given.catalogue import FUNCTIONS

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


def _npy(array) -> str:
    import numpy as np

    buffer = io.BytesIO()
    np.save(buffer, np.asarray(array, dtype=float), allow_pickle=False)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _call(functions, request, inputs, results):
    import numpy as np

    from lib.given.catalogue import normalize

    func = functions.get(request["call"])
    if func is None:
        return {"ok": False, "error": f"the submission defines no function {request['call']!r}"}
    args = [_load(a, inputs, results) for a in request.get("args", [])]
    kwargs = {k: _load(v, inputs, results) for k, v in request.get("kwargs", {}).items()}
    data = {k: _load(v, inputs, results) for k, v in request.get("data", {}).items()}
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
    results[-1] = arrays[0]
    return {"ok": True, "arrays": [_npy(a) for a in arrays], "meta": meta}


def loaded_modules() -> list:
    """Every module loaded in this process so far (the grader keeps the rotation libraries among them)."""
    return sorted(name for name in list(sys.modules) if isinstance(name, str))


def serve(mode: str, box: str, submission: str | None) -> None:
    """Import the submission, then answer each request line of standard input (see the module docstring)."""
    channel = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    devnull = os.open(os.devnull, os.O_RDWR)
    os.dup2(devnull, 1)
    sys.stdout = open(os.devnull, "w")
    sys.path.insert(0, box)  # the student edition's lib with the student's modules; never the solution
    inputs = os.path.join(box, "inputs")

    def reply(obj):
        channel.write(json.dumps(obj) + "\n")
        channel.flush()

    functions, status = _load_modules(mode, submission)
    reply({"ok": any(v is None for v in status.values()), "modules": status, "defined": sorted(functions),
           "error": next((v for v in status.values() if v), None), "loaded": loaded_modules()})
    results = []
    for line in sys.stdin:
        results.append(None)  # request k's first result, for a later {"result": k}
        try:
            request = json.loads(line)
            if request.get("loaded"):
                reply({"ok": True, "loaded": loaded_modules()})
                continue
            reply(_call(functions, request, inputs, results))
        except BaseException as exc:  # noqa: BLE001
            last = traceback.extract_tb(exc.__traceback__)[-1:]
            where = f" (line {last[0].lineno})" if last else ""
            reply({"ok": False, "error": f"{exc}{where}", "kind": type(exc).__name__})


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4) or sys.argv[1] not in ("file", "lib"):
        raise SystemExit("usage: python grade_worker.py file|lib BOX [SUBMISSION] (started by grade.py)")
    serve(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) == 4 else None)
