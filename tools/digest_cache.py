"""A disk cache of the modelled mistakes' digests (:func:`check_cases.model_digests`), shared by every process.

What the error model returns on a call depends only on the model's code, the
reference solution and the call itself, so a digest is computed once per
machine and code version rather than once per grading process: a regrade, the
second TA's run and every grader a test starts read it back.  The key is a
SHA-256 of

* every ``.py`` file under ``lib/`` and ``tools/`` (the reference, the model, the
  judge: any edit there is a new key; conservative by construction), numpy's and
  Python's versions, and this format's :data:`VERSION`;
* the graded function, the projections' seed, and the call's arguments, keyword
  arguments, judge, output kind and data (arrays by dtype, shape and bytes).

An entry is one ``.npz`` (or an empty ``.none`` file: the model found no mistake
that changes this call), written to a temporary name and renamed, so a reader
never sees half an entry and two processes computing one key at once are both
right.  The cache lives in ``build/cache/digests`` (``HMA_DIGEST_CACHE`` moves it;
``off`` turns it off).  It holds results of the instructor's model on the
hidden inputs: it belongs with the instructor's files (the grader's sandboxes
never see ``build/``), not in the student edition.
"""

from __future__ import annotations

import functools
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

import disk_cache
from lib.given.mistakes import Digests

ROOT = Path(__file__).resolve().parents[1]
VERSION = 1  # the entry's format


def folder() -> Path | None:
    """Where entries live, or None when the cache is off."""
    return disk_cache.folder("HMA_DIGEST_CACHE", "digests")


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A digest of everything the model's results can depend on besides the call (see the module's docstring)."""
    h = hashlib.sha256(f"{VERSION} {np.__version__} {sys.version}".encode())
    for path in sorted([*(ROOT / "lib").rglob("*.py"), *(ROOT / "tools").rglob("*.py")]):
        h.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def _feed(h, value) -> None:
    """Add ``value`` (plain values, arrays, mappings, sequences) to ``h`` without ambiguity."""
    if isinstance(value, (np.ndarray, np.generic)):
        a = np.ascontiguousarray(value)
        h.update(f"a{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    elif isinstance(value, dict):
        h.update(f"d{len(value)}".encode())
        for k in sorted(value, key=repr):
            _feed(h, k)
            _feed(h, value[k])
    elif isinstance(value, (list, tuple)):
        h.update(f"{type(value).__name__[0]}{len(value)}".encode())
        for v in value:
            _feed(h, v)
    elif value is None or isinstance(value, (bool, int, float, str, bytes)):
        h.update(f"s{type(value).__name__}:{value!r};".encode())
    else:  # an argument kind nobody taught this cache: never a key two different calls could share
        raise TypeError(f"digest_cache cannot key a {type(value).__name__}")


def key(function: str, call, seed: int) -> str:
    """The entry's name for ``function``'s modelled mistakes on ``call`` with projection seed ``seed``."""
    h = hashlib.sha256(code_version().encode())
    _feed(h, [function, seed, call.args, call.kwargs, call.judge, call.output, call.data])
    return h.hexdigest()


def _read(path: Path) -> Digests | None:
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(bytes(z["meta"]).decode())
        return Digests(meta["tags"], meta["shapes"], z["mask"], z["proj"], meta["seed"])


def _write(path: Path, digests: Digests | None) -> bool:
    def write(fh):
        if digests is not None:
            meta = json.dumps({"tags": digests.tags, "shapes": digests.shapes, "seed": digests.seed}).encode()
            np.savez(fh, meta=np.frombuffer(meta, dtype=np.uint8), mask=digests.mask, proj=digests.proj)

    return disk_cache.write_atomically(path, write)


def cached(function: str, call, seed: int, compute) -> Digests | None:
    """``compute()`` (the digests of ``function`` on ``call``), read from the cache when an earlier process
    computed them, else computed and stored.  An unreadable entry is computed again."""
    where = folder()
    if where is None:
        return compute()
    try:
        name = key(function, call, seed)
    except TypeError:  # a call this cache cannot key: computed, never stored
        return compute()
    base = where / name[:2] / name
    for suffix in (".npz", ".none"):
        path = base.with_suffix(suffix)
        if path.exists():
            if suffix == ".none":
                return None
            try:
                return _read(path)
            except (OSError, ValueError, KeyError):
                break
    digests = compute()
    _write(base.with_suffix(".none" if digests is None else ".npz"), digests)  # a full disk: the result, uncached
    return digests
