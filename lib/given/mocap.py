"""Reading the course's motion-capture C3D files (through ezc3d).

Markers come out as ``[nframes, 3]`` arrays in mm, frame axis first, with gaps
as NaN: a sample whose residual is negative, or that is exactly (0, 0, 0), is a
gap.  :func:`load_trial` is the library's reader; :func:`readc3d` and
:func:`gait_cycle` reproduce the course template's functions (``Function.py``)
with the handout's variable definitions, for students who follow the template.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from lib.given.plates import GRAVITY, channel_name, find_channel, read_plates, upward

#: The course data shipped with the workbook.
DATA_DIR = Path(__file__).resolve().parents[2] / "data"


def course_file(name: str) -> Path:
    """Path of one of the course's data files in ``data/`` (e.g. ``'walking.c3d'``)."""
    path = DATA_DIR / name
    if not path.is_file():
        available = sorted(p.name for p in DATA_DIR.glob("*.c3d"))
        raise ValueError(f"{name!r} is not in {DATA_DIR}; available: {', '.join(available) or 'none'}")
    return path


@dataclass(frozen=True)
class Trial:
    """One C3D trial.

    Attributes
    ----------
    markers : dict of str to ndarray, shape (nframes, 3)
        Marker positions in mm, global (lab) frame; gaps are NaN.
    point_rate : float
        Marker sampling rate (Hz).
    analogs : dict of str to ndarray, shape (nsamples,)
        Analog channels (force-plate forces in N, moments in N·mm) at ``analog_rate``.
    analog_rate : float
        Analog sampling rate (Hz); 0 when the file has no analog data.
    body_mass : float or None
        ``PROCESSING:Bodymass`` in kg, when the file records it.
    plate_corners : dict of int to ndarray, shape (4, 3)
        ``FORCE_PLATFORM:CORNERS`` of each plate (1-based) in mm, lab frame; empty
        when the file does not publish the plate geometry.
    plates : dict of int to ForcePlate
        The force plates (:mod:`lib.given.plates`): from ``FORCE_PLATFORM`` or from the
        channels' names as vendors write them (``Fz1``, ``FZ1``, ``Force.Fz1``, Kistler's
        eight channels); empty when the file has none.
    point_scale : float or None
        The step of the stored coordinates (``POINT:SCALE`` of an integer file, in mm, and
        in degrees for angles); None for a float file (``POINT:SCALE`` negative or absent).
    name : str
        File name, for messages and titles.
    points : dict of str to ndarray, shape (nframes, 3)
        Every point of the file (markers and model outputs), subject prefix removed.
        Without a marker set ``markers`` is this same dict.
    markerset : str
        The marker set that built ``markers`` (``''``: the file's own points).
    subject : str
        The subject's label prefix without the colon (``'Matt'`` for ``Matt:LASI``), or ``''``.
    """

    markers: dict[str, np.ndarray]
    point_rate: float
    analogs: dict[str, np.ndarray] = field(default_factory=dict)
    analog_rate: float = 0.0
    body_mass: float | None = None
    plate_corners: dict[int, np.ndarray] = field(default_factory=dict)
    name: str = ""
    points: dict[str, np.ndarray] = field(default_factory=dict)
    markerset: str = ""
    subject: str = ""
    plates: dict = field(default_factory=dict)
    point_scale: float | None = None

    @property
    def n_frames(self) -> int:
        """Number of marker frames."""
        return next(iter(self.markers.values())).shape[0] if self.markers else 0


def unique_labels(raw: list[str], count: int, prefix: str = "unnamed") -> list[str]:
    """Clean C3D labels: keep the first ``count``, drop a ``Subject:`` prefix and spaces.

    Empty labels become ``'<prefix>_<k>'`` (k = 1-based position) and repeated ones
    get ``'_2'``, ``'_3'``, ... appended, so that no point is dropped.

    Parameters
    ----------
    raw : list of str
        The LABELS parameter (may be longer than the number of points held).
    count : int
        Number of points the file holds (POINT:USED).
    prefix : str
        Stem for empty labels.

    Returns
    -------
    labels : list of str, length ``count``
    """
    if len(raw) < count:
        raw = list(raw) + [""] * (count - len(raw))
    labels, seen = [], {}
    for k, label in enumerate(raw[:count]):
        name = label.split(":")[-1].replace(" ", "").strip() or f"{prefix}_{k + 1}"
        if name in seen:
            seen[name] += 1
            name = f"{name}_{seen[name]}"
        seen.setdefault(name, 1)
        labels.append(name)
    return labels


def _read_c3d(path):
    """Open ``path`` with ezc3d; ValueError naming the file when that is not possible."""
    import ezc3d  # imported here: the rest of the library does not need it

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    with path.open("rb") as fh:
        head = fh.read(2)
    if len(head) < 2 or head[1] != 0x50:
        raise ValueError(f"{path}: not a C3D file (the header's second byte is not 0x50)")
    try:
        return ezc3d.c3d(str(path), extract_forceplat_data=False)
    except (OSError, RuntimeError, ValueError, IndexError) as exc:
        raise ValueError(f"{path}: ezc3d cannot read it ({exc})") from None


