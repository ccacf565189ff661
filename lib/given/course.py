"""The assignment, defined once: its checks, its exercises, the files handed in, and ``course.toml``.

Everything that says *what* the homework is lives here as data (dataclasses);
everything an instructor changes without editing Python lives in
``course.toml`` at the workbook's root (course name, deadline and late policy,
points per graded function, the written answers' points and rubrics, limits).  The
self-check (``check()``, ``make check``), ``make submit``, ``make student``, the
grader, its reports and the READMEs' tables are all derived from :func:`load`.

How each check's *inputs* are built is not here: the instructor's
``tools/check_cases.py`` registers one builder per check id of :data:`CHECKS`
(the builders use the reference solution, which never ships).  The hidden
checks' seed is not here either: it is the course's secret, which only the
instructor's workbook holds, never in git.

Points: ``[points] Rot2Ang = 4`` gives the function 4 points, split evenly over
its graded checks (a check's ``advisory=True`` makes it a 0-point note: a
workbook convention beyond the handout).  A function at 0 points is not graded;
its checks are still reported, as notes.
"""

from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COURSE_FILE = ROOT / "course.toml"

#: handout function -> the module a student writes it in
FUNCTIONS = {
    "RotFormula": "lib.rotations", "Ang2Rot": "lib.rotations", "Rot2Ang": "lib.rotations",
    "RotAngConvert": "lib.rotations", "RotAngConvFix": "lib.rotations", "JointAngOffset": "lib.rotations",
    "CoordPelvis": "lib.segments", "CoordThigh": "lib.segments", "CoordShank": "lib.segments",
    "CoordFoot": "lib.segments", "CoordG2L": "lib.segments", "CoordL2G": "lib.segments",
    "joint_rotations": "lib.joints", "static_joint_rotations": "lib.joints", "largest_difference": "lib.joints",
}
#: graded function -> the graded functions it may call (its checks point to them when they fail their own)
CALLS = {"RotAngConvert": ("Rot2Ang", "Ang2Rot"), "RotAngConvFix": ("Rot2Ang", "Ang2Rot"),
         "static_joint_rotations": ("joint_rotations",)}
#: the exercises of the handout whose functions are checked, in report order
EXERCISES = ("習題一", "習題二", "習題三", "作業一座標系統")
#: what a student hands in (``make submit`` packs them; the grader reads them)
FILES = ("lib/rotations.py", "lib/segments.py", "lib/joints.py")
#: the notebooks a submission holds, executed by ``make submit`` and again at grading
NOTEBOOKS = ("01_rotation_formulas", "02_joint_angles", "03_static_offset", "04_questions")
MANIFEST = "manifest.json"
#: ``[trial]``: the notebooks' trial (lib.given.trials); ``lab``, ``lab_markerset``: notebook 06's file
TRIAL_KEYS = ("dynamic", "static", "markerset", "lab", "lab_markerset")


@dataclass(frozen=True)
class CheckSpec:
    """One check: a property of one handout function (its inputs are built by ``tools/check_cases.py``)."""

    id: str
    function: str
    exercise: str
    advisory: bool = False  # a workbook convention: reported, never scored

    @property
    def what(self) -> str:
        """What it checks, in the edition's language: the message ``check.<id>`` (:mod:`lib.given.messages`)."""
        from lib.given.messages import t

        return t(f"check.{self.id}")


