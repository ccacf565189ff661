"""What is graded, stated where the student reads it: each handout function's docstring, and the edition's tests.

The grader judges a handout function by its checks only (:data:`lib.given.course.CHECKS`: the
public part that ``make check`` runs, the hidden part at grading), each by *value*, with the
judges and tolerances of :mod:`lib.given.catalogue`.  Nothing else is graded: not an error
message, not a warning, not the class of an exception raised on bad input.  Two things
follow, both made here, when ``make student`` builds the edition:

* :func:`with_graded_sections` appends to the docstring of every handout function of a module
  a ``Graded`` section: each of its checks (id, points, what it checks) and how a result is
  compared.  The list is the spec's, so a check added to the spec is stated at once.
* :func:`graded_tests` keeps, of a test module, the tests marked ``@pytest.mark.checks(<id>, ...)``
  (a test of what those checks judge, with their tolerances) and drops every other test: the
  workbook's tests of its own messages, warnings and precision stay in the workbook.  It refuses
  a kept test that names an unknown check or tests an exception or a warning.

``tests/test_student_loop.py`` runs the reference solution with every message reworded against
the edition's tests and the hidden checks: both must pass.
"""

from __future__ import annotations

import ast
import functools
import re
import textwrap
from collections import defaultdict

from lib.given import course
from lib.given.catalogue import ATOL, ATOL_MM, load_checks

#: How each judge of the catalogue compares a result (the public data say which judge a check's calls use).
COMPARED = {
    "matrices": f"matrices entry by entry, within {ATOL:g}; a frame with NaN in its input must be NaN",
    "angles": f"angles by the rotation they rebuild (within {ATOL:g} rad), so either valid solution passes, "
              "and at gimbal lock only t1 ± t3 counts",
    "branch": "and a check of the branch passes the handout's solution 1 only",
    "formula": f"the sympy matrix evaluated at points (radians) for its symbols t1 ... tn, within {ATOL:g}",
    "frames": f"the frame's matrices (within {ATOL:g}) and its origin V (within {ATOL_MM:g} mm)",
    "points": f"the coordinates, within {ATOL_MM:g} mm",
    "largest": "the frame number exactly and the signed difference to a relative 1e-9",
}
NOT_GRADED = ("Not graded: error messages and warnings (their wording or class), the handling of bad input, "
              "and anything not listed here.")


@functools.lru_cache(maxsize=1)
def _judges() -> dict:
    """check id -> the judges of its public calls (the public check data read once per process)."""
    judges = defaultdict(set)
    for check in load_checks():
        judges[check.id] |= {call.judge for call in check.calls if call.judge}
    return dict(judges)  # kept for the process: read with .get, never filled in by a lookup


def graded_section(function: str, indent: str = "    ") -> str:
    """The ``Graded`` section of ``function``'s docstring (numpydoc layout, ``indent`` before each line)."""
    spec = course.current()
    judges = _judges()
    lines = ["Graded", "------",
             "Each check below is run by ``make check`` (public part) and at grading (public and hidden parts):"]
    used = set()
    for check in (c for c in spec.checks if c.function == function):
        points = course.number(spec.points_of(check.id))
        note = ("0 points: a workbook convention, reported only" if check.advisory
                else f"{points} point" + ("" if points == "1" else "s"))
        lines.append(f"- ``{check.id}`` ({note}): {check.what}")
        used |= judges.get(check.id, set())
    order = [j for j in COMPARED if j in used]  # the branch's sentence after the angles'
    lines += ["Compared: " + "; ".join(COMPARED[j] for j in order) + ".", NOT_GRADED]
    wrapped = [w for line in lines for w in textwrap.wrap(line, 110 - len(indent), subsequent_indent="  ")]
    return "\n".join(indent + line if line else "" for line in wrapped)


def with_graded_sections(source: str) -> str:
    """``source`` of a ``lib`` module with a :func:`graded_section` closing the docstring of each of its
    ``__exercises__`` that is a handout function (other modules come back unchanged)."""
    tree = ast.parse(source)
    exercises = ()
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__exercises__" for t in node.targets):
            exercises = tuple(ast.literal_eval(node.value))
    lines = source.splitlines(keepends=True)
    edits = []
    for node in tree.body:
        if not (isinstance(node, ast.FunctionDef) and node.name in exercises and node.name in course.FUNCTIONS):
            continue
        doc = node.body[0]
        if not (isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant) and isinstance(doc.value.value, str)):
            raise SystemExit(f"{node.name}: a handout function needs a docstring (its contract)")
        last = lines[doc.end_lineno - 1]
        close = last.rstrip().rfind('"""')
        if close < 0 or not last.rstrip().endswith('"""'):
            raise SystemExit(f"{node.name}: its docstring must end with a line of its own ending in triple quotes")
        indent = " " * doc.col_offset
        before = last[:close].rstrip()
        section = graded_section(node.name, indent)
        text = (before + "\n" if before.strip() else "") + "\n" + section + "\n" + indent + '"""\n'
        edits.append((doc.end_lineno - 1, text))
    for k, text in sorted(edits, reverse=True):
        lines[k] = text
    out = "".join(lines)
    ast.parse(out)
    return out


def _marked_checks(node: ast.FunctionDef) -> list[str] | None:
    """The ids of a test's ``@pytest.mark.checks(...)`` (None: not marked)."""
    for deco in node.decorator_list:
        if isinstance(deco, ast.Call) and ast.unparse(deco.func) == "pytest.mark.checks":
            return [ast.literal_eval(a) for a in deco.args]
    return None


def graded_tests(source: str, name: str) -> str:
    """``source`` of a test module with only its ``@pytest.mark.checks`` tests (see the module docstring)."""
    tree = ast.parse(source)
    known = set(course.CHECK_IDS)
    lines = source.splitlines(keepends=True)
    dropped = []
    for node in tree.body:
        if not (isinstance(node, ast.FunctionDef) and node.name.startswith("test_")):
            continue
        ids = _marked_checks(node)
        if ids is None:
            first = min([d.lineno for d in node.decorator_list] + [node.lineno])
            dropped.append((first, node.end_lineno))
            continue
        if not ids or set(ids) - known:
            raise SystemExit(f"{name}: {node.name} names no check or an unknown one: {sorted(set(ids) - known)}")
        body = ast.unparse(node)
        if re.search(r"pytest\.(raises|warns)\(", body):
            raise SystemExit(f"{name}: {node.name} tests an exception or a warning, which no check grades: "
                             "leave it unmarked (the workbook's own test)")
    for first, last in sorted(dropped, reverse=True):
        del lines[first - 1:last]
        while first - 1 < len(lines) and first - 2 >= 0 and not lines[first - 2].strip() and not lines[first - 1].strip():
            del lines[first - 1]  # one blank line where a test was, not three
    out = "".join(lines)
    ast.parse(out)
    return out
