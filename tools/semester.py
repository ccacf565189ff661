"""A class's grades: each roster student's one graded submission, lateness, the TA's marks, the gradebooks.

``make grade-all DIR=... [ROSTER=...] [MARKS=...] [EXTENSIONS=...]`` grades every
submission it finds (:mod:`lms`), then here:

* each submission is matched to its roster student by the LMS: the account id in
  its LMS name (:func:`lms.match`; a roster without LMS ids: the LMS's name of the
  account, flagged), or in a plain folder the name of its file or folder; never by
  what its manifest says: the manifest's id is only checked against that student
  (a mismatch is flagged, an LMS's renaming of the file is not);
* a student with several submissions gets one grade: the latest (LMS order, then
  the manifest's time) is graded, the others are listed in the student's report;
* every roster student gets exactly one row (graded, or "no submission"), and a
  submission that matches no roster student gets its own row ("not on the roster");
* lateness (``course.toml`` ``[deadline]``): the LMS's time (Moodle's grading
  worksheet, a roster's ``submitted`` column) against the deadline plus the grace
  and the student's extension; Canvas's LATE marker (late by at least one started
  day, or by the manifest's time when that says more) or its absence (on time);
  the manifest's time only where the LMS gives none; a time missing, unreadable or
  in the future is "time unknown" and flagged, never "on time"; the penalty
  multiplies the whole total;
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
import re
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
    when: datetime | None = None  # the submission time the lateness was judged on
    time_source: str = ""  # where that time came from: 'LMS', 'Canvas …', 'manifest' or '' (none)
    late_unknown: bool = False  # no time anyone can vouch for: said, never counted as on time
    file: str = ""  # the report's and the feedback's file name (file_names)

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


UNKNOWN = "time unknown"  # late_text of a row whose submission time nobody can vouch for


def late_text(late: timedelta | None, unknown: bool = False) -> str:
    """``on time``, ``late 1 d 2 h 5 min`` or :data:`UNKNOWN`."""
    if unknown:
        return UNKNOWN
    if late is None:
        return "on time"
    minutes = int(late.total_seconds() // 60)
    d, rem = divmod(minutes, 24 * 60)
    h, m = divmod(rem, 60)
    return "late " + " ".join(p for p in (f"{d} d" if d else "", f"{h} h" if h else "", f"{m} min") if p)


def file_names(rows: list[Row]) -> None:
    """Each row's report and feedback file name: its key with only letters, digits, ``._-`` (a roster's id is
    the LMS's text), unique in the class."""
    used: set = set()
    for row in rows:
        base = re.sub(r"[^A-Za-z0-9._-]", "_", row.key)[:64].lstrip(".") or "unnamed"
        name, k = base, 2
        while name.lower() in used:
            name, k = f"{base}-{k}", k + 1
        used.add(name.lower())
        row.file = name


def _claims(entry: Entry, report) -> set:
    """The student ids an upload claims for itself: its file's name (``hw2-<id>.zip``) and its manifest's id."""
    found = {name_of(Path(entry.file)).lower()} if entry.file else set()
    if report.manifest_id:
        found.add(str(report.manifest_id).strip().lower())
    return found - {"", "unnamed"}


def assemble(graded: list, roster: Roster | None, spec=None, now: datetime | None = None) -> list[Row]:
    """The gradebook's rows from ``(entry, report)`` pairs (every submission found, graded) and the roster.

    Who: :func:`lms.match` (the LMS's account, or a plain folder's file name; never the manifest).  A roster
    student whom uploads of two LMS accounts match (by name: a roster without LMS ids) is given neither: each
    is kept on its own row, flagged.  Without a roster each LMS account is a row of its own (keyed
    ``<lms>-<id>``), and uploads of different accounts that claim the same student id are each flagged.
    When: :func:`_lateness`."""
    spec = spec or lib_course.current()
    assigned: dict[str, list] = {}
    students: dict[str, Student] = {}
    loose = []
    for entry, report in graded:
        student, how = match(entry, roster) if roster else (None, "")
        if student is None:
            loose.append((entry, report))
            continue
        assigned.setdefault(student.student_id, []).append((entry, report, how))
        students[student.student_id] = student
    for sid, items in list(assigned.items()):
        accounts = {e.identity for e, _, _ in items if e.lms_id}
        if len(accounts) > 1:  # two LMS accounts for one student: the LMS does not say which is theirs
            del assigned[sid]
            for entry, report, _ in items:
                report.flags.append(f"uploads of {len(accounts)} LMS accounts ({', '.join(sorted(accounts))}) match "
                                    f"roster student {sid} ({students[sid].name}) by name: given to neither")
                loose.append((entry, report))

    rows = []
    for sid, items in assigned.items():
        how = {id(r): h for _, r, h in items}
        entry, report, others = _latest([(e, r) for e, r, _ in items])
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
    used = {r.key.lower() for r in ordered}
    same: dict[str, list] = {}  # an LMS account (or a plain folder's name) is one student
    for pair in loose:
        same.setdefault(pair[0].identity, []).append(pair)
    claimed: dict[str, set] = {}
    for ident, pairs in same.items():
        if not ident.startswith("plain:"):
            for entry, report in pairs:
                for claim in _claims(entry, report):
                    claimed.setdefault(claim, set()).add(ident)
    for entry, report, others in (_latest(pairs) for pairs in same.values()):
        key, k = _name(entry), 2
        base = key
        while key.lower() in used:
            key, k = f"{base}-{k}", k + 1
        used.add(key.lower())
        status = "refused" if report.error else ("not on the roster" if roster else "graded")
        row = Row(key, None, status, report, entry, others=others)
        if entry.ambiguous:
            report.flags.append(f"the LMS name {entry.label!r} reads as {len(entry.ambiguous)} accounts ("
                                + ", ".join(r["lms_id"] for r in entry.ambiguous) + "): kept on its own row, given "
                                "to no one")
        elif roster:
            report.flags.append(f"matches no roster student (LMS id {entry.lms_id or 'none'}, manifest id "
                                f"{report.manifest_id!r})")
        for claim in sorted(c for c in _claims(entry, report) if len(claimed.get(c, ())) > 1):
            report.flags.append(f"uploads of {len(claimed[claim])} LMS accounts claim the student id {claim!r} ("
                                f"{', '.join(sorted(claimed[claim]))}): each kept under its own account")
        ordered.append(row)
    if any(e.note for e, _ in graded):
        for row in ordered:
            if row.entry is not None and row.entry.note and row.report is not None:
                row.report.flags.append(row.entry.note)
    for row in ordered:
        _lateness(row, spec, now)
    file_names(ordered)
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
    """A submission's row name without a roster student: its LMS account (``canvas-10001``; an ambiguous name:
    ``unidentified-<its name>``), else the plain folder's name of it."""
    if entry.ambiguous:
        return f"unidentified-{name_of(Path(entry.label))}"
    if entry.lms_id:
        return f"{entry.lms}-{entry.lms_id}"
    return entry.person or name_of(entry.path)


