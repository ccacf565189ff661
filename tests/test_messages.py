"""The message catalogues (lib/given/messages): one per language, every id in each, and each edition prints its own.

What "no English line beyond glossed terms" means here (:func:`english_words`): after taking out what is glossed
or is code, a line of the zh-TW edition holds no Latin word.  Taken out, in this order:

* a parenthesised span, ASCII ``(...)`` or full-width ``（...）``: a gloss such as ``(public checks)``;
* a quoted or back-quoted span (``'zxy'``, ```raise NotImplementedError```, ``「...」``): code, a case's name;
* a run of Latin letters that is an identifier, a file name or a number: it holds a digit or one of
  ``_ . / = @ < > [ ] $ + - : * # ~`` (``Rg2x``, ``04_questions``, ``build/hw2-b1.zip``, ``degrees=False``,
  ``[transposed]``, ``1.9e+00``), or mixed case inside a word (``RotFormula``, ``NaN``, ``KiB``), or is all capitals
  (``LLFC``), or is an axis string (``zxy``), or is a name the student types or reads in the code: a handout
  function, a parameter of one (``within``, ``Rd``), a command (``make lab``) or a term of :data:`CODE_WORDS`.

Whatever Latin word is left makes the line English.
"""

from __future__ import annotations

import ast
import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lib.given import course, messages, selfcheck

ROOT = Path(__file__).resolve().parents[1]

#: Words of code the student reads as they are (Python, numpy/sympy, the tools), kept in any language.
CODE_WORDS = {"make", "lab", "check", "submit", "test", "kernel", "zip", "sympy", "numpy", "dict", "tuple", "Matrix",
              "docstring", "cos", "sin", "atan2", "arctan", "mm", "token", "root", "pytest", "jupytext", "venv",
              "ipynb", "py", "percent", "raise", "solution", "method", "degrees"}


def _identifiers() -> set[str]:
    """The handout functions and their parameters (``within``, ``Rs``, ``Rd``, ``sequence`` ...)."""
    import importlib

    names = set(course.FUNCTIONS)
    for name, module in course.FUNCTIONS.items():
        names |= set(inspect.signature(getattr(importlib.import_module(module), name)).parameters)
    return names


IDENTIFIERS = _identifiers() | CODE_WORDS
GLOSS = re.compile(r"\([^()]*\)|\uff08[^\uff08\uff09]*\uff09")  # ASCII (...) or full-width (...)
CODE = re.compile(r"`[^`]*`|'[^']*'|\"[^\"]*\"|「[^」]*」")
LATIN_RUN = re.compile(r"[A-Za-z0-9_./=@<>\[\]$+\-:*#~]*[A-Za-z][A-Za-z0-9_./=@<>\[\]$+\-:*#~]*")


def english_words(line: str) -> list[str]:
    """The Latin words of ``line`` that are neither glossed nor code (see the module docstring)."""
    text = line
    while GLOSS.search(text):  # nested glosses too
        text = GLOSS.sub(" ", text)
    text = CODE.sub(" ", text)
    words = []
    for run in LATIN_RUN.findall(text):
        word = run.strip(":")
        if (re.search(r"[0-9_./=@<>\[\]$+\-:*#~]", word) or re.search(r"[a-z][A-Z]", word) or word.isupper()
                or set(word) <= set("xyzXYZ") or word in IDENTIFIERS or len(word) < 2):
            continue
        words.append(word)
    return words


def english_lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if english_words(line)]


# --------------------------------------------------------------------------- the catalogues


def test_every_id_is_in_every_language_with_the_same_fields():
    catalogues = {lang: messages.catalogue(lang) for lang in messages.LANGUAGES}
    ids = set().union(*catalogues.values())
    for lang, found in catalogues.items():
        assert not ids - set(found), (lang, sorted(ids - set(found)))
    english = catalogues["en"]
    for key, template in english.items():
        assert key.isascii() and re.fullmatch(r"[a-z0-9_.-]+", key), key
        for lang, found in catalogues.items():
            assert isinstance(found[key], str) and found[key].strip(), (lang, key)
            assert messages.fields(found[key]) == messages.fields(template), (lang, key, found[key], template)


