"""What an LMS hands a TA, read: its submission downloads and its roster exports.

Downloads (``make grade-all DIR=...``), recognised by their file names:

* **Canvas** "Download Submissions": one zip (or its unpacked folder) of files named
  ``<name>_<user id>_<submission id>_<file name>``, with ``LATE_`` after the name
  when Canvas marked the submission late (``chenmei_LATE_10001_5551_hw2-s001.zip``).
  A resubmitted file keeps its name with ``-1``, ``-2`` … before the extension.
* **Moodle** "Download all submissions": one folder per student,
  ``<Full name>_<participant id>_assignsubmission_file_``, holding the files the
  student uploaded; or the same names flat (``<Full name>_<id>_assignsubmission_file_<file>``).
* anything else: a plain folder of ``hw2-<id>.zip`` files, folders or ``.py`` files,
  as before (:func:`grade_reports.submissions_in`).

Rosters (``ROSTER=...``), recognised by their header:

* Canvas's gradebook export (``Student,ID,SIS User ID,SIS Login ID,Section,…``; its
  ``Points Possible`` row skipped); ``ID`` is the user id in the download's names.
* Moodle's grading worksheet (``Identifier,Full name,Email address,Status,Grade,…``;
  ``Identifier`` is ``Participant <id>``, the id in the download's names).
* Moodle's grader report export (``First name,Last name,ID number,…,Email address``).
* a plain CSV with a ``student_id`` column (``name``, ``lms_id``, ``email``,
  ``extension_hours`` optional).

Every file read here is the TA's own (the roster) or only *named* (the downloads:
their contents are read by :mod:`submissions`, with its refusals).
"""

from __future__ import annotations

import csv
import io
import re
import unicodedata
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from submissions import special

#: Canvas: name, LATE, user id, submission id, the file's own name
CANVAS = re.compile(r"^(?P<person>[^_/\\]+?)_(?:(?P<late>LATE)_)?(?P<uid>\d+)_(?P<sid>\d+)_(?P<file>.+)$")
#: Moodle: full name, participant id, the plugin, the file's own name (empty for the folder)
MOODLE = re.compile(r"^(?P<person>.+?)_(?P<pid>\d+)_assignsubmission_(?:file|onlinetext)_(?P<file>.*)$")
#: a file name's resubmission suffix (``hw2-s001-1.zip``)
RESUBMITTED = re.compile(r"-(\d+)(\.[A-Za-z0-9]+)?$")
OUTER_ZIP_LIMITS = {"members": 5000, "bytes": 4 * 2**30}  # a Canvas download of a large class, with room


@dataclass
class Entry:
    """One submission as the LMS named it."""

    path: Path  # the file or folder to grade
    label: str  # the LMS's name of it (shown in lists)
    lms: str  # 'canvas', 'moodle' or 'plain'
    lms_id: str | None = None  # Canvas user id, Moodle participant id
    person: str = ""  # the name part of the LMS's name
    late: bool = False  # the LMS marked it late
    order: tuple = ()  # later submissions of one student sort later (LMS ids, resubmission number)
    file: str = ""  # the file's own name, as the student uploaded it


def parse_name(name: str) -> dict | None:
    """``lms``, ``lms_id``, ``person``, ``late``, ``file`` and ``order`` of a Canvas or Moodle name, else None."""
    m = MOODLE.match(name)
    if m:
        return {"lms": "moodle", "lms_id": m["pid"], "person": m["person"], "late": False, "file": m["file"],
                "order": (_resubmission(m["file"]),)}
    m = CANVAS.match(name)
    if m:
        return {"lms": "canvas", "lms_id": m["uid"], "person": m["person"], "late": bool(m["late"]),
                "file": m["file"], "order": (int(m["sid"]), _resubmission(m["file"]))}
    return None


def _resubmission(file_name: str) -> int:
    m = RESUBMITTED.search(file_name)
    return int(m.group(1)) if m else 0


