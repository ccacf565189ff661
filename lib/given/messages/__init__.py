"""What the student's tools print, in the edition's language: one message catalogue per language.

The catalogues are data, one TOML file per language next to this module (``zh-TW.toml``, ``en.toml``), and
every message has an ASCII id made of the table and the key (``[selfcheck] summary`` is ``selfcheck.summary``).
A message is a :meth:`str.format` template: ``say("selfcheck.summary", passed=3, total=4)``.  Every id is in
every catalogue with the same ``{fields}`` (``tests/test_messages.py``).

The language is the course's, ``language`` in ``course.toml`` (:func:`lib.given.course.current`), unless the
environment variable :data:`ENV` names another (``HMA_LANGUAGE=en make check``); a name starting with ``en``
selects English, any other zh-TW.

Who uses it: the self-check's lines (:mod:`lib.given.selfcheck`) and the judges' observations
(:mod:`lib.given.catalogue`: "max difference …", "first at frame …"), each check's description (``check.<id>``,
:attr:`lib.given.course.CheckSpec.what`), ``make submit`` (:mod:`lib.given.submission`), the notebook pairs
(:mod:`lib.given.pairs`), and the student edition's ``Makefile`` and ``env.mk``, whose ``{{ id }}`` markers
``make student`` fills in (:func:`render`).  The diagnoses' sentences stay in :mod:`lib.given.catalogue`.
"""

from __future__ import annotations

import functools
import os
import re
import string
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The catalogues, in the order a missing translation is looked for (none is missing: a test says so).
LANGUAGES = ("zh-TW", "en")
DEFAULT = "zh-TW"
#: The environment variable that overrides ``course.toml``'s ``language`` (tests, a student who wants English).
ENV = "HMA_LANGUAGE"
MARKER = re.compile(r"\{\{\s*([a-z0-9_.-]+)\s*\}\}")


def normalise(name: str | None) -> str:
    """``"en"``, ``"en-GB"``, ``"English"`` -> ``"en"``; anything else (``"zh-TW"``, ``""``) -> ``"zh-TW"``."""
    return "en" if (name or "").strip().lower().startswith("en") else DEFAULT


def language() -> str:
    """The language of what is printed now: :data:`ENV` if set, else ``course.toml``'s (zh-TW without one)."""
    if os.environ.get(ENV, "").strip():
        return normalise(os.environ[ENV])
    from lib.given import course  # course.py's checks read this module: imported when first needed

    try:
        return normalise(course.current().language)
    except ValueError:  # no course.toml (a bare copy of lib/): the default edition
        return DEFAULT


def _flatten(table: dict, prefix: str = "") -> dict[str, str]:
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[prefix + key] = value
    return out


@functools.lru_cache(maxsize=None)
def catalogue(lang: str) -> dict[str, str]:
    """Message id -> template of one language (read once per process)."""
    path = HERE / f"{normalise(lang)}.toml"
    with path.open("rb") as f:
        return _flatten(tomllib.load(f))


def t(key: str, lang: str | None = None, default: str | None = None) -> str:
    """The template of ``key`` in ``lang`` (default: :func:`language`); ``default`` for an unknown id, else
    KeyError naming it."""
    found = catalogue(lang or language()).get(key)
    if found is None:
        if default is not None:
            return default
        raise KeyError(f"message {key!r}: not in the {lang or language()} catalogue ({HERE})")
    return found


def say(key: str, lang: str | None = None, **fields) -> str:
    """The message ``key`` with its ``{fields}`` filled in, in ``lang`` (default: :func:`language`)."""
    return t(key, lang).format(**fields)


def fields(template: str) -> set[str]:
    """The names of a template's fields (``"{n} of {total:g}"`` -> ``{"n", "total"}``)."""
    return {name.split(".")[0].split("[")[0] for _, name, _, _ in string.Formatter().parse(template) if name}


def pattern(key: str, lang: str | None = None, whole: bool = True) -> re.Pattern:
    """A regular expression matching a whole line :func:`say` writes of ``key`` (``whole=False``: a part of a
    line), a named group per field (to read a number back from a line another process printed, in whichever
    language)."""
    out, seen = [], set()
    for text, name, _, _ in string.Formatter().parse(t(key, lang)):
        out.append(re.escape(text))
        if name:
            out.append(f"(?P={name})" if name in seen else f"(?P<{name}>.+?)")
            seen.add(name)
    body = "".join(out)
    return re.compile(f"^{body}$" if whole else body, flags=re.M)


def read(key: str, text: str) -> dict | None:
    """The fields of the last line of ``text`` that :func:`say` wrote of ``key``, in any language (None: none)."""
    for lang in (language(), *LANGUAGES):
        found = list(pattern(key, lang).finditer(text))
        if found:
            return found[-1].groupdict()
    return None


def label(text: str, lang: str | None = None) -> str:
    """A check case's label as stored in the check data (English: ``synthetic subject, side R, hip``) in ``lang``:
    each phrase of the ``label`` table, longest first, replaced by its translation (``合成受試者, 右側 (R), 髖``);
    axis strings (``'zxy'``), shapes and numbers stay as they are."""
    lang = normalise(lang or language())
    english, local = catalogue("en"), catalogue(lang)
    phrases = sorted((k for k in english if k.startswith("label.")), key=lambda k: -len(english[k]))
    if lang == "en" or not text:
        return text
    found = re.compile("|".join(rf"(?<![\w']){re.escape(english[k])}(?![\w'])" for k in phrases))
    by_phrase = {english[k]: local[k] for k in phrases}
    return found.sub(lambda m: by_phrase[m.group(0)], text)


def render(text: str, lang: str | None = None) -> str:
    """``text`` with each ``{{ id }}`` marker replaced by that message (a file ``make student`` writes)."""
    return MARKER.sub(lambda m: t(m.group(1), lang), text)


def width(text: str) -> int:
    """Columns ``text`` takes in a terminal: a CJK character takes two."""
    import unicodedata

    return sum(2 if unicodedata.east_asian_width(ch) in "WF" else 1 for ch in text)


def pad(text: str, columns: int) -> str:
    """``text`` followed by spaces up to ``columns`` terminal columns (:func:`width`)."""
    return text + " " * max(0, columns - width(text))
