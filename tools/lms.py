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
  as before (:func:`plain_entries`).

Rosters (``ROSTER=...``), recognised by their header:

* Canvas's gradebook export (``Student,ID,SIS User ID,SIS Login ID,Section,…``; its
  ``Points Possible`` row skipped); ``ID`` is the user id in the download's names.
* Moodle's grading worksheet (``Identifier,Full name,Email address,Status,Grade,…``;
  ``Identifier`` is ``Participant <id>``, the id in the download's names).
* Moodle's grader report export (``First name,Last name,ID number,…,Email address``).
* a plain CSV with a ``student_id`` column (``name``, ``lms_id``, ``email``,
  ``extension_hours`` optional).

**The LMS is the authority for who handed in what, and when.**  A download's name
is read for the LMS's own account id (Canvas user id, Moodle participant id); a
student's name or file name cannot inject another's id: every way the name can be
read (:func:`readings`) is kept, a name that reads as more than one account is
*ambiguous* and resolved only by the roster (the reading whose id and name are
both the roster's), else graded on its own row and never given to anyone.  A
Moodle folder's name ends with its id (nothing of the student's follows it), so
it reads one way only.  A roster's own times (Moodle's grading worksheet's "Last
modified (submission)", a ``submitted`` column) are the submission times
(:attr:`Student.submitted`).

Every file read here is the TA's own (the roster) or only *named* (the downloads:
their contents are read by :mod:`submissions`, with its refusals).  No entry of a
download stops the class: a member that cannot be unpacked (a name too long for
the disk, a name given twice, a corrupt or encrypted member, a path, a link) is
refused with a line and the rest is read; members are written under names of
the grader's own, their LMS names kept as text (:func:`untrusted.clean`).
"""

from __future__ import annotations

import csv
import io
import re
import unicodedata
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, tzinfo
from pathlib import Path

from submissions import name_of, special
from untrusted import clean

#: Canvas: ``_[LATE_]<user id>_<submission id>_`` between the name and the file's own name (a lookahead: every
#: place it occurs is a reading)
CANVAS_MARK = re.compile(r"(?=(_(LATE_)?(\d+)_(\d+)_))")
#: Moodle: ``_<participant id>_assignsubmission_<plugin>_`` between the full name and the file's own name
MOODLE_MARK = re.compile(r"(?=(_(\d+)_assignsubmission_(file|onlinetext)_))")
#: a file name's resubmission suffix (``hw2-s001-1.zip``)
RESUBMITTED = re.compile(r"-(\d+)(\.[A-Za-z0-9]+)?$")
OUTER_ZIP_LIMITS = {"members": 5000, "bytes": 4 * 2**30, "member": 512 * 2**20}  # a large class, with room
LABEL = 200  # characters of an LMS name kept as text
#: Moodle's date format in its worksheet (``userdate``'s ``strftimedatetime``), and a few more an export may use
LMS_TIME_FORMATS = ("%A, %d %B %Y, %I:%M %p", "%A, %d %B %Y, %H:%M", "%d %B %Y, %I:%M %p", "%d %B %Y, %H:%M",
                    "%Y-%m-%d %H:%M:%S", "%Y-%m-%d %H:%M", "%d/%m/%Y %H:%M")


@dataclass
class Entry:
    """One submission as the LMS named it."""

    path: Path  # the file or folder to grade
    label: str  # the LMS's name of it (shown in lists; control characters escaped)
    lms: str  # 'canvas', 'moodle' or 'plain'
    lms_id: str | None = None  # Canvas user id, Moodle participant id
    person: str = ""  # the name part of the LMS's name (plain: the name of the file or folder)
    late: bool = False  # the LMS marked it late
    order: tuple = ()  # later submissions of one student sort later (LMS ids, resubmission number)
    file: str = ""  # the file's own name, as the student uploaded it
    ambiguous: tuple = ()  # the readings of a name that reads as several LMS accounts (then lms_id is None)
    note: str = ""  # how its identity was settled, when that needs saying

    @property
    def identity(self) -> str:
        """Who the LMS says handed it in: its account (``canvas:10001``); a plain folder's name (``plain:b1``);
        an ambiguous name is nobody's but its own (``ambiguous:<label>``)."""
        if self.ambiguous:
            return f"ambiguous:{self.label}"
        return f"{self.lms}:{self.lms_id}" if self.lms_id else f"plain:{self.person}"


