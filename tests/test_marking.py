"""The TA's marking page (marking.html): points and a comment per written answer, saved as marks.csv, merged.

A browser test from ``file://`` (as a TA opens it, offline): enter points and a
comment, save (the download is the CSV), load a CSV back, and the saved file merges
into the class's rows through the grader's own reader (``semester.read_marks``).
"""

from __future__ import annotations

import csv
import io
import sys

import pytest

from lib.given import course
from tests.browser import needs_chromium
from tests.hostile import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import grade  # noqa: E402
import grade_reports  # noqa: E402
import semester  # noqa: E402


def _class(tmp_path):
    answers = {
        "b1": "**兩組解**:$t_2$ 與 $180^\\circ - t_2$,$t_1$ 與 $t_3$ 跟著變。",
        "b2": "不知道。<script>document.title='PWNED'</script>",
    }
    named = {s: grade.Report(submission=s, answers=[
        {"id": "ex-04-q1a", "notebook": "04_questions", "cell": 3, "cell_type": "markdown", "source": text,
         "outputs": [], "blank": False}]) for s, text in answers.items()}
    rows = [semester.Row(s, None, "graded", r) for s, r in named.items()]
    rows[1].written["ex-04-q1b"] = (1.0, "from an earlier marks.csv")  # marks merged before are shown
    return named, rows, grade_reports.write_marking(named, rows, tmp_path)


def test_the_page_holds_a_field_per_answer_and_the_earlier_marks(tmp_path):
    named, rows, page = _class(tmp_path)
    text = page.read_text(encoding="utf-8")
    spec = course.current()
    assert text.count('class="points"') == len(spec.written) * len(named)
    assert 'data-student="b2" data-exercise="ex-04-q1b"' in text and 'value="1"' in text
    assert "from an earlier marks.csv" in text and "<script>document.title" not in text  # escaped
    assert "Content-Security-Policy" in text and (tmp_path / "marking.js").is_file()


@needs_chromium
def test_marking_saves_a_csv_that_merges(tmp_path):
    from playwright.sync_api import sync_playwright

    named, rows, page = _class(tmp_path)
    errors, requests = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox"])
        view = browser.new_page(accept_downloads=True)
        view.on("pageerror", lambda e: errors.append(str(e)))
        view.on("request", lambda r: requests.append(r.url))
        view.goto(page.as_uri())
        first = view.locator('article[data-student="b1"][data-exercise="ex-04-q1a"]')
        first.locator("input.points").fill("1.5")
        first.get_by_label("Comment").fill("t1, t3 沒有寫出來, 但方向對")
        second = view.locator('article[data-student="b2"][data-exercise="ex-04-q1a"]')
        second.locator("input.points").fill("9")  # above the exercise's points: refused, outlined
        view.get_by_role("button", name="Save marks.csv").click()
        assert "out of range" in view.get_by_role("status").inner_text()
        assert second.locator("input.points").get_attribute("aria-invalid") == "true"
        second.locator("input.points").fill("0")
        with view.expect_download() as info:
            view.get_by_role("button", name="Save marks.csv").click()
        download = info.value
        assert download.suggested_filename == "marks.csv"
        saved = tmp_path / "marks.csv"
        download.save_as(saved)
        assert "3 answer(s) marked" in view.get_by_role("status").inner_text()  # with the earlier mark
        # load it back into a fresh page: the fields are filled again
        view.goto(page.as_uri())
        view.set_input_files("#load", str(saved))
        view.wait_for_function("document.getElementById('status').textContent.startsWith('Loaded')")
        assert first.locator("input.points").input_value() == "1.5"
        assert first.locator("textarea.comment").input_value() == "t1, t3 沒有寫出來, 但方向對"
        assert view.title() == "HW2 marking"
        browser.close()
    assert not errors, errors
    assert all(u.startswith(("file://", "blob:", "data:")) for u in requests), requests
    table = list(csv.DictReader(io.StringIO(saved.read_text(encoding="utf-8-sig"))))
    assert {(r["student_id"], r["exercise"], r["points"]) for r in table} >= {("b1", "ex-04-q1a", "1.5"),
                                                                            ("b2", "ex-04-q1a", "0")}
    fresh = [semester.Row(s, None, "graded", r) for s, r in named.items()]
    assert semester.read_marks(saved, fresh)["marked"] == 3  # with b2's earlier ex-04-q1b mark
    assert fresh[0].written["ex-04-q1a"] == (1.5, "t1, t3 沒有寫出來, 但方向對")
    assert fresh[0].final == pytest.approx(1.5)
