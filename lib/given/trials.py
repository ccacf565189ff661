"""Which trial the notebooks run on: the course's, or a lab's own (given).

The notebooks 02–06 read their trial from one parameters cell,
``params = trial_parameters()``.  It comes from ``course.toml``'s ``[trial]`` table,
and the environment overrides it (``HMA_TRIAL``, ``HMA_STATIC``, ``HMA_MARKERSET``),
so ``HMA_TRIAL=pig_sub_labels.c3d HMA_STATIC= HMA_MARKERSET=plugin-gait`` runs a
notebook on the Plug-in Gait trial with no edit.  A file name without a folder is
looked up in ``data/``; any other path is taken as it is (relative to the workbook).

Asserts that hold only for the course's own trial (its plates, its frames) run only
when :attr:`TrialParameters.is_course_trial` is true; the notebooks say so where they do.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lib.given.mocap import DATA_DIR, Trial, load_trial

ROOT = DATA_DIR.parent

#: The course's own trial: (dynamic, static, marker set).
COURSE_TRIAL = ("walking.c3d", "subcali.c3d", "course")

#: Environment variables that override ``course.toml [trial]``.
ENVIRONMENT = {"dynamic": "HMA_TRIAL", "static": "HMA_STATIC", "markerset": "HMA_MARKERSET"}


@dataclass(frozen=True)
class TrialParameters:
    """The trial a notebook runs on.

    Attributes
    ----------
    dynamic : Path
        The movement trial (C3D).
    static : Path or None
        The static standing trial; None when there is none (see :func:`static_posture`).
    markerset : str
        The marker set that names the landmarks (:mod:`lib.given.markersets`).
    """

    dynamic: Path
    static: Path | None
    markerset: str

    @property
    def is_course_trial(self) -> bool:
        """True for the course's own data (``walking.c3d``, ``subcali.c3d``, the course's markers)."""
        return (self.dynamic == DATA_DIR / COURSE_TRIAL[0] and self.static == DATA_DIR / COURSE_TRIAL[1]
                and self.markerset == COURSE_TRIAL[2])

    def describe(self) -> str:
        """One line: the files and the set, and whether this is the course's trial."""
        static = _shown(self.static) if self.static else "none (a frame of the trial stands in)"
        which = "the course trial" if self.is_course_trial else "not the course trial: course-only asserts skipped"
        return f"trial {_shown(self.dynamic)}, static {static}, marker set {self.markerset} ({which})"

    def load(self) -> tuple[Trial, Trial]:
        """The dynamic trial and the static one (or :func:`static_posture` of the dynamic one)."""
        walk = load_trial(self.dynamic, self.markerset)
        static = load_trial(self.static, self.markerset) if self.static else static_posture(walk)
        return walk, static


def _shown(path: Path) -> str:
    """A path as a student would type it: a name for data/, else relative to the workbook."""
    if path.parent == DATA_DIR:
        return path.name
    try:
        return path.relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)


def _resolve(value: str, key: str) -> Path:
    path = Path(value)
    if len(path.parts) == 1:
        path = DATA_DIR / path
    elif not path.is_absolute():
        path = ROOT / path
    if not path.is_file():
        available = ", ".join(sorted(p.name for p in DATA_DIR.glob("*.c3d")))
        raise ValueError(f"trial {key}: no file {value!r} (looked for {path}); data/ has {available}")
    return path


def trial_parameters(environ: Mapping | None = None, table: Mapping | None = None) -> TrialParameters:
    """The trial from ``course.toml [trial]``, with the environment's overrides.

    Parameters
    ----------
    environ : mapping, optional
        Default ``os.environ``; ``HMA_TRIAL``, ``HMA_STATIC`` (empty: no static
        trial), ``HMA_MARKERSET``.
    table : mapping, optional
        Default: ``course.toml``'s ``[trial]`` (keys ``dynamic``, ``static``, ``markerset``).

    Raises
    ------
    ValueError
        A file does not exist or the marker set is unknown; the message names the key.
    """
    from lib.given import course, markersets

    environ = os.environ if environ is None else environ
    table = course.current().trial if table is None else table
    values = dict(zip(("dynamic", "static", "markerset"), COURSE_TRIAL)) | dict(table)
    for key, variable in ENVIRONMENT.items():
        if variable in environ:
            values[key] = environ[variable]
    static = str(values["static"]).strip()
    name = str(values["markerset"]).strip() or "auto"
    if name != "auto":
        markersets.load(name)  # an unknown set fails here, with the sets there are
    return TrialParameters(dynamic=_resolve(str(values["dynamic"]), "dynamic"),
                           static=_resolve(static, "static") if static and static.lower() != "none" else None,
                           markerset=name)


def static_posture(walk: Trial) -> Trial:
    """A one-frame stand-in for a static trial: the dynamic trial's first frame with every landmark.

    A lab's processed trial often comes without its static trial.  Offsets removed
    with this frame are the change from that frame, not from anatomical neutral;
    the trial's name says which frame it is.

    Raises
    ------
    ValueError
        No frame has every landmark.
    """
    complete = np.all([np.isfinite(m).all(axis=1) for m in walk.markers.values()], axis=0)
    if not complete.any():
        raise ValueError(f"{walk.name}: no frame has every landmark, so no frame can stand in for a static trial")
    k = int(np.flatnonzero(complete)[0])
    return Trial(markers={n: m[k:k + 1].copy() for n, m in walk.markers.items()}, point_rate=walk.point_rate,
                 name=f"{walk.name} frame {k}", markerset=walk.markerset, subject=walk.subject)