def readings(name: str, folder: bool | None = None) -> list[dict]:
    """Every way ``name`` reads as a Canvas or Moodle download name: ``lms``, ``lms_id``, ``person``, ``late``,
    ``file`` and ``order`` each.

    The LMS writes ``<name><marker><file>``; the student chose both their name (where the LMS lets them) and
    their file's name, so a marker can also appear inside either.  Each place the marker occurs is a reading;
    Moodle's folder (``folder=True``) ends with the marker (its file part is empty), a file's does not."""
    found = []
    for m in MOODLE_MARK.finditer(name):
        person, file = name[:m.start()], name[m.start() + len(m[1]):]
        if person and (folder is None or (file == "") == folder):
            found.append({"lms": "moodle", "lms_id": m[2], "person": person, "late": False, "file": file,
                          "order": (_resubmission(file),)})
    if found:
        return found
    for m in CANVAS_MARK.finditer(name):
        person, file = name[:m.start()], name[m.start() + len(m[1]):]
        if person and file and not folder:
            found.append({"lms": "canvas", "lms_id": m[3], "person": person, "late": bool(m[2]), "file": file,
                          "order": (int(m[4]), _resubmission(file))})
    # "x_LATE_1_2_f" also reads as the person "x_LATE" without the marker: one reading, the LATE one
    late = {(r["lms_id"], r["order"], r["file"]) for r in found if r["late"]}
    return [r for r in found if r["late"] or (r["lms_id"], r["order"], r["file"]) not in late]


def parse_name(name: str, folder: bool | None = None) -> dict | None:
    """The reading of a Canvas or Moodle name (:func:`readings`), else None; a name that reads as several
    accounts gives ``lms_id`` None and its readings under ``ambiguous``."""
    found = readings(name, folder)
    if not found:
        return None
    if len(found) == 1:
        return found[0]
    return {"lms": found[0]["lms"], "lms_id": None, "person": "", "late": any(r["late"] for r in found),
            "file": name, "order": (), "ambiguous": tuple(found)}


def _resubmission(file_name: str) -> int:
    m = RESUBMITTED.search(file_name)
    return int(m.group(1)) if m else 0


def _own_name(k: int, name: str) -> str:
    """The grader's name for member ``k`` of a download: a number, and the original's extension (the grader
    reads a zip, a .py or a folder by it)."""
    suffix = Path(name).suffix.lower()
    return f"member-{k:05d}" + (suffix if re.fullmatch(r"\.[a-z0-9]{1,8}", suffix) else "")