def _param(params, group: str, name: str, default=None):
    try:
        return params[group][name]["value"]
    except KeyError:
        return default


def load_trial(path, markerset=None) -> Trial:
    """Read a C3D file.

    Parameters
    ----------
    path : str or Path
    markerset : str, Path or MarkerSet, optional
        ``None``: ``markers`` holds the file's points under their own names.  A marker
        set (``'course'``, ``'plugin-gait'``, a ``.toml`` path; ``'auto'``: the first
        built-in set the file fits): ``markers`` holds the workbook's landmarks built
        by that set (:mod:`lib.given.markersets`), and ``points`` the file's points.

    Returns
    -------
    Trial
        Markers ``[nframes, 3]`` in mm (gaps NaN), analog channels, rates, body mass.

    Raises
    ------
    ValueError
        The file does not exist, is not a C3D file, or ezc3d cannot read it; the
        message names the file and the cause.  With a marker set: the markers it
        needs and the file lacks, each named once.
    """
    trial = _trial_from(_read_c3d(path), path)
    if markerset is None:
        return trial
    from lib.given import markersets

    mset = markersets.detect(trial.points) if markerset == "auto" else markersets.load(markerset)
    built = mset.build(trial.points, trial=trial.name)
    return replace(trial, markers=built, markerset=mset.name)


def _trial_from(c3d, path) -> Trial:
    """The :class:`Trial` of an opened ezc3d object."""
    params, data = c3d["parameters"], c3d["data"]
    points = np.asarray(data["points"], dtype=float)[:3]  # [3, npoints, nframes]
    labels = unique_labels(_param(params, "POINT", "LABELS", []), points.shape[1])
    residuals = np.asarray(data["meta_points"]["residuals"], dtype=float)[0]  # [npoints, nframes]
    gaps = (residuals < 0) | np.all(points == 0.0, axis=0) | np.isnan(points).any(axis=0)
    xyz = np.transpose(points, (1, 2, 0)).copy()  # [npoints, nframes, 3]
    xyz[gaps] = np.nan
    markers = dict(zip(labels, xyz))
    prefixes = [p.rstrip(":") for p in _param(params, "SUBJECTS", "LABEL_PREFIXES", []) if p.strip()]
    raw = list(_param(params, "POINT", "LABELS", []))
    found = [r.split(":")[0] for r in raw if ":" in r]
    subject = prefixes[0] if prefixes else (max(set(found), key=found.count) if found else "")

    analog = np.asarray(data["analogs"], dtype=float)
    analog = analog[0] if analog.size else np.empty((0, 0))
    analog_labels = unique_labels(_param(params, "ANALOG", "LABELS", []), analog.shape[0], "channel")
    analogs = dict(zip(analog_labels, analog))
    rate = _param(params, "ANALOG", "RATE", [0.0])
    mass = _param(params, "PROCESSING", "Bodymass")
    corners = np.asarray(_param(params, "FORCE_PLATFORM", "CORNERS", []), dtype=float)  # [3, 4, nplates]
    plates = {k + 1: corners[:, :, k].T for k in range(corners.shape[2])} if corners.ndim == 3 else {}
    scale = np.asarray(_param(params, "POINT", "SCALE", []), dtype=float).ravel()
    return Trial(
        markers=markers,
        point_rate=float(_param(params, "POINT", "RATE", [c3d["header"]["points"]["frame_rate"]])[0]),
        analogs=analogs,
        analog_rate=float(rate[0]) if len(rate) else 0.0,
        body_mass=float(mass[0]) if mass is not None and len(mass) else None,
        plate_corners=plates,
        name=Path(path).name,
        points=markers,
        subject=subject,
        plates=read_plates(params, analogs) if analogs else {},
        point_scale=float(scale[0]) if scale.size and scale[0] > 0 else None,
    )


