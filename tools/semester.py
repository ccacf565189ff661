"""A class's grades: each roster student's one graded submission, lateness, the TA's marks, the gradebooks.

``make grade-all DIR=... [ROSTER=...] [MARKS=...] [EXTENSIONS=...]`` grades every
submission it finds (:mod:`lms`), then here:

* each submission is matched to its roster student: by the LMS id in its name,
  else by the manifest's student id, else by the name in the LMS's file name (flagged);
  the manifest's id is then checked against that student (a mismatch is flagged,
  an LMS's renaming of the file is not);
* a student with several submissions gets one grade: the latest (LMS order, then
  the manifest's time) is graded, the others are listed in the student's report;
* every roster student gets exactly one row (graded, or "no submission"), and a
  submission that matches no roster student gets its own row ("not on the roster");
* lateness (``course.toml`` ``[deadline]``): the manifest's time against the
  deadline plus the grace and the student's extension; an LMS's LATE marker makes
  a submission late even when the manifest's time says otherwise (at least one
  started day, flagged); the penalty multiplies the whole total;
* the TA's marks of the ✏️ written exercises (``MARKS=marks.csv``:
  ``student_id,exercise,points,comment``, from the marking page or by hand) add
  to the total and reach the feedback; grading again keeps them (they live in the
  TA's file, never in ``build/``);
* ``summary.csv``, ``canvas.csv`` (Canvas's gradebook import: ``Student, ID, SIS
  User ID, SIS Login ID, Section`` and one assignment column) and ``moodle.csv``
  (Moodle's grading worksheet when the roster is one, else a grade import with
  ``ID number`` and ``Email address`` to map) are written.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from pathlib import Path

from lib.given import course as lib_course
from lms import Entry, Roster, Student, match
from submissions import name_of
from untrusted import SafeWriter

MARKS_HEADER = ["student_id", "exercise", "points", "comment"]


@dataclass
class Row:
    """One line of the gradebook: a roster student (or a submission no roster student matches)."""

    key: str  # the report's and the feedback's file name: the roster's id, else the submission's name
    student: Student | None
    status: str  # 'graded', 'no submission', 'not on the roster', 'refused'
    report: object = None
    entry: Entry | None = None
    matched_by: str = ""
    others: list = field(default_factory=list)  # the student's other submissions, not graded
    late: timedelta | None = None
    late_note: str = ""
    factor: float = 1.0
    written: dict = field(default_factory=dict)  # exercise -> (points, comment)

    @property
    def written_points(self) -> float:
        return lib_course.tidy(sum(p for p, _ in self.written.values()))

    @property
    def raw(self) -> float:
        return lib_course.tidy((self.report.score if self.report else 0) + self.written_points)

    @property
    def final(self) -> float:
        return lib_course.tidy(self.raw * self.factor)


def _when(text) -> datetime | None:
    try:
        when = datetime.fromisoformat(str(text))
    except (TypeError, ValueError):
        return None
    return when if when.tzinfo else None


def late_text(late: timedelta | None) -> str:
    """``on time`` or ``late 1 d 2 h 5 min``."""
    if late is None:
        return "on time"
    minutes = int(late.total_seconds() // 60)
    d, rem = divmod(minutes, 24 * 60)
    h, m = divmod(rem, 60)
    return "late " + " ".join(p for p in (f"{d} d" if d else "", f"{h} h" if h else "", f"{m} min") if p)


def assemble(graded: list, roster: Roster | None, spec=None) -> list[Row]:
    """The gradebook's rows from ``(entry, report)`` pairs (every submission found, graded) and the roster."""
    spec = spec or lib_course.current()
    groups: dict[str, list] = {}
    students: dict[str, Student] = {}
    how: dict[int, str] = {}
    loose = []
    for entry, report in graded:
        student, found = match(entry, roster, report.manifest_id) if roster else (None, "")
        if student is None:
            loose.append((entry, report))
            continue
        groups.setdefault(student.student_id, []).append((entry, report))
        students[student.student_id] = student
        how[id(report)] = found

    rows = []
    for sid, pairs in groups.items():
        entry, report, others = _latest(pairs)
        row = Row(sid, students[sid], "refused" if report.error else "graded", report, entry, how[id(report)],
                  others=others)
        manifest = (report.manifest_id or "").strip().lower()
        if report.manifest_id is not None and manifest not in row.student.ids():
            report.flags.append(f"the manifest's student id is {report.manifest_id!r}, the roster's student is "
                                f"{row.student.student_id} ({row.student.name})")
        if row.matched_by == "name":
            report.flags.append(f"matched to the roster by the name in {entry.label!r} only")
        rows.append(row)
    by_id = {r.key: r for r in rows}
    ordered = []
    for student in (roster.students if roster else []):
        ordered.append(by_id.get(student.student_id) or Row(student.student_id, student, "no submission"))
    used = {r.key for r in ordered}
    same: dict[tuple, list] = {}  # without a roster, one LMS id (or one student's folder) is one student
    for pair in loose:
        entry = pair[0]
        ident = (entry.lms, entry.lms_id or entry.person) if (entry.lms_id or entry.person) else (id(pair),)
        same.setdefault(ident, []).append(pair)
    for entry, report, others in (_latest(pairs) for pairs in same.values()):
        key, k = _name(entry), 2
        base = key
        while key in used:
            key, k = f"{base}-{k}", k + 1
        used.add(key)
        status = "refused" if report.error else ("not on the roster" if roster else "graded")
        row = Row(key, None, status, report, entry, others=others)
        if roster:
            report.flags.append(f"matches no roster student (LMS id {entry.lms_id or 'none'}, manifest id "
                                f"{report.manifest_id!r})")
        ordered.append(row)
    for row in ordered:
        _lateness(row, spec)
    return ordered


