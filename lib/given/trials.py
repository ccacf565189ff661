"""Which trial the notebooks run on: the course's, or a lab's own (given).

The notebooks 02–06 read their trial from one parameters cell,
``params = trial_parameters()``.  It comes from ``course.toml``'s ``[trial]`` table,
and the environment overrides it (``HMA_TRIAL``, ``HMA_STATIC``, ``HMA_MARKERSET``),
so ``HMA_TRIAL=pig_sub_labels.c3d HMA_STATIC= HMA_MARKERSET=plugin-gait`` runs a
notebook on the Plug-in Gait trial with no edit.  A file name without a folder is
looked up in ``data/``; any other path is taken as it is (relative to the workbook).

Asserts that hold only for the course's own trial (its plates, its frames) run only
when :attr:`TrialParameters.is_course_trial` is true; the notebooks say so where they do.

Without a static trial, exercise 3's standing posture is the trial's quietest standing
window (:func:`standing_window`: every landmark within 10 mm, both feet down, for half a second),
or none: a walking frame never stands in for standing.  Notebook 06 reads its file from
``[trial] lab`` (:func:`lab_parameters`).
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
        static = _shown(self.static) if self.static else "none (a standing window of the trial, if it has one)"
        which = "the course trial" if self.is_course_trial else "not the course trial: course-only asserts skipped"
        return f"trial {_shown(self.dynamic)}, static {static}, marker set {self.markerset} ({which})"

    def load(self) -> tuple[Trial, Trial | None]:
        """The dynamic trial and the static one: the static file, else :func:`static_posture` of the
        dynamic trial (its standing window), else None (it never stands: :func:`describe_posture` says so)."""
        walk = load_trial(self.dynamic, self.markerset)
        if self.static:
            return walk, load_trial(self.static, self.markerset)
        try:
            return walk, static_posture(walk)
        except ValueError:
            return walk, None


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


#: Quiet standing: every landmark within this distance (mm) of its mean position ...
STANDING_MM = 10.0
#: ... for at least this long (s) ...
STANDING_SECONDS = 0.5
#: ... with both feet down: each heel and toe within this (mm) of its lowest height in the trial.
FEET_DOWN = 30.0


def standing_window(walk: Trial) -> tuple[int, int, float]:
    """The trial's quietest standing window: first and last frame (0-based, inclusive) and how still it is.

    A window stands when, over :data:`STANDING_SECONDS`, every landmark stays within
    :data:`STANDING_MM` of its mean position in the window (postural sway is a few mm; a step moves
    the pelvis by hundreds) and both feet are down in every frame (each ``HEE`` and ``TOE`` within
    :data:`FEET_DOWN` of its lowest height in the trial; the lab's z is up).  Of the windows that
    stand, the stillest.  Positions, not speeds: unfiltered marker noise makes speeds large while
    the subject stands still.

    Returns
    -------
    first, last : int
    spread : float
        The largest distance (mm) of a landmark from its mean position in the window.

    Raises
    ------
    ValueError
        No window stands; the message gives the stillest half second found and why it is not standing.
    """
    n = max(2, int(np.ceil(STANDING_SECONDS * walk.point_rate)))
    if walk.n_frames < n:
        raise ValueError(f"{walk.name}: {walk.n_frames} frames, shorter than the {STANDING_SECONDS:g} s "
                         "a standing window needs")
    xyz = np.stack(list(walk.markers.values()))  # [nlandmarks, nframes, 3]
    windows = np.lib.stride_tricks.sliding_window_view(xyz, n, axis=1)  # [nlandmarks, nwindows, 3, n]
    away = np.linalg.norm(windows - windows.mean(axis=3, keepdims=True), axis=2)  # [nlandmarks, nwindows, n]
    spread = np.where(np.isfinite(away).all(axis=(0, 2)), np.nan_to_num(away).max(axis=(0, 2)), np.inf)
    feet = [walk.markers[f"{s}{m}"][:, 2] for s in "LR" for m in ("HEE", "TOE") if f"{s}{m}" in walk.markers]
    down = np.all([z - np.nanmin(z) < FEET_DOWN for z in feet], axis=0) if feet else np.ones(walk.n_frames, bool)
    standing = np.lib.stride_tricks.sliding_window_view(down, n).all(axis=1)
    quiet = np.where(standing, spread, np.inf)
    k = int(np.argmin(quiet))
    if not np.isfinite(quiet[k]) or quiet[k] > STANDING_MM:
        j = int(np.argmin(spread))
        feet_said = "both feet down" if standing[j] else "a foot off the floor"
        raise ValueError(
            f"{walk.name}: no standing window: in the stillest {STANDING_SECONDS:g} s (frames {j}-{j + n - 1}) a "
            f"landmark moves {spread[j]:.0f} mm from its mean position, with {feet_said} (standing: every landmark "
            f"within {STANDING_MM:g} mm, both feet down)")
    return k, k + n - 1, float(quiet[k])


def static_posture(walk: Trial) -> Trial:
    """A stand-in for a missing static trial: the frames of the trial's :func:`standing_window`.

    Offsets removed with it are the change from that standing posture (the lab's static trial
    would be the reference it is meant to be); the returned trial's name says which frames.

    Raises
    ------
    ValueError
        The trial never stands (the message says why): exercise 3 then needs a static trial.
    """
    first, last, _ = standing_window(walk)
    return Trial(markers={n: m[first:last + 1].copy() for n, m in walk.markers.items()}, point_rate=walk.point_rate,
                 name=f"{walk.name} frames {first}-{last}", markerset=walk.markerset, subject=walk.subject)


def describe_posture(walk: Trial, static: Trial | None) -> str:
    """One line: what exercise 3 removes the offset of (the static trial, a standing window, or nothing)."""
    if static is not None and not static.name.startswith(f"{walk.name} frames "):
        return f"static trial {static.name}: {static.n_frames} frame(s)"
    try:
        first, last, spread = standing_window(walk)
    except ValueError as exc:
        return (f"no static trial, and {exc.args[0].split(': ', 1)[1]}: exercise 3 removes no offset here "
                "(Rs = I for every joint); give the lab's static trial as [trial] static in course.toml")
    return (f"no static trial: {walk.name} stands still in frames {first}-{last} "
            f"({(last - first + 1) / walk.point_rate:.2f} s, every landmark within {spread:.1f} mm of its mean "
            "position, both feet down): their mean posture stands in for the static trial")


#: The static joint matrices when there is no standing posture: nothing is removed.
NO_OFFSET = {"hip": np.eye(3), "knee": np.eye(3), "ankle": np.eye(3)}


#: Notebook 06's sample when the trial holds no model outputs: Plug-in Gait, in data/.
LAB_SAMPLE = ("pig_sub_labels.c3d", "plugin-gait")

#: Environment variables that override ``course.toml [trial] lab`` and ``lab_markerset``.
LAB_ENVIRONMENT = {"lab": "HMA_LAB_FILE", "lab_markerset": "HMA_LAB_MARKERSET"}


def lab_parameters(environ: Mapping | None = None, table: Mapping | None = None) -> TrialParameters:
    """Notebook 06's file: a lab's processed trial (model outputs beside the markers), from ``course.toml``.

    ``[trial] lab`` names it (``'auto'`` or absent: the ``[trial] dynamic`` file when it holds a
    model's joint angles, else the Plug-in Gait sample :data:`LAB_SAMPLE`), ``lab_markerset`` its
    marker set (default: ``[trial] markerset`` for the dynamic file, ``plugin-gait`` for the sample);
    ``HMA_LAB_FILE`` and ``HMA_LAB_MARKERSET`` override them.  There is no static trial.
    """
    from lib.given import course, labdata, markersets

    environ = os.environ if environ is None else environ
    table = dict(course.current().trial if table is None else table)
    for key, variable in LAB_ENVIRONMENT.items():
        if variable in environ:
            table[key] = environ[variable]
    lab = str(table.get("lab", "auto")).strip() or "auto"
    markerset = str(table.get("lab_markerset", "")).strip()
    if lab == "auto":
        trial = trial_parameters(environ, table)
        name = markerset or trial.markerset
        points = load_trial(trial.dynamic).points
        mset = markersets.detect(points) if name == "auto" else markersets.load(name)
        if mset.model and labdata.model_outputs(points, mset):
            return TrialParameters(dynamic=trial.dynamic, static=None, markerset=mset.name)
        lab, markerset = LAB_SAMPLE[0], markerset or LAB_SAMPLE[1]
    name = markerset or "auto"
    if name != "auto":
        markersets.load(name)
    return TrialParameters(dynamic=_resolve(lab, "lab"), static=None, markerset=name)