def over_plate(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Which samples of a marker lie above a force plate (inside its corners' x-y bounds).

    Parameters
    ----------
    points : ndarray, shape (nframes, 3)
    corners : ndarray, shape (4, 3)
        From ``Trial.plate_corners`` (an axis-aligned rectangle in the lab's x-y plane).

    Returns
    -------
    inside : ndarray of bool, shape (nframes,)
        False for NaN samples.
    """
    lo, hi = corners[:, :2].min(axis=0), corners[:, :2].max(axis=0)
    xy = np.asarray(points, dtype=float)[:, :2]
    return np.all((xy >= lo) & (xy <= hi), axis=1)


# --------------------------------------------------------------------------- course template

#: The missing-sample flags of the course template's marker columns 4 and 5.
MISSING_FLAGS = (-1.0, 127.0)


def readc3d(path):
    """The course template's reader, with the handout's variable definitions.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    vicon_data : dict of str to ndarray
        Markers: ``[nframes, 5]`` = x, y, z (mm), residual, camera mask; a missing
        sample has NaN coordinates and the flags ``-1, 127``.  Analog channels
        (force plates): ``[nsamples]`` at ``analog_rate`` (``nsamples = nframes``
        when the two rates are equal, as in the course data).
    vicon_data_name : list of str
        The keys of ``vicon_data``: markers first, then analog channels.
    frame_rate : int
        Marker sampling rate (Hz).
    analog_rate : int
        Analog sampling rate (Hz).
    """
    c3d = _read_c3d(path)
    trial = _trial_from(c3d, path)
    data = c3d["data"]
    residuals = np.asarray(data["meta_points"]["residuals"], dtype=float)[0]
    masks = np.asarray(data["meta_points"]["camera_masks"], dtype=bool)  # [ncameras, npoints, nframes]
    bits = (masks * (1 << np.arange(masks.shape[0]))[:, None, None]).sum(axis=0).astype(float)
    vicon_data = {}
    for k, (name, xyz) in enumerate(trial.markers.items()):
        missing = np.isnan(xyz).any(axis=1)
        flags = np.column_stack([residuals[k], bits[k]])
        flags[missing] = MISSING_FLAGS
        vicon_data[name] = np.column_stack([xyz, flags])
    vicon_data.update(trial.analogs)
    return vicon_data, list(vicon_data), int(round(trial.point_rate)), int(round(trial.analog_rate))


def plate_contact(vicon_data, plate, BW, frame_rate, analog_rate, threshold=0.05):
    """First and last marker frame in which the vertical load of a plate exceeds ``threshold * BW * 9.81``.

    The load is ``-Fz`` in the course's files (and the template); a file whose ``Fz`` is positive
    under load is read the same way (:func:`lib.given.plates.upward`).

    Parameters
    ----------
    vicon_data : dict
        Force channels ``'Fz1'``, ``'Fz2'``, ... (from :func:`readc3d` or ``Trial.analogs``), or as
        vendors name them: ``'FZ1'``, ``'Force.Fz1'``, ``'FP1Fz'`` (:func:`lib.given.plates.channel_name`).
    plate : int
    BW : float
        Body mass in kg.
    frame_rate, analog_rate : float
        Marker and analog sampling rates (Hz).
    threshold : float, default 0.05

    Returns
    -------
    first_frame, last_frame : int
        The foot strike and the last loaded frame (0-based marker frames).

    Raises
    ------
    ValueError
        No such channel, or no sample above the threshold (the message gives
        the largest load seen).
    """
    if not BW or BW <= 0:
        raise ValueError(f"BW: expected the body mass in kg (> 0), got {BW!r}")
    key = find_channel(list(vicon_data), plate, "Fz")
    if key is None:
        channels = [k for k in vicon_data if (channel_name(k) or (0, ""))[1] == "Fz"]
        raise ValueError(f"plate {plate}: no vertical force channel (Fz{plate}, FZ{plate}, Force.Fz{plate}, "
                         f"FP{plate}Fz ...); vertical force channels: {', '.join(channels) or 'none'}")
    limit = threshold * BW * GRAVITY
    load = upward(vicon_data[key])
    above = np.flatnonzero(load > limit)
    if above.size == 0:
        raise ValueError(
            f"plate {plate}: no contact, the vertical load ({key}) never exceeds {threshold:g} x BW x {GRAVITY} "
            f"= {limit:.1f} N (largest load seen: {np.nanmax(load):.1f} N)"
        )
    return int(above[0] * frame_rate // analog_rate), int(above[-1] * frame_rate // analog_rate)


def gait_cycle(BW, vicon_data, frame_rate, analog_rate, plates=(1, 3), threshold=0.05):
    """First and last frame of a gait cycle by the course template's force-plate rule.

    On each plate of ``plates`` the heel strike is the first analog sample where
    the vertical load (``-Fz``) exceeds ``threshold * BW * 9.81``; it is mapped to the marker frame
    holding that sample.  The cycle runs from the earlier of the two strikes to
    the later one (the same foot strikes both plates; the walking direction
    decides which comes first): frames ``start_frame`` to ``end_frame``
    inclusive, 0-based.

    Parameters
    ----------
    BW : float
        Body mass in kg (the template's "body weight").
    vicon_data : dict
        From :func:`readc3d` (channels ``'Fz1'``, ``'Fz2'``, ... or as vendors name them), or ``Trial.analogs``.
    frame_rate, analog_rate : float
        Marker and analog sampling rates (Hz).
    plates : tuple of int, default (1, 3)
        The two plates struck by the same foot, in either order.
    threshold : float, default 0.05
        Fraction of body weight that counts as contact.

    Returns
    -------
    start_frame, end_frame : int

    Raises
    ------
    ValueError
        A plate's channel is missing, or the plate never reaches the threshold
        (the message gives the largest load seen).
    """
    strikes = [plate_contact(vicon_data, plate, BW, frame_rate, analog_rate, threshold)[0] for plate in plates]
    start_frame, end_frame = sorted(strikes)
    return start_frame, end_frame