def test_every_check_says_what_it_checks_in_every_language():
    for lang in messages.LANGUAGES:
        assert {f"check.{c.id}" for c in course.CHECKS} == {k for k in messages.catalogue(lang) if k.startswith("check.")}


def test_every_message_the_code_asks_for_exists():
    """Each literal id passed to say()/t() in lib/ and tools/ is in the catalogue (an unknown one is a KeyError
    only when that line runs)."""
    known = set(messages.catalogue("en"))
    asked = set()
    for path in [*(ROOT / "lib").rglob("*.py"), *(ROOT / "tools").rglob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) in ("say", "t")
                    and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
                asked.add((path.relative_to(ROOT).as_posix(), node.args[0].value))
    assert len(asked) > 60
    assert not [(p, k) for p, k in asked if k not in known]


def test_makefile_lines_are_safe_to_echo():
    """The make.* messages go into ``@echo "..."`` lines (and one ``$(if ...,echo ...)``): no quote, no $, no
    backquote; no comma where make would split the arguments of $(if)."""
    templates = [(ROOT / "tools" / "student_template" / name).read_text(encoding="utf-8") for name in ("Makefile", "env.mk")]
    used = {m.group(1) for text in templates for m in messages.MARKER.finditer(text)}
    assert used and all(k.startswith("make.") for k in used)
    for lang in messages.LANGUAGES:
        for key in used:
            text = messages.t(key, lang)
            assert not set(text) & set('"$`\\'), (lang, key)
        assert "," not in messages.t("make.root", lang)
        rendered = [messages.render(text, lang) for text in templates]
        assert not any("{{" in text for text in rendered)


def test_a_line_is_read_back_in_either_language():
    for lang in messages.LANGUAGES:
        line = messages.say("selfcheck.summary", lang, passed=3, total=40)
        assert messages.read("selfcheck.summary", f"noise\n{line}\n") == {"passed": "3", "total": "40"}
    assert messages.read("selfcheck.summary", "nothing of the kind") is None


def test_case_labels_are_translated_word_by_word():
    label = "synthetic subject, side R, thigh NaN in frame 2, hip"
    assert messages.label(label, "en") == label
    zh = messages.label(label, "zh-TW")
    assert not english_words(zh), zh
    assert messages.label("'xyz', frame 2 NaN", "zh-TW").startswith("'xyz'")  # the axis string untouched


def test_the_glossed_rule_itself():
    assert not english_words("Ang2Rot:公開檢查通過 0/4")
    assert not english_words("  失敗  12 種順序  'xyz':最大差異 1.9e+00 > 1e-06(矩陣元素);拋出了 NotImplementedError")
    assert not english_words("所有公開檢查 (public checks) 都通過了")
    assert english_words("public checks: 3/4") == ["public", "checks"]
    assert english_words("  FAIL  12 sequences") == ["FAIL", "sequences"][1:]  # FAIL is all capitals: an identifier


# --------------------------------------------------------------------------- the zh-TW workbook's own output


@pytest.fixture
def zh(monkeypatch):
    monkeypatch.setenv(messages.ENV, "zh-TW")
    monkeypatch.setattr(selfcheck, "_checks_by_function", None)  # loaded (in its language) afresh


@pytest.fixture
def en(monkeypatch):
    monkeypatch.setenv(messages.ENV, "en")
    monkeypatch.setattr(selfcheck, "_checks_by_function", None)  # loaded (in its language) afresh


def _failing_joint_offset(monkeypatch):
    import lib.rotations as rotations

    monkeypatch.setattr(rotations, "JointAngOffset", lambda Rs, Rd, method=1: Rd @ Rs.T if method == 1 else Rs.T @ Rd)


