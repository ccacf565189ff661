"""The READMEs' course facts are generated from course.toml (tools/course_docs.py) and in sync."""

from __future__ import annotations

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