def _latest(pairs: list) -> tuple:
    """One student's ``(entry, report)`` pairs: the latest (LMS order, then the manifest's time, then the name)
    and the labels of the others; the latest's report says what was set aside."""
    def when(pair):
        entry, report = pair
        t = _when(report.created)
        return (entry.order, t.timestamp() if t else float("-inf"), entry.label)

    ordered = sorted(pairs, key=when)
    entry, report = ordered[-1]
    others = [e.label for e, _ in ordered[:-1]]
    if others:
        report.flags.append(f"{len(ordered)} submissions: graded the latest ({entry.label}); not graded: "
                            + ", ".join(others))
    return entry, report, others


def _name(entry: Entry) -> str:
    """A submission's row name without a roster: the id in ``hw2-<id>.zip``, else the file's own name (a student's
    folder of several zips: the folder's name)."""
    if entry.lms == "plain":
        return entry.person or name_of(entry.path)
    return name_of(Path(entry.file)) if entry.file else name_of(entry.path)


def _lateness(row: Row, spec) -> None:
    if row.report is None:
        return
    policy = spec.late
    extension = row.student.extension_hours if row.student else 0.0
    when = _when(row.report.created)
    late = policy.late_by(when, extension) if when else None
    if row.entry is not None and row.entry.late and late is None and policy.due is not None:
        late = timedelta(seconds=1)  # the LMS says late; by how much it does not say
        row.late_note = ("the LMS marked it late, the manifest's time says on time: counted one started day late"
                         if when else "the LMS marked it late (no manifest time): counted one started day late")
        row.report.flags.append(row.late_note)
    elif when is None and policy.due is not None:
        row.late_note = "no submission time (no manifest): counted as on time"
    row.late = late
    row.factor = policy.factor(late)


# --------------------------------------------------------------------------- the TA's marks


