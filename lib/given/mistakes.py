"""Diagnoses that are reproductions: which modelled mistake gives exactly the result a function returned.

For every call of a check, the instructor's error model (``tools/error_model.py``,
not in the student edition) computes what the graded function returns with each
realistic mistake, alone and in pairs.  What the self-check needs of those results
is stored here as :class:`Digests` -- for each mistake, the frames where its result
is wrong and two random projections of its values there -- so the student edition
carries no result of the reference, only enough to recognise one.

A mistake *reproduces* a student's failing result when it is wrong in exactly the
same frames and its values there agree to the check's tolerance (both
projections).  A diagnosis names a mistake only when it reproduces every failing
call of the check and leaves every passing call right (:func:`consistent`):
nothing is inferred that the model did not show.

Results are compared in one canonical form per judge (:func:`canonical`): matrices
and points as their values, angles as the cosine and sine of each (so 179.9° and
-180.1° are one angle), a segment frame as its axes and its origin (in metres).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

#: How far a reproduced value may be from the mistake's: matrix entries, cos/sin of angles, metres (of mm / 1000)
TOLERANCE = 1e-6


@dataclass
class Digests:
    """What is kept of a call's modelled mistakes.

    ``tags[k]``: the mistakes (``a|b``: several that give one result) of entry ``k``; ``shapes[k]`` its result's
    shape; ``mask[k]``: its wrong frames (``numpy.packbits``); ``proj[k]``: two projections of its canonical values
    on those frames (on all, for a result shaped otherwise than the expected one); ``seed``: the projections'.
    """

    tags: list
    shapes: list
    mask: np.ndarray  # uint8 [nentries, nbytes]
    proj: np.ndarray  # float [nentries, 2]
    seed: int

    def all_tags(self) -> set[str]:
        return {t for group in self.tags for t in group.split("|")}


def canonical(got, judge: str, single: bool = False) -> np.ndarray:
    """A normalised result as ``[nframes, m]`` floats, the form in which two results are compared (``single``:
    one frame's result, ``[3]`` or ``[3, 3]``, is one frame)."""
    if judge == "frames":
        R, V = got
        R, V = np.asarray(R, dtype=float), np.asarray(V, dtype=float)
        if R.ndim == 3 and V.ndim == 2 and len(R) == len(V):
            return np.concatenate([R.reshape(len(R), -1), V / 1000.0], axis=1)
        return np.concatenate([R.ravel(), V.ravel() / 1000.0])[np.newaxis]
    if judge == "formula":
        got = got["values"]
    values = np.asarray(got, dtype=float)
    if judge in ("angles", "branch", "branch2"):
        rad = np.deg2rad(values)
        values = np.stack([np.cos(rad), np.sin(rad)], axis=-1)
    elif judge == "points":
        values = values / 1000.0
    if values.ndim == 0 or single:
        return values.reshape(1, -1)
    return values.reshape(len(values), -1) if values.ndim > 1 else values[np.newaxis]


def _weights(seed: int, shape) -> np.ndarray:
    return np.random.default_rng(seed).standard_normal((2,) + tuple(shape))


def _projection(values: np.ndarray, wrong: np.ndarray, seed: int) -> tuple[np.ndarray, float]:
    """The two projections of ``values`` [n, m] on the frames ``wrong``, and how far they may move when every
    value moves by :data:`TOLERANCE`."""
    W = _weights(seed, values.shape)[:, wrong]
    v = np.nan_to_num(values[wrong], nan=1e6)  # a NaN where the mistake has a number is no match
    return (W * v).sum(axis=(1, 2)), TOLERANCE * float(np.abs(W).sum(axis=(1, 2)).max()) + 1e-12


@functools.lru_cache(maxsize=64)
def _fingerprint_weights(size: int) -> np.ndarray:
    """The fixed weights of :func:`_fingerprint` for ``size`` values (drawn once per size, read-only)."""
    w = np.random.default_rng(size).uniform(0.5, 1.0, size)
    w.flags.writeable = False
    return w


def _fingerprint(c: np.ndarray) -> tuple[float, float]:
    """A weighted sum of ``c`` (NaN and ±inf as fixed numbers) and how far it may move when every value moves
    by 1e-9: two results :func:`numpy.allclose` (atol 1e-9, NaN equal) calls equal have sums this close."""
    w = _fingerprint_weights(c.size)
    v = np.nan_to_num(np.asarray(c, dtype=float).ravel(), nan=7.0e5, posinf=9.0e5, neginf=-9.0e5)
    return float(w @ v), 1e-9 * float(w.sum()) * (1 + 1e-6) + 1e-12 * float(np.abs(w * v).sum())  # + rounding


def make(results: dict, expected_shape: tuple, wrong_frames, judge: str, seed: int,
         single: bool = False) -> Digests | None:
    """:class:`Digests` of ``results`` (tag -> normalised result, each already unlike the reference's).

    ``wrong_frames(result)``: the frames where a result of the expected shape is wrong (bool ``[nframes]``).
    Results that agree with each other are one entry, their tags joined by ``|``; a result the judge accepts
    (wrong in no frame) is left out, so a mistake missing from a call's digests is one that passes it.
    """
    entries = []  # [tags, canonical, shape]
    sums: dict[tuple, list] = {}  # (shape, canonical shape) -> [(weighted sum, entry)]: a necessary test first
    for tag, result in results.items():
        shape = tuple(np.shape(result[0] if judge == "frames" else result["values"] if judge == "formula"
                               else result))
        c = canonical(result, judge, single and shape == tuple(expected_shape))
        total, tol = _fingerprint(c)
        group = sums.setdefault((shape, c.shape), [])
        for other, entry in group:  # values within 1e-9 of each other have sums within tol: compared in full
            if abs(other - total) <= tol and np.allclose(entry[1], c, rtol=0, atol=1e-9, equal_nan=True):
                entry[0].append(tag)
                break
        else:
            entries.append([[tag], c, shape])
            group.append((total, entries[-1]))
    if not entries:
        return None
    kept, masks, projs = [], [], []
    for tags, c, shape in entries:
        wrong = np.asarray(wrong_frames_of(c, shape, expected_shape, wrong_frames, tags[0], results))
        if not wrong.any():  # the judge accepts it (another valid solution, say): no mistake on this call
            continue
        kept.append((tags, shape))
        masks.append(wrong)
        projs.append(_projection(c, wrong, seed)[0])
    if not kept:
        return None
    width = max(len(m) for m in masks)
    packed = np.stack([np.packbits(np.pad(m, (0, width - len(m)))) for m in masks])
    return Digests(["|".join(tags) for tags, _ in kept], [list(shape) for _, shape in kept], packed,
                   np.array(projs), seed)


def wrong_frames_of(c, shape, expected_shape, wrong_frames, tag, results) -> np.ndarray:
    """A result's wrong frames: by the judge for the expected shape, every frame for another shape."""
    if tuple(shape) == tuple(expected_shape):
        return np.asarray(wrong_frames(results[tag]), dtype=bool)
    return np.ones(len(c), dtype=bool)


def reproducing(digests: Digests | None, got, expected_shape: tuple, wrong: np.ndarray | None, judge: str,
                single: bool = False) -> set:
    """The tags whose result is ``got`` (normalised; ``wrong``: its wrong frames when it has the expected shape)."""
    if digests is None:
        return set()
    shape = tuple(np.shape(got[0] if judge == "frames" else got["values"] if judge == "formula" else got))
    try:
        c = canonical(got, judge, single and shape == tuple(expected_shape))
    except (TypeError, ValueError):
        return set()
    if shape != tuple(expected_shape) or wrong is None:
        wrong = np.ones(len(c), dtype=bool)
    wrong = np.asarray(wrong, dtype=bool)
    if not wrong.any():
        return set()
    proj, tol = _projection(c, wrong, digests.seed)
    found = set()
    for k, tags in enumerate(digests.tags):
        if list(digests.shapes[k]) != list(shape):
            continue
        mask = np.unpackbits(digests.mask[k])[:len(wrong)].astype(bool)
        if np.array_equal(mask, wrong) and not np.unpackbits(digests.mask[k])[len(wrong):].any() and \
                np.all(np.abs(proj - digests.proj[k]) <= tol):
            found |= set(tags.split("|"))
    return found


def consistent(observed: list[tuple[Digests | None, set | None]]) -> list[str]:
    """The mistakes that explain a whole check: ``observed`` holds, per judged call, its digests and the tags
    that reproduce its result (None: the call passed).  A mistake must reproduce every failing call and leave
    every passing call right (not be among the mistakes that change it); in the digests' order."""
    order, universe = [], set()
    for digests, _ in observed:
        if digests is not None:
            for group in digests.tags:
                for tag in group.split("|"):
                    if tag not in universe:
                        universe.add(tag)
                        order.append(tag)
    if not any(found is not None for _, found in observed):
        return []
    keep = set(universe)
    for digests, found in observed:
        if found is None:  # passed: a mistake that changes this call's result is not the student's
            keep -= digests.all_tags() if digests is not None else set()
        else:
            keep &= found
    # the fewest mistakes that explain it: a pair is named only where no single mistake explains the check
    fewest = min((t.count("+") for t in keep), default=0)
    keep = {t for t in keep if t.count("+") == fewest}
    # the function's own mistakes before those of a function it calls
    return sorted(keep, key=lambda t: (":" in t.replace("pair:", ""), order.index(t)))
