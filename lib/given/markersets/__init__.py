"""Marker sets as data: which of a file's markers (or constructions from them) are the workbook's landmarks (given).

The workbook's segment frames (the student's ``lib/segments.py``) are built from
twelve landmarks per side, named as in the course's files: ``ASI PSI TRO LFC MFC
TT SHA LMA MMA HEE FOO TOE`` (prefixed ``R``/``L``).  A marker set says where each
one comes from in a lab's file.  Each set is a TOML file in this folder:

``[markerset]``
    ``name``, ``title``, ``reference``.
``[landmarks]``
    landmark -> a *source*; the frames need all twelve.
``[points]`` (optional)
    intermediate points (joint centres, ...) -> a source, used as ``"@NAME"``.
``[segments.<segment>]``
    the landmarks the segment uses and, in words, how its frame is built.
``[model]`` (optional)
    the model outputs a processed file carries (see :mod:`lib.given.labdata`).

A *source* is

* a marker name, ``"{S}KNE"``: ``{S}`` is the side's prefix, ``R`` or ``L``;
* ``"@NAME"``: a point of ``[points]`` of the same side;
* a table of weights, ``{"@KJC" = 2, "{S}KNE" = -1}``: the weighted sum of points
  (the weights add up to 1, so the result is a point; here KNE mirrored through KJC);
* ``"harrington-hjc"``: the hip joint centre from the pelvis (Harrington et al. 2007,
  *J Biomech* 40:595), from the set's own ``ASI`` of both sides and ``@PSIS``;
* a list of sources: alternatives, the first one the file has wins.

A marker counts as present when the file has it and it is recorded in at least
one frame (PiG files keep the static-only KAD and medial markers as empty points).
Gaps stay NaN: a landmark is NaN in every frame where one of its markers is.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lib.given.anatomy import SEGMENTS, SIDES

#: The built-in sets' folder (one ``<name>.toml`` each, ``-`` written ``_`` in the file name).
FOLDER = Path(__file__).resolve().parent

#: The workbook's landmarks of one side, in the order of the segments that use them.
LANDMARKS = ("ASI", "PSI", "TRO", "LFC", "MFC", "TT", "SHA", "LMA", "MMA", "HEE", "FOO", "TOE")

HARRINGTON = "harrington-hjc"


@dataclass(frozen=True)
class MarkerSet:
    """One marker set, as read from its TOML file.

    Attributes
    ----------
    name, title, reference : str
    landmarks : dict of str to source
        The twelve :data:`LANDMARKS` -> where each comes from (see the module docstring).
    points : dict of str to source
        Intermediate points, used as ``"@NAME"``.
    segments : dict of str to dict
        ``segment -> {"landmarks": [...], "frame": "..."}``.
    model : dict
        The ``[model]`` table (empty when the set describes none).
    source : Path
        The TOML file.
    """

    name: str
    title: str
    reference: str
    landmarks: dict
    points: dict
    segments: dict
    model: dict
    source: Path

    def build(self, markers: Mapping, *, sides=SIDES, trial: str = "") -> dict[str, np.ndarray]:
        """The workbook's landmarks of a trial (see :func:`landmarks`)."""
        return landmarks(markers, self, sides=sides, trial=trial)

    def describe(self) -> str:
        """One line per landmark: ``TRO <- @HJC (HJC <- LHJC | LFEP | harrington-hjc)``, and so on."""
        lines = [f"{self.name}: {self.title}"]
        for name in LANDMARKS:
            lines.append(f"  {name:<4} <- {_text(self.landmarks[name])}")
        for name, source in self.points.items():
            lines.append(f"  @{name:<4}<- {_text(source)}")
        return "\n".join(lines)


def names() -> list[str]:
    """The built-in marker sets: ``['course', 'plugin-gait']``."""
    return sorted(p.stem.replace("_", "-") for p in FOLDER.glob("*.toml"))