def unpack_download(zip_path: Path, dest: Path) -> Path:
    """A Canvas download zip's members, flat, into ``dest`` (no paths, no links, within limits); returns dest."""
    try:
        zf = zipfile.ZipFile(zip_path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{zip_path.name}: not a readable zip ({exc})") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > OUTER_ZIP_LIMITS["members"]:
            raise ValueError(f"{zip_path.name}: {len(infos)} members, more than {OUTER_ZIP_LIMITS['members']}")
        if sum(i.file_size for i in infos) > OUTER_ZIP_LIMITS["bytes"]:
            raise ValueError(f"{zip_path.name}: more than {OUTER_ZIP_LIMITS['bytes'] >> 30} GiB unpacked")
        dest.mkdir(parents=True, exist_ok=True)
        for info in infos:
            name = info.filename
            if info.is_dir():
                continue
            link = (info.external_attr >> 16) & 0o170000 == 0o120000
            if "/" in name or "\\" in name or name.startswith(".") or link:
                (dest / f".refused-{len(list(dest.iterdir()))}").write_text(name, encoding="utf-8")
                continue
            with zf.open(info) as src, (dest / name).open("xb") as out:
                while chunk := src.read(2**20):
                    out.write(chunk)
    return dest


def collect(folder: Path) -> tuple[list[Entry], list[str]]:
    """Every submission in an LMS download folder, and a line for each thing in it that is not one.

    A Moodle folder holding several files gives one entry per file (the student's
    own resubmissions); nothing is skipped without a line saying so.
    """
    entries, skipped = [], []
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".refused-"):
            skipped.append(f"{path.read_text(encoding='utf-8')}: not taken from the download (a path or a link)")
            continue
        if path.name.startswith("."):
            continue
        meta = parse_name(path.name)
        if meta and meta["lms"] == "moodle" and path.is_dir() and special(path) is None and not meta["file"]:
            files = [p for p in sorted(path.iterdir()) if not p.name.startswith(".")]
            wanted = [p for p in files if p.suffix.lower() in (".zip", ".py") or p.is_dir() or special(p)]
            for p in files:
                if p not in wanted:
                    skipped.append(f"{path.name}/{p.name}: not a submission (neither a zip, a .py nor a folder)")
            if not wanted:
                skipped.append(f"{path.name}: an empty submission folder")
            for p in wanted:
                entries.append(Entry(p, f"{path.name}/{p.name}", "moodle", meta["lms_id"], meta["person"], False,
                                     (_resubmission(p.name),), p.name))
            continue
        if meta:
            entries.append(Entry(path, path.name, meta["lms"], meta["lms_id"], meta["person"], meta["late"],
                                 meta["order"], meta["file"]))
            continue
        entries.append(Entry(path, path.name, "plain", None, "", False, (), path.name))
    return entries, skipped


# --------------------------------------------------------------------------- rosters


@dataclass
class Student:
    """One roster row."""

    student_id: str  # the course's id of the student (SIS id, ID number, or the plain roster's)
    name: str = ""
    lms_id: str | None = None  # Canvas user id / Moodle participant id (the download's names carry it)
    email: str = ""
    login: str = ""
    section: str = ""
    extension_hours: float = 0.0
    row: dict = field(default_factory=dict)  # the roster's own row (the gradebook files repeat it)

    def ids(self) -> set[str]:
        """Every id a manifest may rightly carry for this student (compared case-insensitively)."""
        found = {self.student_id, self.login, self.email.split("@")[0] if self.email else ""}
        return {i.strip().lower() for i in found if i and i.strip()}


@dataclass
class Roster:
    kind: str  # 'canvas', 'moodle-worksheet', 'moodle-export' or 'plain'
    students: list
    header: list  # the roster's columns
    source: Path | None = None
    points_possible: dict = field(default_factory=dict)  # Canvas: column -> points

    def by_lms_id(self) -> dict:
        return {s.lms_id: s for s in self.students if s.lms_id}


def _norm(text: str) -> str:
    """A name compared loosely: NFKC, lower case, letters and digits only."""
    return "".join(ch for ch in unicodedata.normalize("NFKC", text).lower() if ch.isalnum())