FUTURE = timedelta(minutes=10)  # a submission time further ahead of the grader's clock is not a time


def _lateness(row: Row, spec, now: datetime | None = None) -> None:
    """How late the row's graded submission was, from the LMS where it says (Moodle's worksheet time, a roster's
    ``submitted`` time; Canvas's LATE marker), else from the manifest's time (the student's own clock).  A time
    that is missing, unreadable or in the future is never "on time": the row says "time unknown", no penalty is
    applied, and a flag asks the TA to look."""
    if row.report is None:
        return
    policy = spec.late
    now = now or datetime.now().astimezone()
    extension = row.student.extension_hours if row.student else 0.0
    manifest = _when(row.report.created)
    lms_time = row.student.submitted if row.student else None
    canvas = row.entry is not None and row.entry.lms == "canvas"
    notes = []
    if row.student and row.student.submitted_text and lms_time is None:
        notes.append(f"the roster's submission time {row.student.submitted_text!r} cannot be read")
    if lms_time is not None and lms_time <= now + FUTURE:
        row.when, row.time_source = lms_time, "LMS"
        if manifest is not None and manifest > lms_time + FUTURE:
            notes.append(f"the manifest's time {row.report.created} is after the LMS's {lms_time.isoformat()}")
    elif canvas:  # Canvas says late or not late, and not by how much
        row.time_source = "Canvas LATE marker" if row.entry.late else "Canvas (not marked late)"
        row.when = manifest if manifest is not None and manifest <= now + FUTURE else None
        late = policy.late_by(row.when, extension) if row.when else None
        if row.entry.late and policy.due is not None:
            late = max(late or timedelta(0), timedelta(seconds=1))
            notes.append("the LMS marked it late" + (
                f" (Canvas's LATE); the manifest's time says by how much: {late_text(late)}"
                if late.total_seconds() > 1 else "; by how much it does not say: counted one started day late"))
        elif late is not None:
            notes.append(f"the manifest's time says {late_text(late)}; Canvas did not mark it late: counted on time")
            late = None
        _set(row, policy, late, notes)
        return
    elif manifest is not None and manifest <= now + FUTURE:
        row.when, row.time_source = manifest, "manifest"
    else:
        row.time_source = ""
        if policy.due is not None:
            why = ("in the future" if manifest is not None else "missing" if not row.report.created
                   else "not a time with its zone")
            notes.append(f"no submission time from the LMS, and the manifest's is {why}"
                         + (f" ({row.report.created!r})" if row.report.created else "")
                         + ": lateness unknown, no penalty applied (check it)")
            row.late_unknown = True
        _set(row, policy, None, notes)
        return
    _set(row, policy, policy.late_by(row.when, extension), notes)


def _set(row: Row, policy, late: timedelta | None, notes: list) -> None:
    row.late, row.factor = late, policy.factor(late)
    row.late_note = "; ".join(notes)
    row.report.flags.extend(notes)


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
        when = row.when.isoformat() if row.when else ("Canvas 標示遲交" if row.late is not None else "不明")
        status = ("不明,未扣分,助教會確認" if row.late_unknown else "準時" if row.late is None
                  else late_text(row.late).replace("late", "遲交"))
        lines.append(f"| 繳交時間 | {when}({status}{f',扣 {penalty}%' if penalty else ''}) |")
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
                         "written", "submitted", "time from", "late", "penalty %", "final", "max", *exercises,
                         *check_ids,
                         *written, "notebooks ran", "other submissions", "flags", "failed checks"])
        maximum = lib_course.tidy(spec.graded_total + spec.written_total)
        for row in rows:
            r, s = row.report, row.student
            earned = {c.id: c.earned for c in r.checks} if r else {}
            ran = sum(bool(x.get("ran")) for x in r.notebooks.values()) if r else 0
            writer.writerow([
                row.key, s.student_id if s else "", s.name if s else "", (s.lms_id if s else None) or "", row.status,
                (row.entry.label if row.entry else r.submission) if r else "", r.score if r else "", r.total if r else "", row.written_points if r else "",
                (row.when.isoformat() if row.when else "") if r else "", row.time_source if r else "",
                late_text(row.late, row.late_unknown) if r else "",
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
    if row.late is not None or row.late_unknown:
        parts.append(f"{late_text(row.late, row.late_unknown)}, x{row.factor:g}")
    return "; ".join(parts)