#: Every check, in the order of every report.  Its points come from ``course.toml`` (:meth:`Course.points_of`), what
#: it checks from the message catalogues (``check.<id>`` in ``lib/given/messages/*.toml``).
CHECKS = (
    CheckSpec("formula-zxy", "RotFormula", "習題一"),
    CheckSpec("formula-yxy", "RotFormula", "習題一"),
    CheckSpec("formula-12", "RotFormula", "習題一"),
    CheckSpec("formula-any", "RotFormula", "習題一"),
    CheckSpec("ang2rot-12", "Ang2Rot", "習題二"),
    CheckSpec("ang2rot-gaps", "Ang2Rot", "習題二", advisory=True),
    CheckSpec("ang2rot-one", "Ang2Rot", "習題二"),
    CheckSpec("ang2rot-radians", "Ang2Rot", "習題二"),
    CheckSpec("rot2ang-12", "Rot2Ang", "習題二"),
    CheckSpec("rot2ang-branch", "Rot2Ang", "習題二", advisory=True),
    CheckSpec("rot2ang-near", "Rot2Ang", "習題二"),
    CheckSpec("rot2ang-lock", "Rot2Ang", "習題二"),
    CheckSpec("rot2ang-course", "Rot2Ang", "習題二"),
    CheckSpec("rot2ang-gaps", "Rot2Ang", "習題二", advisory=True),
    CheckSpec("rot2ang-solution2", "Rot2Ang", "習題二"),
    CheckSpec("rot2ang-radians", "Rot2Ang", "習題二"),
    CheckSpec("rot2ang-one", "Rot2Ang", "習題二"),
    CheckSpec("convert-m2a", "RotAngConvert", "習題二"),
    CheckSpec("convert-a2m", "RotAngConvert", "習題二"),
    CheckSpec("convert-three", "RotAngConvert", "習題二"),
    CheckSpec("convert-one", "RotAngConvert", "習題二"),
    CheckSpec("convert-twice", "RotAngConvert", "習題二"),
    CheckSpec("convert-radians", "RotAngConvert", "習題二"),
    CheckSpec("fix-a2m", "RotAngConvFix", "習題二"),
    CheckSpec("fix-m2a", "RotAngConvFix", "習題二"),
    CheckSpec("fix-three", "RotAngConvFix", "習題二"),
    CheckSpec("fix-m2a-radians", "RotAngConvFix", "習題二"),
    CheckSpec("fix-a2m-radians", "RotAngConvFix", "習題二"),
    CheckSpec("joints-course", "joint_rotations", "習題二"),
    CheckSpec("joints-gaps", "joint_rotations", "習題二", advisory=True),
    CheckSpec("static-course", "static_joint_rotations", "習題三"),
    CheckSpec("static-frames", "static_joint_rotations", "習題三"),
    CheckSpec("largest-diff", "largest_difference", "習題三"),
    CheckSpec("offset-rc1", "JointAngOffset", "習題三"),
    CheckSpec("offset-rc2", "JointAngOffset", "習題三"),
    CheckSpec("offset-gaps", "JointAngOffset", "習題三", advisory=True),
    CheckSpec("pelvis", "CoordPelvis", "作業一座標系統"),
    CheckSpec("thigh", "CoordThigh", "作業一座標系統"),
    CheckSpec("thigh-gaps", "CoordThigh", "作業一座標系統", advisory=True),
    CheckSpec("shank", "CoordShank", "作業一座標系統"),
    CheckSpec("foot", "CoordFoot", "作業一座標系統"),
    CheckSpec("g2l", "CoordG2L", "作業一座標系統"),
    CheckSpec("l2g", "CoordL2G", "作業一座標系統"),
)
CHECK_IDS = tuple(c.id for c in CHECKS)


@dataclass(frozen=True)
class Limits:
    """Time limits (seconds) of the self-check, ``make submit`` and the grader (``[limits]``)."""

    call_seconds: float = 5.0
    import_seconds: float = 10.0
    timeouts_per_submission: int = 3
    notebook_seconds: float = 180.0
    submission_seconds: float = 900.0
    public_checks_seconds: float = 300.0