def read_roster(path: Path) -> Roster:
    """The roster in ``path`` (see the module docstring), or a ValueError saying what was expected."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: the roster cannot be read as UTF-8 text ({exc})") from None
    rows = list(csv.DictReader(io.StringIO(text)))
    header = list(csv.reader(io.StringIO(text)))[0] if text.strip() else []
    if not header:
        raise ValueError(f"{path}: the roster is empty")
    cols = set(header)

    def value(row, *names):
        return next((str(row.get(n) or "").strip() for n in names if row.get(n)), "")

    students, points = [], {}
    if {"Student", "ID", "SIS User ID"} <= cols:
        kind = "canvas"
        for row in rows:
            name = value(row, "Student")
            if name.lower().startswith("points possible") or not value(row, "ID"):
                points = {k: v for k, v in row.items() if k not in ("Student", "ID")}
                continue
            if name == "Student, Test":  # Canvas's test student
                continue
            students.append(Student(value(row, "SIS User ID", "SIS Login ID", "ID"), name, value(row, "ID"),
                                    login=value(row, "SIS Login ID"), section=value(row, "Section"), row=row))
    elif {"Identifier", "Full name"} <= cols:
        kind = "moodle-worksheet"
        for row in rows:
            m = re.fullmatch(r"\D*(\d+)", value(row, "Identifier"))
            if not m:
                raise ValueError(f"{path}: Identifier {value(row, 'Identifier')!r} is not 'Participant <id>'")
            email = value(row, "Email address")
            students.append(Student(email.split("@")[0] or value(row, "Identifier"), value(row, "Full name"),
                                    m.group(1), email=email, row=row))
    elif {"First name", "ID number"} <= cols and ({"Last name", "Surname"} & cols):
        kind = "moodle-export"
        for row in rows:
            name = f"{value(row, 'First name')} {value(row, 'Last name', 'Surname')}".strip()
            email = value(row, "Email address")
            students.append(Student(value(row, "ID number") or email.split("@")[0], name, None, email=email,
                                    row=row))
    elif "student_id" in cols:
        kind = "plain"
        for k, row in enumerate(rows, start=2):
            try:
                hours = float(value(row, "extension_hours") or 0)
            except ValueError:
                raise ValueError(f"{path}, line {k}: extension_hours {row.get('extension_hours')!r} is not a number"
                                 ) from None
            students.append(Student(value(row, "student_id"), value(row, "name"), value(row, "lms_id") or None,
                                    email=value(row, "email"), extension_hours=hours, row=row))
    else:
        raise ValueError(f"{path}: not a roster this grader reads: expected Canvas's gradebook export "
                         "(Student, ID, SIS User ID, …), Moodle's grading worksheet (Identifier, Full name, …), "
                         "Moodle's grade export (First name, Last name, ID number, …) or a CSV with a student_id "
                         f"column; its columns are {', '.join(header[:8])}")
    empty = [k for k, s in enumerate(students) if not s.student_id]
    if empty:
        raise ValueError(f"{path}: {len(empty)} row(s) without a student id (first: data row {empty[0] + 1})")
    seen = {}
    for s in students:
        if s.student_id in seen:
            raise ValueError(f"{path}: student id {s.student_id!r} is on the roster twice")
        seen[s.student_id] = s
    return Roster(kind, students, header, path, points)


def read_extensions(path: Path, roster: Roster) -> None:
    """``student_id,hours`` rows: each student's extension (hours past the deadline), into ``roster``."""
    by_id = {s.student_id: s for s in roster.students}
    with path.open(encoding="utf-8-sig", newline="") as fh:
        for k, row in enumerate(csv.DictReader(fh), start=2):
            sid = (row.get("student_id") or "").strip()
            if sid not in by_id:
                raise ValueError(f"{path}, line {k}: student {sid!r} is not on the roster")
            try:
                by_id[sid].extension_hours = float(row.get("hours") or row.get("extension_hours") or "")
            except ValueError:
                raise ValueError(f"{path}, line {k}: hours {row.get('hours')!r} is not a number") from None


def match(entry: Entry, roster: Roster, manifest_id: str | None) -> tuple[Student | None, str]:
    """The roster student an entry belongs to, and how it was found ('lms id', 'manifest id', 'name', '')."""
    if entry.lms_id and (s := roster.by_lms_id().get(entry.lms_id)):
        return s, "lms id"
    if manifest_id:
        hits = [s for s in roster.students if manifest_id.strip().lower() in s.ids()]
        if len(hits) == 1:
            return hits[0], "manifest id"
    if entry.person:
        key = _norm(entry.person)
        hits = [s for s in roster.students if s.name and key in (_norm(s.name), _norm("".join(reversed(
            s.name.replace(",", " ").split()))))]
        if len(hits) == 1:
            return hits[0], "name"
    return None, ""
