"""The numbers a notebook's prose states, and whether the notebook's own outputs bear them out.

*Prose* is a notebook's Markdown cells and the Markdown its ``prose`` cells display; *outputs* are the
text its code cells print.  A number of the prose counts when it carries a unit (``68°``, ``$60^\\circ$``,
``24%``, ``1.03 秒``, ``159 幀``, ``120 Hz``, ``73.5 kg``, ``30 ms``, ``100 mm``); it is *borne out* by a run
when a line printed in the same section (cells under the same ``#``/``##`` heading) with the same unit
(``deg``, ``%``, ``s``, ``frames``, ``Hz``, ``kg``, ``mm``) holds a number that rounds to it at the prose's
precision (``68°`` by 67.6; ``1.03 s`` by 1.034).

:func:`contradicted` compares two runs of one notebook: a number that the course trial's run bears out
describes that trial's data; if the same number stands in the prose of a run on another trial, that run
must bear it out too.  Numbers no output bears out on the course trial (``5%`` of body weight, the
handout's ``90°``) are the method's, the same on every trial.
"""

from __future__ import annotations

import re

import nbformat

#: prose unit -> the words that mark the same unit in a printed line
UNITS = {
    "deg": (r"°|\^\\circ|\^{\\circ}|度(?!量)", ("deg", "°")),
    "%": (r"%|%", ("%",)),
    "s": (r"秒|s\b", (" s", "s)", "s,", "s;")),
    "ms": (r"ms\b|毫秒", ("ms",)),
    "frames": (r"幀|frames?\b", ("frame",)),
    "Hz": (r"Hz", ("Hz",)),
    "kg": (r"kg|公斤", ("kg",)),
    "mm": (r"mm\b|公釐", ("mm",)),
}
NUMBER = r"[-−+]?\d+(?:\.\d+)?"
#: ``60–70°``, ``$-16.6^\circ$``, ``約 48%``: one or two numbers (a range) and the unit after them
PROSE = re.compile(rf"(?P<a>{NUMBER})(?:\s*(?:–|-|~|到|至)\s*(?P<b>{NUMBER}))?\s*\$?\s*(?P<unit>"
                   + "|".join(f"(?:{pattern})" for pattern, _ in UNITS.values()) + ")")
PRINTED = re.compile(NUMBER)


def _unit(token: str) -> str:
    for name, (pattern, _) in UNITS.items():
        if re.fullmatch(pattern, token):
            return name
    raise ValueError(token)


def prose_numbers(text: str) -> list[tuple[str, str, str]]:
    """``(number as written, unit, the sentence)`` of each number with a unit in ``text``."""
    found = []
    for sentence in re.split(r"(?<=[。;;!?\n])", text):
        for m in PROSE.finditer(sentence):
            unit = _unit(m.group("unit"))
            for key in ("a", "b"):
                if m.group(key):
                    found.append((m.group(key).replace("−", "-"), unit, sentence.strip()))
    return found


def _markdown_of(output) -> str:
    data = output.get("data", {})
    text = data.get("text/markdown", "")
    return "".join(text) if isinstance(text, list) else text


def prose_of(nb: nbformat.NotebookNode) -> list[tuple[int, str]]:
    """``(cell index, text)`` of the prose: Markdown cells, and the Markdown that code cells display."""
    out = []
    for k, cell in enumerate(nb.cells):
        if cell.cell_type == "markdown":
            out.append((k, cell.source))
        elif cell.cell_type == "code":
            out += [(k, _markdown_of(o)) for o in cell.get("outputs", []) if _markdown_of(o)]
    return out


def sections(nb: nbformat.NotebookNode) -> list[int]:
    """Each cell's section: the index of the Markdown cell whose ``#`` or ``##`` heading opened it (a cell that
    starts with one opens its own; one with a heading further down opens a section for the cells after it)."""
    out, current = [], 0
    for k, cell in enumerate(nb.cells):
        heading = cell.cell_type == "markdown" and re.search(r"^#{1,2} ", cell.source, flags=re.M)
        if heading and heading.start() == len(cell.source) - len(cell.source.lstrip()):
            current = k
        out.append(current)
        if heading:
            current = k
    return out


def printed_lines(nb: nbformat.NotebookNode, section: int | None = None) -> list[str]:
    """Every line the code cells print (streams and plain-text results; not the Markdown they display);
    ``section``: only those of the cells in that section (:func:`sections`)."""
    lines = []
    where = sections(nb)
    for k, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or (section is not None and where[k] != section):
            continue
        for o in cell.get("outputs", []):
            if o.get("output_type") == "stream":
                text = o.get("text", "")
            elif not _markdown_of(o):
                text = o.get("data", {}).get("text/plain", "")
            else:
                continue
            lines += ("".join(text) if isinstance(text, list) else text).splitlines()
    return lines


def borne_out(number: str, unit: str, lines: list[str]) -> bool:
    """True when a printed line with ``unit`` holds a number that rounds to ``number`` at its precision."""
    decimals = len(number.split(".")[1]) if "." in number else 0
    value, half = float(number), 0.5 * 10 ** -decimals + 1e-9
    words = UNITS[unit][1]
    for line in lines:
        if not any(w in line for w in words):
            continue
        for m in PRINTED.finditer(line):
            printed = float(m.group())
            if abs(printed - value) <= half:
                return True
    return False


def _generated(nb: nbformat.NotebookNode) -> dict[int, set]:
    """Cell index -> the (number, unit) pairs of the Markdown that cell displayed."""
    out: dict[int, set] = {}
    for k, text in prose_of(nb):
        if nb.cells[k].cell_type == "code":
            out.setdefault(k, set()).update((n, u) for n, u, _ in prose_numbers(text))
    return out


def contradicted(course: nbformat.NotebookNode, other: nbformat.NotebookNode) -> list[str]:
    """The prose numbers of ``other`` (a run on another trial) that describe the course trial's data
    (``course`` bears them out) and that ``other``'s own outputs do not bear out: one line each.

    Of the Markdown a ``prose`` cell displays, only the numbers it states on both trials count: a number
    that changed with the trial was formatted from the results; one that did not may be typed in."""
    course_generated, where = _generated(course), sections(other)
    problems = []
    for k, text in prose_of(other):
        generated = other.cells[k].cell_type == "code"
        course_lines, other_lines = printed_lines(course, where[k]), printed_lines(other, where[k])
        for number, unit, sentence in prose_numbers(text):
            if float(number) == 0:
                continue  # 0 is the identity, the reference, the start: never the data's
            if generated and (number, unit) not in course_generated.get(k, set()):
                continue
            if borne_out(number, unit, course_lines) and not borne_out(number, unit, other_lines):
                problems.append(f"cell {k}: {number} {unit} in {sentence[:160]!r}")
    return problems