def unpack_download(zip_path: Path, dest: Path) -> tuple[list[tuple[str, Path]], list[str]]:
    """A Canvas download zip's members, flat, into ``dest`` under names of the grader's own: ``(LMS name,
    path)`` of each, and a line for each member refused (a path, a link, a member that cannot be read or
    written, past the limits).  Only a file that is not a zip at all is a ValueError."""
    try:
        zf = zipfile.ZipFile(zip_path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{zip_path.name}: not a readable zip ({exc})") from None
    named, skipped, total = [], [], 0
    dest.mkdir(parents=True, exist_ok=True)
    with zf:
        for k, info in enumerate(zf.infolist()):
            name = info.filename
            shown = clean(name, LABEL)
            if info.is_dir():
                continue
            if k >= OUTER_ZIP_LIMITS["members"]:
                skipped.append(f"{shown}: not taken from the download (more than {OUTER_ZIP_LIMITS['members']} "
                               "members)")
                continue
            link = (info.external_attr >> 16) & 0o170000 == 0o120000
            if "/" in name or "\\" in name or name.startswith(".") or link:
                skipped.append(f"{shown}: not taken from the download (a path or a link)")
                continue
            target = dest / _own_name(k, name)
            written = 0
            try:
                with zf.open(info) as src, target.open("xb") as out:
                    while chunk := src.read(2**20):
                        written += len(chunk)
                        if written > OUTER_ZIP_LIMITS["member"] or total + written > OUTER_ZIP_LIMITS["bytes"]:
                            raise ValueError(f"larger than {OUTER_ZIP_LIMITS['member'] >> 20} MiB, or the download "
                                             f"past {OUTER_ZIP_LIMITS['bytes'] >> 30} GiB unpacked")
                        out.write(chunk)
            except Exception as exc:  # noqa: BLE001 - any member that cannot be unpacked is that member's refusal
                target.unlink(missing_ok=True)
                skipped.append(f"{shown}: not taken from the download (it cannot be unpacked: "
                               f"{clean(str(exc) or type(exc).__name__, 120)})")
                continue
            total += written
            named.append((name, target))
    return named, skipped


def collect(folder: Path) -> tuple[list[Entry], list[str]]:
    """Every submission in an LMS download folder, and a line for each thing in it that is not one."""
    return collect_named([(p.name, p) for p in sorted(folder.iterdir())])


def collect_named(members: list[tuple[str, Path]]) -> tuple[list[Entry], list[str]]:
    """Every submission among ``(LMS name, path)`` pairs, and a line for each thing that is not one.

    A Moodle folder holding several files gives one entry per file (the student's
    own resubmissions); nothing is skipped without a line saying so, and a member
    that cannot be read is one such line.
    """
    entries, skipped = [], []
    for name, path in members:
        label = clean(name, LABEL)
        if name.startswith("."):
            continue
        try:
            folder = path.is_dir() and special(path) is None
            meta = parse_name(name, folder)
            if meta and meta["lms"] == "moodle" and folder:
                files = [p for p in sorted(path.iterdir()) if not p.name.startswith(".")]
                wanted = [p for p in files if p.suffix.lower() in (".zip", ".py") or p.is_dir() or special(p)]
                for p in files:
                    if p not in wanted:
                        skipped.append(f"{label}/{clean(p.name, LABEL)}: not a submission (neither a zip, a .py "
                                       "nor a folder)")
                if not wanted:
                    skipped.append(f"{label}: an empty submission folder")
                for p in wanted:
                    entries.append(Entry(p, f"{label}/{clean(p.name, LABEL)}", "moodle", meta["lms_id"],
                                         clean(meta["person"], LABEL), False, (_resubmission(p.name),),
                                         clean(p.name, LABEL), meta.get("ambiguous", ())))
                continue
        except OSError as exc:
            skipped.append(f"{label}: cannot be read ({clean(exc.strerror or str(exc), 120)})")
            continue
        if meta:
            entries.append(Entry(path, label, meta["lms"], meta["lms_id"], clean(meta["person"], LABEL), meta["late"],
                                 meta["order"], clean(meta["file"], LABEL), meta.get("ambiguous", ())))
            continue
        # a plain name: the file's or folder's own (a zip's member is a file named by the grader: its LMS name)
        entries.append(Entry(path, label, "plain", None, name_of(path if path.name == name else Path(name)),
                             False, (), label))
    return entries, skipped


def plain_entries(folder: Path) -> list[Entry]:
    """The submissions of a plain folder (no LMS names): each ``*.zip`` (``hw2-<id>.zip`` is named ``<id>``)
    and ``*.py``, each subfolder that is an unpacked submission (``lib/`` or ``manifest.json``) or holds one zip
    or one ``.py`` (else its ``rotations.py`` or ``Function.py``), and every zip of a subfolder that holds
    several (one student's resubmissions); a link or special file is listed too, never followed (grading
    refuses it, naming it).  Names are :func:`submissions.name_of` (letters, digits, ``._-``): two entries may
    share one, and are then one name's several submissions."""
    found = []

    def add(path: Path, name: str, label: str) -> None:
        found.append(Entry(path, clean(label, LABEL), "plain", None, name, False, (), clean(path.name, LABEL)))

    for path in sorted(folder.iterdir()):
        if path.name.startswith("."):
            continue
        if special(path) is not None:
            add(path, name_of(path), path.name)
        elif path.is_file() and path.suffix.lower() in (".zip", ".py"):
            add(path, name_of(path), path.name)
        elif path.is_dir():
            inside = [p for p in sorted(path.iterdir()) if p.suffix.lower() in (".zip", ".py")]
            odd = [p for p in inside if special(p) is not None]
            zips = [p for p in inside if p.suffix.lower() == ".zip"]
            files = [p for p in inside if p.suffix == ".py"]
            preferred = [f for f in files if f.name in ("rotations.py", "Function.py")]
            if odd:
                add(odd[0], name_of(path), f"{path.name}/{odd[0].name}")
            elif (path / "lib").is_dir() or (path / "manifest.json").is_file():
                add(path, name_of(path), path.name)
            elif zips:
                for z in zips:  # one zip, or one student's several: every one graded, the latest kept
                    add(z, name_of(path), f"{path.name}/{z.name}")
            elif len(files) == 1 or preferred:
                chosen = files[0] if len(files) == 1 else preferred[0]
                add(chosen, name_of(path), f"{path.name}/{chosen.name}")
    return found


def gather(source: Path, tmp: Path) -> tuple[list[Entry], list[str]]:
    """The submissions of what the LMS handed the TA (a download zip, its folder, or a plain folder), and a line
    for each thing that is not one.  Raises ValueError only when ``source`` itself cannot be read."""
    if source.is_file() and source.suffix.lower() == ".zip":  # Canvas's "Download Submissions" zip
        members, refused = unpack_download(source, tmp / "download")
        entries, skipped = collect_named(members)
        return entries, refused + skipped
    if not source.is_dir():
        raise ValueError(f"{source}: expected a folder or an LMS's download zip")
    entries, skipped = collect(source)
    if not any(e.lms != "plain" for e in entries):  # a plain folder, read as before
        return plain_entries(source), []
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
    submitted: datetime | None = None  # the LMS's submission time, where the roster carries one
    submitted_text: str = ""  # that cell as the roster has it (said when it cannot be read)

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


#: roster columns holding the LMS's submission time: Moodle's grading worksheet's, or a column of that name
SUBMITTED_COLUMNS = ("Last modified (submission)", "submitted", "Submitted", "submitted_at", "Submission date")


def lms_time(text: str, zone: tzinfo | None) -> datetime | None:
    """An LMS's time as its export writes it (ISO 8601, or Moodle's ``Wednesday, 30 December 2026, 10:00 AM``),
    aware; a time without its zone is in ``zone`` (the deadline's, ``course.toml``).  None for an empty cell or
    Moodle's ``-``; a ValueError for anything else that is not a time."""
    text = " ".join(str(text or "").split())
    if text in ("", "-"):
        return None
    try:
        when = datetime.fromisoformat(text)
    except ValueError:
        for form in LMS_TIME_FORMATS:
            try:
                when = datetime.strptime(text, form)
                break
            except ValueError:
                continue
        else:
            raise ValueError(f"{text!r} is not a time this grader reads (ISO 8601, or Moodle's "
                             "'Wednesday, 30 December 2026, 10:00 AM')") from None
    if when.tzinfo is None:
        if zone is None:
            raise ValueError(f"{text!r} has no time zone, and course.toml's deadline gives none")
        when = when.replace(tzinfo=zone)
    return when


def _norm(text: str) -> str:
    """A name compared loosely: NFKC, lower case, letters and digits only."""
    return "".join(ch for ch in unicodedata.normalize("NFKC", text).lower() if ch.isalnum())


def read_roster(path: Path, zone: tzinfo | None = None) -> Roster:
    """The roster in ``path`` (see the module docstring), or a ValueError saying what was expected.

    ``zone``: the time zone of the roster's times that carry none (default: ``course.toml``'s deadline's)."""
    if zone is None:
        from lib.given import course as lib_course

        due = lib_course.current().late.due
        zone = due.tzinfo if due is not None else None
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
    seen, accounts = {}, {}
    for s in students:
        if s.student_id in seen:
            raise ValueError(f"{path}: student id {s.student_id!r} is on the roster twice")
        if s.lms_id and s.lms_id in accounts:
            raise ValueError(f"{path}: LMS id {s.lms_id!r} is on the roster twice ({accounts[s.lms_id]}, "
                             f"{s.student_id})")
        seen[s.student_id], accounts[s.lms_id] = s, s.student_id
        s.submitted_text = value(s.row, *SUBMITTED_COLUMNS)
        try:
            s.submitted = lms_time(s.submitted_text, zone)
        except ValueError:
            s.submitted = None  # said in the student's row (semester._lateness)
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


def _by_name(name: str, roster: Roster) -> Student | None:
    """The one roster student whose name is ``name`` (loosely, either order), else None."""
    key = _norm(name)
    hits = [s for s in roster.students if s.name and key and key in
            (_norm(s.name), _norm("".join(reversed(s.name.replace(",", " ").split()))))]
    return hits[0] if len(hits) == 1 else None


def resolve(entry: Entry, roster: Roster) -> Entry:
    """An ambiguous entry settled by the roster: the one reading whose account is on the roster under that very
    name; else the entry as it was (graded on its own row, given to nobody)."""
    if not entry.ambiguous:
        return entry
    accounts = roster.by_lms_id()
    fits = [r for r in entry.ambiguous if r["lms_id"] in accounts and accounts[r["lms_id"]].name
            and _by_name(r["person"], roster) is accounts[r["lms_id"]]]
    if len(fits) != 1:
        return entry
    r = fits[0]
    return Entry(entry.path, entry.label, entry.lms, r["lms_id"], clean(r["person"], LABEL), r["late"], r["order"],
                 clean(r["file"], LABEL), (), f"its name reads as {len(entry.ambiguous)} accounts; the roster's "
                                              f"name of account {r['lms_id']} decided")


def match(entry: Entry, roster: Roster) -> tuple[Student | None, str]:
    """The roster student an entry belongs to, and how it was found (``'lms id'``, ``'file name'``, ``'name'``,
    or ``''``: none).  Never by what its manifest says: the manifest is the student's own claim.

    An LMS's entry is its account's: the roster's student with that LMS id, or none; only a roster that carries
    no LMS ids (Moodle's grade export, a plain list) is matched by the LMS's name of the account (flagged).  A
    plain folder's entry is matched by the name of its file or folder (``hw2-<id>.zip``, with or without a
    resubmission's ``-<n>``) against the roster's ids, else by name (flagged)."""
    if entry.ambiguous:
        return None, ""
    if entry.lms_id:
        accounts = roster.by_lms_id()
        if accounts:
            return (accounts[entry.lms_id], "lms id") if entry.lms_id in accounts else (None, "")
        student = _by_name(entry.person, roster)
        return (student, "name") if student else (None, "")
    claim = entry.person.strip().lower()
    for key in dict.fromkeys([claim, RESUBMITTED.sub(r"\2", claim)]):
        hits = [s for s in roster.students if key and key in s.ids()]
        if len(hits) == 1:
            return hits[0], "file name"
    student = _by_name(entry.person, roster)
    return (student, "name") if student else (None, "")
