"""course.toml reaches what students see (the READMEs, the sites, the notebooks, the feedback and the TA pages), and
its deadline takes an IANA time zone with the offset of that date."""

from __future__ import annotations

import sys
from datetime import datetime, timedelta
from pathlib import Path

import pytest

from lib.given import course

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import build_book  # noqa: E402 - tools/ is not a package
import course_docs  # noqa: E402

OTHER = {"name": "Biomechanics of Movement", "name_en": "Biomechanics of Movement", "assignment": "HW3",
         "assignment_en": "HW3: joint angles", "term": "Spring 2027"}


@pytest.fixture
def other_course(tmp_path, monkeypatch) -> course.Course:
    """Another university's course.toml (only [course] and [deadline] edited), made the current one."""
    text = course.COURSE_FILE.read_text(encoding="utf-8")
    for key, value in OTHER.items():
        old = f'{key} = "{getattr(course.current(), key)}"'
        assert old in text, old
        text = text.replace(old, f'{key} = "{value}"')
    text = text.replace("due = 2026-12-31T23:59:00+08:00", 'due = "2027-03-19T23:59 America/Chicago"')
    path = tmp_path / "course.toml"
    path.write_text(text, encoding="utf-8")
    spec = course.load(path)
    monkeypatch.setitem(course._loaded, "course", spec)
    return spec


def test_an_iana_zone_takes_the_offset_of_that_date():
    chicago = [course.due_time(f"2026-{m}-18T23:59 America/Chicago") for m in ("12", "06")]
    assert [d.utcoffset() for d in chicago] == [timedelta(hours=-6), timedelta(hours=-5)]  # CST, then CDT
    assert course.due_time(datetime(2026, 12, 18, 23, 59), "America/Chicago") == chicago[0]
    assert course.due_time(datetime.fromisoformat("2026-12-31T23:59:00+08:00")).utcoffset() == timedelta(hours=8)
    for value, zone, message in [("2026-03-08T02:30 America/Chicago", None, "does not exist in America/Chicago"),
                                 ("2026-11-01T01:30 America/Chicago", None, "happens twice"),
                                 ("2026-12-18T23:59 Mars/Olympus", None, "unknown time zone 'Mars/Olympus'"),
                                 (datetime(2026, 12, 18, 23, 59), None, "has no time zone"),
                                 ("2026-12-18T23:59+01:00", "Europe/Berlin", "give one"),
                                 ("next friday", None, "expected a date and time")]:
        with pytest.raises(ValueError, match=message):
            course.due_time(value, zone)


def test_the_deadline_of_another_course(other_course):
    assert other_course.late.due == datetime.fromisoformat("2027-03-19T23:59:00-05:00")  # CDT since March 14
    on_time = datetime.fromisoformat("2027-03-20T04:59:00+00:00")
    assert other_course.late.late_by(on_time) is None


def test_the_course_names_what_students_see(other_course):
    assert other_course.title() == "Biomechanics of Movement:HW3" and other_course.short == "HW3"
    assert other_course.header() == "Biomechanics of Movement:HW3 · Spring 2027"
    readme = course_docs.render("<!-- course:title -->\n<!-- /course:title -->\n", other_course)
    assert readme.splitlines()[1] == "# Biomechanics of Movement HW3 — the course workbook" and "Spring 2027" in readme
    student = course_docs.render((ROOT / "tools" / "student_template" / "README.md").read_text(encoding="utf-8"),
                                 other_course)
    assert student.splitlines()[1] == "# Biomechanics of Movement:HW3 — 學生版工作簿"
    for edition, suffix in (("workbook", ""), ("student", "(學生版)")):
        site = build_book.edition_of(edition, other_course)
        assert site["title"] == f"Biomechanics of Movement:HW3{suffix}" and site["subtitle"].startswith("Spring 2027")


def test_the_feedback_and_the_ta_pages_name_the_assignment(other_course, tmp_path):
    import grade_reports

    class Report:  # what feedback() reads of a graded submission
        error, score, total, exercises, checks, notes, notebooks, answers, flags = (None, 1, 2, {}, [], [], {},
                                                                                     [], [])

    text = grade_reports.feedback(Report(), "b01234567")
    assert text.startswith("# HW3評分回饋:b01234567") and "Spring 2027" in text and "作業二" not in text
    page = grade_reports.page(f"{other_course.short} answers", [f"<h1>{other_course.assignment}</h1>"])
    assert "<title>HW3 answers</title>" in page


def test_the_readme_says_the_course():
    """The workbook's README heads with the course's own title (make readme writes it; no build rewrites it)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    spec = course.current()
    assert f"**{spec.name}:{spec.assignment}**" in text and spec.term in text