@dataclass(frozen=True)
class LatePolicy:
    """The deadline (aware datetime or None) and what lateness costs (``[deadline]``)."""

    due: datetime | None = None
    grace_minutes: float = 0.0
    penalty_per_day: float = 0.0  # percent of the total per started day late
    max_days: float | None = None  # later than this: no points

    def late_by(self, when: datetime | None, extension_hours: float = 0.0) -> timedelta | None:
        """How late ``when`` is (a positive timedelta), None when on time or when either time is unknown."""
        if self.due is None or when is None:
            return None
        if when.tzinfo is None:
            raise ValueError(f"a submission time needs its time zone, got {when.isoformat()}")
        due = self.due + timedelta(hours=extension_hours, minutes=self.grace_minutes)
        return when - due if when > due else None

    def factor(self, late: timedelta | None) -> float:
        """The fraction of the points kept when ``late`` (1 on time; 0 past ``max_days``)."""
        if late is None:
            return 1.0
        days = -(-late.total_seconds() // 86400)  # started days
        if self.max_days is not None and late.total_seconds() > self.max_days * 86400:
            return 0.0
        return max(0.0, 1.0 - days * self.penalty_per_day / 100.0)


@dataclass(frozen=True)
class Course:
    """``course.toml`` read and checked: what an instructor changes (see the module docstring)."""

    name: str
    name_en: str
    assignment: str
    assignment_en: str
    term: str
    language: str
    points: dict  # function -> points
    written: dict  # exercise id -> points
    limits: Limits
    late: LatePolicy
    public_seed: int
    trial: dict = field(default_factory=dict)  # [trial]: dynamic, static, markerset (lib.given.trials)
    rubric: dict = field(default_factory=dict)  # written exercise id -> its one-line rubric (shown at its prompt)
    checks: tuple = CHECKS
    source: Path = COURSE_FILE
    _split: dict = field(default_factory=dict, repr=False)

    def points_of(self, check_id: str) -> float:
        """A check's points: its function's points over that function's graded checks (0 for a note)."""
        if not self._split:
            for function, total in self.points.items():
                graded = [c for c in self.checks if c.function == function and not c.advisory]
                share = tidy(total / len(graded)) if graded else 0.0
                for c in graded:  # equal shares, shown to 4 decimals; the last takes what rounding left over
                    self._split[c.id] = share
                if graded:
                    self._split[graded[-1].id] = total - share * (len(graded) - 1)
        return tidy(self._split.get(check_id, 0.0))

    @property
    def graded_total(self) -> float:
        """The points of the checked functions (the written answers' points are :attr:`written_total`)."""
        return float(sum(self.points.values()))

    @property
    def written_total(self) -> float:
        return float(sum(self.written.values()))

    def exercise_points(self) -> dict:
        """exercise -> its checked functions' points, in :data:`EXERCISES` order (exercises with points only)."""
        out = {}
        for ex in EXERCISES:
            total = sum(self.points_of(c.id) for c in self.checks if c.exercise == ex)
            if total:
                out[ex] = total
        return out

    @property
    def english(self) -> bool:
        """True when the edition's prose is English (``language = "en"``), else zh-TW."""
        return self.language.lower().startswith("en")

    def title(self) -> str:
        """The course and the assignment, as the sites and the READMEs head them: ``人體動作與力學分析:作業二``."""
        if self.english:
            return ": ".join(p for p in (self.name_en or self.name, self.assignment_en or self.assignment) if p)
        return ":".join(p for p in (self.name or self.name_en, self.assignment or self.assignment_en) if p)

    def header(self) -> str:
        """One line for the top of a notebook or a page: the course, the assignment, the term."""
        return " · ".join(p for p in (self.title(), self.term) if p)

    @property
    def short(self) -> str:
        """The assignment's short English name (``HW2`` of ``HW2: 3-D rotations …``), for English page titles."""
        return (self.assignment_en or self.assignment).split(":")[0].strip()

    def public_seed_of(self, check_id: str) -> int:
        """The public data's seed of a check: a hash of its id and ``[checks] public_seed`` (never its position)."""
        return seed_of(f"public:{self.public_seed}", check_id)


def seed_of(secret: str, check_id: str) -> int:
    """A 64-bit seed from a secret (or the public seed) and a check's id."""
    return int.from_bytes(hashlib.sha256(f"{secret}\x00{check_id}".encode()).digest()[:8], "big")


def tidy(x: float):
    """Points as a number to store and print: an int when whole (``4``), else rounded to 4 places."""
    x = round(float(x), 4)
    return int(x) if x.is_integer() else x


def number(x: float) -> str:
    """Points as people write them: ``4``, ``1.5``, ``1.33``."""
    return f"{round(x, 2):g}"


DUE_FORMS = ("2026-12-31T23:59:00+08:00 (an offset)", "\"2026-12-18T23:59 America/Chicago\" (an IANA zone)",
             "2026-12-18T23:59:00 with time_zone = \"America/Chicago\"")


def due_time(value, zone=None, path: Path | str = COURSE_FILE) -> datetime | None:
    """``[deadline] due`` as an aware datetime: with its offset, or in an IANA zone at that date.

    ``value`` is a TOML date-time or a string: with an offset (``2026-12-31T23:59:00+08:00``),
    followed by a zone name (``"2026-12-18T23:59 America/Chicago"``), or local with ``zone``
    (``[deadline] time_zone``).  A zone's offset is the one in force at that date and time
    (CST or CDT: daylight saving is the zone database's business, :mod:`zoneinfo`).

    Raises
    ------
    ValueError
        Not a date and time; no zone; an unknown zone; a local time the zone skips (the spring
        change) or has twice (the autumn change).  The message names the key and the forms.
    """
    if value is None:
        return None
    where = f"{path}: [deadline] due"
    forms = "; ".join(DUE_FORMS)
    if isinstance(value, str):
        text, _, name = value.strip().partition(" ")
        if name.strip():
            if zone and zone != name.strip():
                raise ValueError(f"{where} names the zone {name.strip()!r} and time_zone {zone!r}: give one")
            zone = name.strip()
        try:
            value = datetime.fromisoformat(text)
        except ValueError:
            raise ValueError(f"{where}: expected a date and time ({forms}), got {value!r}") from None
    if not isinstance(value, datetime):
        raise ValueError(f"{where}: expected a date and time ({forms}), got {value!r}")
    if value.tzinfo is not None:
        if zone:
            raise ValueError(f"{where} has the offset {value.isoformat()} and the zone {zone!r}: give one")
        return value
    if not zone:
        raise ValueError(f"{where}: {value.isoformat()} has no time zone; expected {forms}")
    from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

    try:
        tz = ZoneInfo(str(zone))
    except (ZoneInfoNotFoundError, ValueError):
        raise ValueError(f"{where}: unknown time zone {zone!r} (IANA names such as America/Chicago, "
                         "Asia/Taipei, Europe/Berlin)") from None
    aware = value.replace(tzinfo=tz)
    back = aware.astimezone(timezone.utc).astimezone(tz).replace(tzinfo=None)
    if back != value:
        raise ValueError(f"{where}: {value.isoformat()} does not exist in {zone} (the clocks skip it when "
                         "daylight saving starts): give another time or an offset")
    if aware.utcoffset() != value.replace(tzinfo=tz, fold=1).utcoffset():
        raise ValueError(f"{where}: {value.isoformat()} happens twice in {zone} (the clocks go back): "
                         "give the offset, e.g. " + aware.isoformat())
    return aware


def _positive(table: dict, section: str, path: Path) -> dict:
    out = {}
    for key, value in table.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
            raise ValueError(f"{path}: [{section}] {key} must be a number of points >= 0, got {value!r}")
        out[key] = float(value)
    return out


def _written(table: dict, path: Path) -> tuple[dict, dict]:
    """``[written]``: each exercise's points, as a number or as ``{ points = 2, rubric = "..." }``; and the rubrics."""
    points, rubric = {}, {}
    for key, value in table.items():
        if isinstance(value, dict):
            if "points" not in value or set(value) - {"points", "rubric"} or not isinstance(value.get("rubric", ""), str):
                raise ValueError(f"{path}: [written] {key}: expected a number of points or "
                                 f'{{ points = 2, rubric = "one line" }}, got {value!r}')
            rubric[key] = " ".join(value.get("rubric", "").split())
            value = value["points"]
        points[key] = value
    return _positive(points, "written", path), rubric


def load(path: Path | str = COURSE_FILE) -> Course:
    """Read and check ``course.toml``; raises ValueError naming the file, the key, what was expected and got."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{path}: the course file is missing (the workbook's root has course.toml)") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    course = data.get("course", {})
    points = _positive(data.get("points", {}), "points", path)
    unknown = sorted(set(points) - set(FUNCTIONS))
    if unknown:
        raise ValueError(f"{path}: [points] names no handout function: {', '.join(unknown)} "
                         f"(expected some of {', '.join(FUNCTIONS)})")
    points = {f: points.get(f, 0.0) for f in FUNCTIONS}
    written, rubric = _written(data.get("written", {}), path)
    limits_table = data.get("limits", {})
    known = Limits.__dataclass_fields__
    bad = sorted(set(limits_table) - set(known))
    if bad:
        raise ValueError(f"{path}: [limits] has unknown key(s) {', '.join(bad)}; expected {', '.join(known)}")
    for key, value in limits_table.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
            raise ValueError(f"{path}: [limits] {key} must be a positive number, got {value!r}")
    limits = Limits(**limits_table)
    deadline = data.get("deadline", {})
    due = due_time(deadline.get("due"), deadline.get("time_zone"), path)
    late = LatePolicy(due, float(deadline.get("grace_minutes", 0)), float(deadline.get("late_penalty_per_day", 0)),
                      float(deadline["late_max_days"]) if "late_max_days" in deadline else None)
    trial = data.get("trial", {})
    bad = sorted(set(trial) - set(TRIAL_KEYS))
    if bad or not all(isinstance(v, str) for v in trial.values()):
        raise ValueError(f"{path}: [trial] takes the strings {', '.join(TRIAL_KEYS)}, got {trial!r}")
    return Course(name=str(course.get("name", "")), name_en=str(course.get("name_en", "")),
                  assignment=str(course.get("assignment", "")), assignment_en=str(course.get("assignment_en", "")),
                  term=str(course.get("term", "")), language=str(course.get("language", "zh-TW")),
                  points=points, written=written, limits=limits, late=late,
                  public_seed=int(data.get("checks", {}).get("public_seed", 0)), trial=trial, source=path,
                  rubric=rubric)


_loaded: dict = {}


def current() -> Course:
    """The workbook's own ``course.toml`` (read once per process)."""
    if "course" not in _loaded:
        _loaded["course"] = load()
    return _loaded["course"]
