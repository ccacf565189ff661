"""How alike two students' Python files are, for a list of pairs to look at (never a verdict).

The measure is winnowing (Schleimer, Wilkerson & Aiken 2003, the idea behind
MOSS): each file becomes a stream of tokens with names, numbers and strings
replaced by their kind and comments and docstrings dropped, so renaming
variables or rewording comments changes nothing; every run of :data:`K` tokens
is hashed, and the minimum of each window of :data:`WINDOW` hashes is kept as a
fingerprint.  Fingerprints of the code every student starts from (the student
edition's stubs) are removed.  The similarity of two files is the Jaccard index
of their fingerprint sets.  Written answers are compared the same way, on the
character 5-grams of their normalised text (:func:`text_fingerprints`).

Every step is linear in a text's length and bounded per pair: a text keeps at
most :data:`SKETCH` of its fingerprints (the smallest hashes: a bottom-k sketch,
:class:`Prints`), two texts whose fingerprint counts differ more than the
threshold allows are not compared at all (their Jaccard index cannot reach it),
and two sketches give the exact index when both texts are that small, else the
bottom-k estimate (Broder 1997) -- so 300 answers of 20,000 characters each cost
no more per pair than 300 of a line.
"""

from __future__ import annotations

import io
import keyword
import tokenize
import zlib
from collections import deque

K = 12  # tokens per hashed run
WINDOW = 6  # hashes per window
SIMILAR = 0.8  # pairs at or above this are listed
CHARS = 5  # characters per hashed run of a written answer
SKETCH = 512  # fingerprints kept per text (the smallest hashes)


def tokens(source: str) -> list[str]:
    """The normalised token stream: names -> ``N`` (keywords kept), numbers -> ``0``, strings -> ``S``."""
    out = []
    previous = tokenize.NEWLINE
    try:
        stream = list(tokenize.generate_tokens(io.StringIO(source).readline))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        return source.split()
    for tok in stream:
        kind = tok.type
        if kind in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
                    tokenize.ENDMARKER, tokenize.ENCODING):
            if kind in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT):
                previous = kind
            continue
        if kind == tokenize.STRING and previous in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT):
            previous = kind  # a docstring or a bare string statement
            continue
        previous = kind
        if kind == tokenize.NAME:
            out.append(tok.string if keyword.iskeyword(tok.string) else "N")
        elif kind == tokenize.NUMBER:
            out.append("0")
        elif kind in (tokenize.STRING, getattr(tokenize, "FSTRING_START", -1)):
            out.append("S")
        else:
            out.append(tok.string)
    return out


def _winnow(hashes: list[int]) -> set[int]:
    """The minimum of every window of :data:`WINDOW` hashes (a monotone queue: linear time)."""
    if len(hashes) <= WINDOW:
        return set(hashes)
    kept, window = set(), deque()
    for k, h in enumerate(hashes):
        while window and hashes[window[-1]] >= h:
            window.pop()
        window.append(k)
        if window[0] <= k - WINDOW:
            window.popleft()
        if k >= WINDOW - 1:
            kept.add(hashes[window[0]])
    return kept


def fingerprints(source: str) -> set[int]:
    """The winnowed hashes of a file's token stream."""
    toks = tokens(source)
    return _winnow([zlib.crc32(" ".join(toks[k:k + K]).encode()) for k in range(max(len(toks) - K + 1, 0))])


def text_fingerprints(text: str) -> set[int]:
    """The winnowed hashes of a text's runs of :data:`CHARS` characters (a written answer, normalised): a
    polynomial hash of each run and the minimum of each window, in numpy (a 20,000-character answer: ~1 ms)."""
    import numpy as np

    codes = np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32).astype(np.uint64)
    n = len(codes) - CHARS + 1
    if n <= 0:
        return set()
    hashes = np.zeros(n, dtype=np.uint64)
    with np.errstate(over="ignore"):
        for j in range(CHARS):  # sum of code * 1000003^(CHARS-1-j), modulo 2^64
            hashes = hashes * np.uint64(1000003) + codes[j:j + n]
        hashes ^= hashes >> np.uint64(29)
    hashes = (hashes & np.uint64(0xFFFFFFFF)).astype(np.int64)
    if n <= WINDOW:
        return set(hashes.tolist())
    return set(np.lib.stride_tricks.sliding_window_view(hashes, WINDOW).min(axis=1).tolist())


def similarity(a: set[int], b: set[int]) -> float:
    """Jaccard index of two fingerprint sets (0 when either is empty)."""
    return len(a & b) / len(a | b) if a and b else 0.0


class Prints:
    """A text's fingerprints, bounded: how many it has, and the :data:`SKETCH` smallest."""

    __slots__ = ("size", "kept")

    def __init__(self, hashes: set[int]):
        self.size = len(hashes)
        self.kept = frozenset(hashes if self.size <= SKETCH else sorted(hashes)[:SKETCH])

    def resemblance(self, other: Prints) -> float:
        """The Jaccard index of the two texts' fingerprints: exact when both kept all of theirs, else the
        bottom-k estimate (the share, among the :data:`SKETCH` smallest hashes of either, of those in both)."""
        if not self.size or not other.size:
            return 0.0
        if len(self.kept) == self.size and len(other.kept) == other.size:
            return similarity(self.kept, other.kept)
        union = sorted(self.kept | other.kept)[:SKETCH]
        top = union[-1]
        return sum(1 for h in self.kept & other.kept if h <= top) / len(union)


def similar_pairs(files: dict[str, str], template: str = "", threshold: float = SIMILAR,
                  fingerprint=fingerprints) -> list[tuple]:
    """``(similarity, name_a, name_b)`` of every pair at or above ``threshold``, most alike first.

    ``files``: name -> source (or text, with ``fingerprint=text_fingerprints``); ``template``: the code everyone
    starts from (its fingerprints are removed).
    """
    common = fingerprint(template) if template else set()
    prints = {name: Prints(fingerprint(src) - common) for name, src in files.items()}
    names = sorted(prints)
    pairs = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            small, large = sorted((prints[a].size, prints[b].size))
            if not small or small < threshold * large:  # |A & B| / |A | B| <= small / large
                continue
            s = prints[a].resemblance(prints[b])
            if s >= threshold:
                pairs.append((round(s, 3), a, b))
    return sorted(pairs, reverse=True)