def load(which) -> MarkerSet:
    """A marker set by name (a built-in one) or by the path of its TOML file.

    Raises
    ------
    ValueError
        No such set or file; or the file is not valid, naming the key and what was expected.
    """
    if isinstance(which, MarkerSet):
        return which
    path = Path(which) if str(which).endswith(".toml") else FOLDER / f"{str(which).replace('-', '_')}.toml"
    if not path.is_file():
        raise ValueError(f"marker set {str(which)!r}: no such set; built-in sets: {', '.join(names())} "
                         f"(or give the path of a .toml file)")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    head = data.get("markerset", {})
    marks, points = data.get("landmarks", {}), data.get("points", {})
    missing = [n for n in LANDMARKS if n not in marks]
    extra = sorted(set(marks) - set(LANDMARKS))
    if missing or extra:
        raise ValueError(f"{path}: [landmarks] must give exactly {', '.join(LANDMARKS)}"
                         + (f"; missing {', '.join(missing)}" if missing else "")
                         + (f"; unknown {', '.join(extra)}" if extra else ""))
    for section, table in (("landmarks", marks), ("points", points)):
        for key, source in table.items():
            _validate(source, f"{path}: [{section}] {key}", points)
    segments = data.get("segments", {})
    if sorted(segments) != sorted(SEGMENTS):
        raise ValueError(f"{path}: expected [segments.*] for {', '.join(SEGMENTS)}, got {', '.join(segments) or 'none'}")
    return MarkerSet(name=str(head.get("name", path.stem)), title=str(head.get("title", "")),
                     reference=str(head.get("reference", "")), landmarks=marks, points=points,
                     segments=segments, model=data.get("model", {}), source=path)


def _validate(source, where: str, points: Mapping) -> None:
    """ValueError naming ``where`` when ``source`` is not a source of the grammar."""
    if isinstance(source, str):
        if source.startswith("@") and source[1:] not in points:
            raise ValueError(f"{where}: {source} names no point of [points] ({', '.join(points) or 'none'})")
        return
    if isinstance(source, list):
        if not source:
            raise ValueError(f"{where}: an empty list of alternatives")
        for alternative in source:
            _validate(alternative, where, points)
        return
    if isinstance(source, dict):
        if not source or not all(isinstance(w, (int, float)) and not isinstance(w, bool) for w in source.values()):
            raise ValueError(f"{where}: a weighted sum needs numbers as weights, got {source!r}")
        if abs(sum(source.values()) - 1.0) > 1e-9:
            raise ValueError(f"{where}: the weights must add up to 1 (a point), got {sum(source.values()):g}")
        for name in source:
            _validate(name, where, points)
        return
    raise ValueError(f"{where}: expected a marker name, '@point', a table of weights or a list, got {source!r}")


def _text(source) -> str:
    """A source written out for people."""
    if isinstance(source, list):
        return " | ".join(_text(s) for s in source)
    if isinstance(source, dict):
        return " ".join(f"{w:+g}*{n}" for n, w in source.items())
    return str(source)


class _Missing(Exception):
    """Markers a source needs and the file lacks (one string per unmet need)."""

    def __init__(self, needs: list[str]):
        super().__init__(needs)
        self.needs = needs


class _Evaluator:
    """Evaluates sources of one set on one file's markers (points cached per side)."""

    def __init__(self, markerset: MarkerSet, markers: Mapping):
        self.set, self.markers, self.cache, self.busy = markerset, markers, {}, set()

    def marker(self, name: str) -> np.ndarray:
        value = self.markers.get(name)
        if value is None:
            raise _Missing([name])
        value = np.asarray(value, dtype=float)
        if value.ndim != 2 or value.shape[1] != 3:
            raise ValueError(f"marker {name}: expected shape [nframes, 3], got {list(value.shape)}")
        if np.isnan(value).all():
            raise _Missing([f"{name} (in the file, but never recorded)"])
        return value

    def point(self, name: str, side: str) -> np.ndarray:
        key = (name, side)
        if key not in self.cache:
            if key in self.busy:
                raise ValueError(f"{self.set.source}: [points] {name} refers to itself")
            self.busy.add(key)
            try:
                self.cache[key] = self.source(self.set.points[name], side)
            finally:
                self.busy.discard(key)
        return self.cache[key]

    def source(self, source, side: str) -> np.ndarray:
        if isinstance(source, list):
            needs = []
            for alternative in source:
                try:
                    return self.source(alternative, side)
                except _Missing as exc:
                    need = " + ".join(exc.needs)
                    needs.append(need.removeprefix("one of: "))
            raise _Missing(["one of: " + " | ".join(needs)])
        if isinstance(source, dict):
            terms, needs = [], []
            for name, weight in source.items():
                try:
                    terms.append(weight * self.source(name, side))
                except _Missing as exc:
                    needs += exc.needs
            if needs:
                raise _Missing(needs)
            return sum(terms[1:], terms[0])
        if source == HARRINGTON:
            return self.harrington(side)
        if source.startswith("@"):
            return self.point(source[1:], side)
        return self.marker(source.format(S=side))

    def harrington(self, side: str) -> np.ndarray:
        """Harrington et al. (2007) hip centre, in mm, from the set's ASI (both sides) and @PSIS."""
        needs, got = [], {}
        for key, source, s in (("R", self.set.landmarks["ASI"], "R"), ("L", self.set.landmarks["ASI"], "L"),
                               ("P", "@PSIS" if "PSIS" in self.set.points else {"LPSI": 0.5, "RPSI": 0.5}, side)):
            try:
                got[key] = self.source(source, s)
            except _Missing as exc:
                needs += exc.needs
        if needs:
            raise _Missing([f"the Harrington hip centre ({', '.join(needs)})"])
        return harrington_hjc(got["R"], got["L"], got["P"], side)


