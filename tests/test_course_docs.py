"""The READMEs' course facts are generated from course.toml (tools/course_docs.py) and in sync."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from lib.given import course

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import course_docs  # noqa: E402


def test_the_readme_tables_are_in_sync_with_course_toml():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "<!-- course:points -->" in text
    assert course_docs.render(text) == text, "README.md is out of date with course.toml: run `make readme`"


def test_the_student_readme_says_the_course_s_total(tmp_path):
    template = (ROOT / "tools" / "student_template" / "README.md").read_text(encoding="utf-8")
    spec = course.current()
    filled = course_docs.render(template)
    assert f"函式部分都是 {course.number(spec.graded_total)} 分" in filled
    assert "24 分" not in template  # the total is never typed by hand
    edited = tmp_path / "course.toml"
    edited.write_text(course.COURSE_FILE.read_text(encoding="utf-8").replace("RotFormula = 4", "RotFormula = 6"),
                      encoding="utf-8")
    other = course.load(edited)
    assert f"函式部分都是 {course.number(spec.graded_total + 2)} 分" in course_docs.render(template, other)
    assert "習題一 6 分" in course_docs.render(template, other)


def test_an_unknown_block_is_an_error():
    with pytest.raises(ValueError, match="unknown generated block course:nope"):
        course_docs.render("<!-- course:nope -->\n<!-- /course:nope -->")


def _listed_tags(text: str) -> set:
    """The tags a rendered ``tags-zh`` block lists: the first code span ``[...]`` of each row."""
    return {m.group(1) for m in re.finditer(r"^\| `\[([^\]]+)\]`", text, flags=re.M)}


def test_the_student_readme_lists_every_tag_the_catalogue_can_emit():
    """Every diagnosis the self-check or the grader can print is in the student README's table: each tag of the
    catalogue (observations and the error model's mistakes, the stored public data's too), each function's own
    sentence, and every combination the model makes (``a+b``, a callee's ``Ang2Rot:radians``, ``pair:...``)."""
    import error_model

    from lib.given import catalogue

    template = (ROOT / "tools" / "student_template" / "README.md").read_text(encoding="utf-8")
    assert "<!-- course:tags-zh -->" in template
    block = course_docs.BLOCK.search(course_docs.render(template[template.index("<!-- course:tags-zh -->"):]))
    listed = _listed_tags(block.group("body"))
    simple = {t for t in listed if not re.search(r"[+:]", t)}
    assert simple == set(catalogue.TAGS), sorted(simple ^ set(catalogue.TAGS))
    for (function, tag), own in catalogue.SENTENCES.items():
        assert f"| `[{tag}]`,在 `{function}` | {own} |" in block.group("body"), (function, tag)
    callee_rows = {t.split(":")[0] for t in listed if t.endswith(":…")}
    assert callee_rows == {c for callees in course.CALLS.values() for c in callees}

    emitted = {(f, error_model.tag_of(flags)) for f in error_model.MODEL for flags in error_model.mistakes(f)}
    stem = catalogue.PUBLIC.with_suffix(".json")
    stored = json.loads(stem.read_text(encoding="utf-8"))["mistakes"]
    emitted |= {(None, tag) for entry in stored for tag in entry.split("+") if tag}  # a stored tag, by its parts
    emitted |= {(None, tag) for tag in catalogue.OBSERVED}
    emitted |= {(c.function, call.error_tag) for c in catalogue.load_checks() for call in c.calls if call.error_tag}
    assert len(emitted) > 500, len(emitted)  # the model's pairs and callees are there
    for function, tag in emitted:
        assert catalogue.known_tag(tag), tag
        if "+" in tag:
            assert "甲+乙" in listed
        for part in tag.split("+"):
            head, _, rest = part.partition(":")
            if head in course.FUNCTIONS:
                assert head in callee_rows and (function is None or head in course.CALLS[function]), (function, tag)
                part = rest
            if part.startswith("pair:"):
                _, joint, pair = part.split(":")
                row = next(line for line in block.group("body").splitlines() if line.startswith("| `[pair:"))
                assert all(f"`{name}`" in row for name in (joint, *pair.split("-"))), part
            else:
                assert part in simple, (function, tag)