def test_zh_check_lines_have_no_english_word(zh, monkeypatch, capsys):
    """Passing and failing lines, a function that raises, one whose result is unusable: glossed terms only."""
    import lib.rotations as rotations

    assert selfcheck.main(["RotFormula", "Rot2Ang", "CoordThigh", "largest_difference", "static_joint_rotations"]) == 0
    _failing_joint_offset(monkeypatch)
    selfcheck.check("JointAngOffset")
    monkeypatch.setattr(rotations, "Ang2Rot", lambda theta, seq, **kwargs: 1 / 0)
    selfcheck.check("Ang2Rot")
    monkeypatch.setattr(rotations, "Rot2Ang", lambda R, seq, **kwargs: "angles")
    selfcheck.check("Rot2Ang")
    out = capsys.readouterr().out
    assert messages.t("selfcheck.fail", "zh-TW") in out and messages.t("selfcheck.pass", "zh-TW") in out
    assert not english_lines(out), english_lines(out)


def test_en_switch_prints_english(en, monkeypatch, capsys):
    """HMA_LANGUAGE=en: the English catalogue (the diagnoses' sentences, lib/given/catalogue.py, stay zh-TW until
    they have their catalogue: the lines under a failure)."""
    _failing_joint_offset(monkeypatch)
    selfcheck.check("JointAngOffset")
    assert selfcheck.main(["RotFormula"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "JointAngOffset: 0/3 public checks pass"  # the gaps check compares the values too
    assert any(line.startswith("  FAIL  Rc1 = Rs.T @ Rd (default)") for line in lines)
    assert "public checks: 4/4" in lines
    cjk = re.compile(r"[\u3000-\u9fff\uff00-\uffef]")
    assert not [line for line in lines if cjk.search(line) and not line.lstrip().startswith("→")]


def test_en_switch_reaches_another_process():
    run = subprocess.run([sys.executable, "-m", "lib.given.selfcheck", "RotFormula"], cwd=ROOT, capture_output=True,
                         text=True, timeout=300, env={**os.environ, messages.ENV: "en"})
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[0] == "RotFormula: 4/4 public checks pass"
    assert not re.search(r"[\u3000-\u9fff]", run.stdout), run.stdout


# --------------------------------------------------------------------------- the zh-TW student edition


def _edition_env(edition: Path) -> dict:
    return {k: v for k, v in {**os.environ, "PYTHONPATH": str(edition)}.items() if k != messages.ENV}


def test_edition_make_help_is_zh(student_edition):
    run = subprocess.run(["make", "-s", "help"], cwd=student_edition, capture_output=True, text=True, timeout=60,
                         env=_edition_env(student_edition))
    assert run.returncode == 0, run.stderr
    assert len(run.stdout.splitlines()) == 4 and "make submit" in run.stdout
    assert not english_lines(run.stdout), run.stdout
    for name in ("Makefile", "env.mk"):
        assert "{{" not in (student_edition / name).read_text(encoding="utf-8")


def test_edition_check_and_submit_output_is_zh(student_edition):
    """make check on the stub edition (every function raises NotImplementedError) and make submit of it."""
    env = _edition_env(student_edition)
    check = subprocess.run([sys.executable, "-m", "lib.given.selfcheck"], cwd=student_edition, capture_output=True,
                           text=True, timeout=300, env=env)
    assert check.returncode == 0 and "[not-implemented]" in check.stdout, check.stderr
    assert not english_lines(check.stdout), english_lines(check.stdout)
    submit = subprocess.run([sys.executable, "-m", "lib.given.submission", "--id", "b12345678"], cwd=student_edition,
                            capture_output=True, text=True, timeout=900, env=env)
    assert submit.returncode == 0, submit.stderr
    assert (student_edition / "build" / "hw2-b12345678.zip").is_file()
    assert len(submit.stdout.splitlines()) > 8
    assert not english_lines(submit.stdout), english_lines(submit.stdout)
    bad = subprocess.run([sys.executable, "-m", "lib.given.submission", "--id", "../b1"], cwd=student_edition,
                         capture_output=True, text=True, timeout=60, env=env)
    assert bad.returncode == 2 and not english_lines(bad.stderr), bad.stderr