def harrington_hjc(rasi, lasi, psis, side) -> np.ndarray:
    """Hip joint centre by the Harrington et al. (2007) regression.

    In the pelvis frame (origin mid-ASIS; z to the right along LASI -> RASI; x
    anterior in the plane of the ASIS and ``psis``; y up), with PW the ASIS
    distance and PD the pelvis depth (mid-ASIS to ``psis``), both in mm:
    ``x = -0.24 PD - 9.9``, ``y = -0.30 PW - 10.9``, ``z = ±(0.33 PW + 7.3)``
    (+ on the right).

    Parameters
    ----------
    rasi, lasi, psis : ndarray, shape (nframes, 3)
        The ASIS markers and the posterior pelvis point (mid-PSIS or the sacrum), mm.
    side : {'R', 'L'}

    Returns
    -------
    hjc : ndarray, shape (nframes, 3)
        In the lab frame (mm); NaN where a marker is.
    """
    from lib.given.anatomy import side_prefix

    sign = 1.0 if side_prefix(side) == "R" else -1.0
    mid = (rasi + lasi) / 2
    width = np.linalg.norm(rasi - lasi, axis=1, keepdims=True)
    depth = np.linalg.norm(mid - psis, axis=1, keepdims=True)
    z = (rasi - lasi) / width
    y = np.cross(z, mid - psis)
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    x = np.cross(y, z)
    return mid + x * (-0.24 * depth - 9.9) + y * (-0.30 * width - 10.9) + z * sign * (0.33 * width + 7.3)


def landmarks(markers: Mapping, markerset="course", *, sides=SIDES, trial: str = "") -> dict[str, np.ndarray]:
    """The workbook's landmarks (``RASI``, ``LTRO``, …) of a trial, built by a marker set.

    Parameters
    ----------
    markers : mapping of str to ndarray, shape (nframes, 3)
        The file's points (``Trial.points``), subject prefix removed.
    markerset : str, Path or MarkerSet, default 'course'
    sides : sequence of {'L', 'R'}
    trial : str
        The file's name, for the message.

    Returns
    -------
    landmarks : dict of str to ndarray, shape (nframes, 3)
        ``f"{side}{landmark}"`` for every side and each of :data:`LANDMARKS`; NaN where
        a marker it is built from is missing.

    Raises
    ------
    ValueError
        The file lacks markers the set needs: each is named once, with the set and
        the landmarks that wanted it.
    """
    mset = load(markerset)
    ev = _Evaluator(mset, markers)
    out, wanted = {}, {}
    for side in sides:
        for name in LANDMARKS:
            try:
                out[f"{side}{name}"] = ev.source(mset.landmarks[name], side)
            except _Missing as exc:
                for need in exc.needs:
                    wanted.setdefault(need, []).append(f"{side}{name}")
    if wanted:
        needs = "; ".join(f"{need} (for {', '.join(dict.fromkeys(for_))})" for need, for_ in wanted.items())
        recorded = sorted(k for k, v in markers.items() if not np.isnan(np.asarray(v, float)).all())
        present = ", ".join(recorded[:60]) + (f" … ({len(recorded) - 60} more)" if len(recorded) > 60 else "")
        raise ValueError(f"{trial or 'trial'}: marker set {mset.name!r} needs {needs}; "
                         f"the file has: {present or 'no recorded points'}")
    frames = {v.shape[0] for v in out.values()}
    if len(frames) > 1:
        raise ValueError(f"{trial or 'trial'}: the markers have different numbers of frames {sorted(frames)}")
    return out


def detect(markers: Mapping) -> MarkerSet:
    """The first built-in set (course first) whose landmarks the file's markers give.

    Raises
    ------
    ValueError
        No built-in set fits; the message gives each set's missing markers.
    """
    problems = []
    for name in sorted(names(), key=lambda n: n != "course"):
        try:
            landmarks(markers, name)
        except ValueError as exc:
            problems.append(str(exc).split("; the file has")[0])
            continue
        return load(name)
    raise ValueError("no built-in marker set fits this file: " + " / ".join(problems))