def read_marks(path: Path, rows: list[Row], spec=None) -> dict:
    """The marks CSV (``student_id,exercise,points,comment``) into each row's ``written``; returns counts.

    A row naming a student or an exercise that does not exist, or points outside
    ``0 … [written]``'s, is a ValueError naming the line; an empty ``points`` cell
    is not marked yet (its comment is kept).
    """
    spec = spec or lib_course.current()
    by_key = {r.key: r for r in rows}
    marked = 0
    with path.open(encoding="utf-8-sig", newline="") as fh:
        reader = csv.DictReader(fh)
        missing = set(MARKS_HEADER[:3]) - set(reader.fieldnames or [])
        if missing:
            raise ValueError(f"{path}: expected the columns {', '.join(MARKS_HEADER)}, missing {', '.join(missing)}")
        for k, line in enumerate(reader, start=2):
            key, ex = (line.get("student_id") or "").strip(), (line.get("exercise") or "").strip()
            if key not in by_key:
                raise ValueError(f"{path}, line {k}: student {key!r} is in no row of this class")
            if ex not in spec.written:
                raise ValueError(f"{path}, line {k}: exercise {ex!r} has no points in course.toml [written] "
                                 f"(expected one of {', '.join(spec.written)})")
            text = (line.get("points") or "").strip()
            if not text:
                continue
            try:
                points = float(text)
            except ValueError:
                raise ValueError(f"{path}, line {k}: points {text!r} is not a number") from None
            if not 0 <= points <= spec.written[ex]:
                raise ValueError(f"{path}, line {k}: {points:g} points for {ex}, expected 0 to {spec.written[ex]:g}")
            by_key[key].written[ex] = (points, (line.get("comment") or "").strip())
            marked += 1
    return {"marked": marked}


# --------------------------------------------------------------------------- what comes out


def feedback_lines(row: Row, spec=None) -> list[str]:
    """The feedback's lines on the written marks, the lateness and the final grade (zh-TW)."""
    spec = spec or lib_course.current()
    graded, written = lib_course.tidy(spec.graded_total), lib_course.tidy(spec.written_total)
    lines = ["## 總成績", "", "| 項目 | 得分 |", "|---|---:|",
             f"| 函式(自動評分) | {row.report.score}/{graded} |",
             f"| ✏️ 問答(助教評分) | {row.written_points}/{written}{'' if row.written else '(尚未評分)'} |"]
    if spec.late.due is not None:
        penalty = lib_course.tidy((1 - row.factor) * 100)
        when = row.report.created or "不明"
        lines.append(f"| 繳交時間 | {when}({'準時' if row.late is None else late_text(row.late).replace('late', '遲交')}"
                     f"{f',扣 {penalty}%' if penalty else ''}) |")
    lines += [f"| **最後得分** | **{row.final}/{lib_course.tidy(graded + written)}** |", ""]
    if row.written:
        lines += ["### ✏️ 問答的評分與評語", ""]
        for ex, (points, comment) in row.written.items():
            lines.append(f"- {ex}:{lib_course.tidy(points)}/{lib_course.tidy(spec.written[ex])}"
                         + (f" — {comment}" if comment else ""))
        lines.append("")
    if row.late_note:
        lines += [f"注意:{row.late_note}", ""]
    return lines


