"""The student's self-check: the public checks of a handout function, with a diagnosis per failure.

In a notebook, right after an exercise::

    check("Rot2Ang")

prints one line per public check (passed or failed, what was checked, the worst
difference) and, under each failure, what the mistake most likely is (one zh-TW
sentence and a tag such as ``[transposed]``).  Every line is in the edition's language
(:mod:`lib.given.messages`: ``selfcheck.*``, ``judge.*`` and ``check.<id>``).  The function is looked up in
``lib.rotations``, ``lib.segments`` or ``lib.joints`` each time, so a saved change is checked at
once (the notebooks also load ``autoreload``).  From a terminal, ``make check``
(or ``python -m lib.given.selfcheck [FUNCTION ...]``) runs every public check, grouped
by function, and ends with ``selfcheck.summary`` (``public checks: X/Y``; zh-TW
``公開檢查 (public checks):X/Y``; :func:`lib.given.messages.read` reads it back).

The checks and their expected results are the catalogue's public data
(:mod:`lib.given.catalogue`); the instructor's grading runs these and hidden ones.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections import defaultdict

from lib.given.catalogue import FUNCTIONS, Outcome, diagnose_together, load_checks, note_upstream, running
from lib.given.course import CALLS
from lib.given.messages import pad, say, width

_checks_by_function = None


def public_checks() -> dict:
    """function name -> its public checks (read once per process)."""
    global _checks_by_function
    if _checks_by_function is None:
        grouped = defaultdict(list)
        for check in load_checks():
            grouped[check.function].append(check)
        _checks_by_function = dict(grouped)
    return _checks_by_function


def _function(name: str):
    module = importlib.import_module(FUNCTIONS[name])
    func = getattr(module, name, None)
    if not callable(func):
        raise ValueError(say("selfcheck.no_function", module=module.__name__, name=name))
    return func


def format_outcomes(outcomes: list[Outcome]) -> list[str]:
    """One line per check (verdict, what, why; 0-point checks marked), and the diagnosis under a failure."""
    columns = max((width(o.what) for o in outcomes), default=0)  # a CJK character takes two columns
    lines = []
    for o in outcomes:
        lines.append(say("selfcheck.line", verdict=say("selfcheck.pass" if o.passed else "selfcheck.fail"),
                         what=pad(o.what, columns), why=o.why,
                         advisory=say("selfcheck.advisory") if o.points == 0 else ""))
        if not o.passed and o.hint:
            lines.append(say("selfcheck.hint", hint=o.hint))
    return lines


def header(name: str, outcomes: list[Outcome]) -> str:
    """The first line of a function's checks, the same in ``check(name)`` and ``make check``."""
    return say("selfcheck.header", name=name, passed=sum(o.passed for o in outcomes), total=len(outcomes))


def run(name: str) -> list[Outcome]:
    """The outcomes of the public checks of one function (nothing printed)."""
    if name not in FUNCTIONS:
        raise ValueError(say("selfcheck.unknown", names=", ".join(FUNCTIONS), got=repr(name)))
    func = _function(name)
    outcomes = diagnose_together([running(check, func) for check in public_checks().get(name, [])])
    if any(not o.passed for o in outcomes):  # a failure may come from a function it calls: say so
        failing = {callee: sum(not o.passed for o in run(callee)) for callee in CALLS.get(name, ())}
        note_upstream(outcomes, failing)
    return outcomes


def check(name: str) -> None:
    """Run and print the public checks of the handout function ``name`` (e.g. ``"Rot2Ang"``).

    Parameters
    ----------
    name : str
        One of ``RotFormula, Ang2Rot, Rot2Ang, RotAngConvert, RotAngConvFix,
        JointAngOffset, CoordPelvis, CoordThigh, CoordShank, CoordFoot, CoordG2L, CoordL2G``.
    """
    outcomes = run(name)
    passed = sum(o.passed for o in outcomes)
    print(header(name, outcomes))
    print("\n".join(format_outcomes(outcomes)))
    if passed == len(outcomes):
        print(say("selfcheck.function_passed"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=say("selfcheck.description"))
    parser.add_argument("functions", nargs="*", metavar="FUNCTION", help=say("selfcheck.help_functions",
                                                                            names=", ".join(FUNCTIONS)))
    parser.add_argument("--strict", action="store_true", help=say("selfcheck.help_strict"))
    args = parser.parse_args(argv)
    names = args.functions or list(FUNCTIONS)
    unknown = [n for n in names if n not in FUNCTIONS]
    if unknown:
        parser.error(say("selfcheck.unknown_cli", unknown=", ".join(unknown), names=", ".join(FUNCTIONS)))
    total = passed = 0
    for name in names:
        try:
            outcomes = run(name)
        except Exception as exc:  # noqa: BLE001 - e.g. the module does not import: say so, go on
            print(say("selfcheck.cannot_run", name=name, kind=type(exc).__name__, error=exc) + "\n")
            total += len(public_checks().get(name, []))
            continue
        ok = sum(o.passed for o in outcomes)
        print(header(name, outcomes))
        print("\n".join(format_outcomes(outcomes)))
        print()
        total, passed = total + len(outcomes), passed + ok
    print(say("selfcheck.summary", passed=passed, total=total))
    if passed == total:
        print(say("selfcheck.all_passed"))
    return 1 if args.strict and passed != total else 0


if __name__ == "__main__":
    sys.exit(main())
