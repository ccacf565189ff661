"""Text a submission controls, made safe to print, store and show: :func:`clean`.

Error messages, file names, printed output and ✏️ answers all come from the
student's code or zip.  Before the grader prints one on a terminal or writes it
into a report, a CSV row or the feedback, :func:`clean` escapes every control
character (so a newline in an error message cannot start a line such as
``score: 24/24``, and an ANSI escape cannot recolour or rewrite the terminal)
and caps its length.  HTML is escaped separately where HTML is written
(``answers.html``).
"""

from __future__ import annotations

import re
import unicodedata

LIMIT = 300  # characters of one message

# C0 and C1 controls, DEL, Unicode's line/paragraph separators and bidirectional overrides, and lone surrogates
# (a file name's bytes that are not UTF-8, as Python reads them: they cannot be printed nor stored as UTF-8)
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069\u200e\u200f\ud800-\udfff]")


def _escape(match: re.Match) -> str:
    char = match.group()
    return {"\n": "\\n", "\t": "\\t", "\r": "\\r"}.get(char, f"\\x{ord(char):02x}" if ord(char) < 256
                                                     else f"\\u{ord(char):04x}")


def clean(text: str, limit: int = LIMIT, lines: bool = False) -> str:
    """``text`` with control characters escaped (``\\n``, ``\\x1b``, ...) and at most ``limit`` characters.

    ``lines=True`` keeps newlines and tabs (a ✏️ answer's source, shown in its own
    box) and escapes every other control character.
    """
    text = unicodedata.normalize("NFC", str(text))
    if lines:
        text = re.sub(r"\r\n?", "\n", text)
        text = _CONTROL.sub(lambda m: m.group() if m.group() in "\n\t" else _escape(m), text)
    else:
        text = _CONTROL.sub(_escape, text)
    return text if len(text) <= limit else text[:limit - 1] + "…"


#: First characters that make a spreadsheet read a cell as a formula (OWASP's CSV-injection list).
FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "\uff1d", "\uff0b", "\uff0d", "\uff20")


def cell(value):
    """A CSV cell that no spreadsheet runs: text starting with ``= + - @``, a tab or a carriage return
    (or their full-width forms) gets a leading ``'``; numbers stay numbers."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return value
    text = "" if value is None else str(value)
    return "'" + text if text.startswith(FORMULA_START) else text


class SafeWriter:
    """A ``csv.writer`` whose every row goes through :func:`cell` (the grader's CSV files all use it)."""

    def __init__(self, fh):
        import csv

        self._writer = csv.writer(fh)

    def writerow(self, row) -> None:
        self._writer.writerow([cell(v) for v in row])