def write_summary(rows: list[Row], out: Path, spec=None) -> Path:
    """``summary.csv``: one row per roster student and per submission no roster student matches."""
    spec = spec or lib_course.current()
    check_ids = [c.id for c in spec.checks if spec.points_of(c.id) > 0]
    exercises = list(lib_course.EXERCISES)
    written = list(spec.written)
    path = out / "summary.csv"
    out.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = SafeWriter(fh)
        writer.writerow(["submission", "student_id", "name", "lms_id", "status", "file", "score", "total",
                         "written", "submitted", "late", "penalty %", "final", "max", *exercises, *check_ids,
                         *written, "notebooks ran", "other submissions", "flags", "failed checks"])
        maximum = lib_course.tidy(spec.graded_total + spec.written_total)
        for row in rows:
            r, s = row.report, row.student
            earned = {c.id: c.earned for c in r.checks} if r else {}
            ran = sum(bool(x.get("ran")) for x in r.notebooks.values()) if r else 0
            writer.writerow([
                row.key, s.student_id if s else "", s.name if s else "", (s.lms_id if s else None) or "", row.status,
                (row.entry.label if row.entry else r.submission) if r else "", r.score if r else "", r.total if r else "", row.written_points if r else "",
                (r.created or "") if r else "", late_text(row.late) if r else "",
                lib_course.tidy((1 - row.factor) * 100) if r else "", row.final if r else "", maximum,
                *((f"{r.exercises[e][0]}/{r.exercises[e][1]}" if r and e in r.exercises else "") for e in exercises),
                *(earned.get(c, "") for c in check_ids),
                *((lib_course.tidy(row.written[w][0]) if w in row.written else "") for w in written),
                (f"{ran}/{len(r.notebooks)}" if r and r.notebooks else ""), "; ".join(row.others),
                "; ".join(r.flags) if r else "",
                "; ".join(f"{c.function}: {c.case}" for c in r.checks if not c.passed) if r else ""])
    return path


def _assignment_column(roster: Roster | None, spec) -> str:
    """The Canvas gradebook column of this assignment: the export's own (``HW2 … (12345)``) when it has one."""
    names = (spec.assignment_en, spec.assignment, "HW2", "作業二")
    for column in (roster.header if roster else []):
        if any(column.startswith(n) for n in names if n):
            return column
    return spec.assignment_en


def write_canvas(rows: list[Row], out: Path, roster: Roster | None, spec=None) -> Path | None:
    """``canvas.csv``: Canvas's gradebook import (roster students with a Canvas id; no submission: blank)."""
    spec = spec or lib_course.current()
    if roster is None or roster.kind != "canvas":
        return None
    column = _assignment_column(roster, spec)
    path = out / "canvas.csv"
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = SafeWriter(fh)
        writer.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", column])
        writer.writerow(["Points Possible", "", "", "", "", lib_course.tidy(spec.graded_total + spec.written_total)])
        for row in rows:
            if row.student is None:
                continue
            s = row.student
            writer.writerow([s.name, s.lms_id or "", s.row.get("SIS User ID", ""), s.login, s.section,
                             row.final if row.report is not None else ""])
    return path


def write_moodle(rows: list[Row], out: Path, roster: Roster | None, spec=None) -> Path | None:
    """``moodle.csv``: Moodle's grading worksheet (roster = a worksheet), else a gradebook import."""
    spec = spec or lib_course.current()
    if roster is None:
        return None
    maximum = lib_course.tidy(spec.graded_total + spec.written_total)
    path = out / "moodle.csv"
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = SafeWriter(fh)
        if roster.kind == "moodle-worksheet":
            writer.writerow(["Identifier", "Full name", "Email address", "Status", "Grade", "Maximum Grade",
                             "Grade can be changed", "Last modified (submission)", "Last modified (grade)",
                             "Feedback comments"])
            for row in rows:
                if row.student is None:
                    continue
                s = row.student
                writer.writerow([s.row.get("Identifier", ""), s.name, s.email, s.row.get("Status", ""),
                                 row.final if row.report is not None else "", maximum,
                                 s.row.get("Grade can be changed", "Yes"), s.row.get("Last modified (submission)", ""),
                                 "", _moodle_comment(row)])
        else:
            writer.writerow(["ID number", "Email address", "Full name", spec.assignment_en, "Feedback"])
            for row in rows:
                if row.student is None:
                    continue
                s = row.student
                writer.writerow([s.student_id, s.email, s.name, row.final if row.report is not None else "",
                                 _moodle_comment(row)])
    return path


def _moodle_comment(row: Row) -> str:
    if row.report is None:
        return "no submission"
    parts = [f"functions {row.report.score}", f"written {row.written_points}"]
    if row.late is not None:
        parts.append(f"{late_text(row.late)}, x{row.factor:g}")
    return "; ".join(parts)
