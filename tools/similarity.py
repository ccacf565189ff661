"""How alike two students' Python files are, for a list of pairs to look at (never a verdict).

The measure is winnowing (Schleimer, Wilkerson & Aiken 2003, the idea behind
MOSS): each file becomes a stream of tokens with names, numbers and strings
replaced by their kind and comments and docstrings dropped, so renaming
variables or rewording comments changes nothing; every run of :data:`K` tokens
is hashed, and the minimum of each window of :data:`WINDOW` hashes is kept as a
fingerprint.  Fingerprints of the code every student starts from (the student
edition's stubs) are removed.  The similarity of two files is the Jaccard index
of their fingerprint sets.
"""

from __future__ import annotations

import io
import keyword
import tokenize
import zlib

K = 12  # tokens per hashed run
WINDOW = 6  # hashes per window
SIMILAR = 0.8  # pairs at or above this are listed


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


def fingerprints(source: str) -> set[int]:
    """The winnowed hashes of a file's token stream."""
    toks = tokens(source)
    hashes = [zlib.crc32(" ".join(toks[k:k + K]).encode()) for k in range(max(len(toks) - K + 1, 0))]
    if len(hashes) <= WINDOW:
        return set(hashes)
    return {min(hashes[k:k + WINDOW]) for k in range(len(hashes) - WINDOW + 1)}


def similarity(a: set[int], b: set[int]) -> float:
    """Jaccard index of two fingerprint sets (0 when either is empty)."""
    return len(a & b) / len(a | b) if a and b else 0.0


def similar_pairs(files: dict[str, str], template: str = "", threshold: float = SIMILAR) -> list[tuple]:
    """``(similarity, name_a, name_b)`` of every pair at or above ``threshold``, most alike first.

    ``files``: name -> source; ``template``: the code everyone starts from (its fingerprints are removed).
    """
    common = fingerprints(template) if template else set()
    prints = {name: fingerprints(src) - common for name, src in files.items()}
    names = sorted(prints)
    pairs = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            s = similarity(prints[a], prints[b])
            if s >= threshold:
                pairs.append((round(s, 3), a, b))
    return sorted(pairs, reverse=True)
