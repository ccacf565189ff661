"""Force plates of a C3D file, however the lab's software named them (given).

A plate is found in one of two ways, the first that the file supports:

1. ``FORCE_PLATFORM`` parameters (the C3D standard): ``USED`` plates, each with its
   ``TYPE``, the analog channels it uses (``CHANNEL``, 1-based indices into
   ``ANALOG:LABELS``), its ``CORNERS`` and, for type 4, its ``CAL_MATRIX``.  The
   channels' own names do not matter then (``Channel 1`` … is fine).
2. The analog channels' names, as vendors write them: ``Fz1`` (the course's files),
   ``FZ1`` (AMTI), ``Force.Fz1`` and ``Moment.Mx1`` (Vicon Nexus), ``FP1Fz``,
   ``ForcePlate1.Fz``, and Kistler's eight raw channels ``Fx12 Fx34 Fy14 Fy23 Fz1 Fz2 Fz3 Fz4``
   (a plate each time all eight appear).  Corners come from ``FORCE_PLATFORM:CORNERS``
   when the file has them.

The plate's **vertical load** is in N and positive under load whatever the file's sign
convention: the course's files and most others record ``Fz < 0`` under load (the
plate's z points down), some ``Fz > 0``; the sign is the one of the channel's largest
excursion.  Kistler's vertical force is the sum of its four ``Fz`` sensors; a type-4
plate's is row 3 of its calibration matrix times its six channels.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

#: The channels of a plate, by FORCE_PLATFORM:TYPE (type 1 gives the centre of pressure, not moments).
TYPE_COMPONENTS = {1: ("Fx", "Fy", "Fz", "Px", "Py", "Mz"), 2: ("Fx", "Fy", "Fz", "Mx", "My", "Mz"),
                   3: ("Fx12", "Fx34", "Fy14", "Fy23", "Fz1", "Fz2", "Fz3", "Fz4"),
                   4: ("Fx", "Fy", "Fz", "Mx", "My", "Mz")}
KISTLER = TYPE_COMPONENTS[3]

#: Below this the plate is unloaded when the file records no body mass (N); with one: 5 % of body weight.
UNLOADED_NEWTONS = 20.0
GRAVITY = 9.81  # m/s², as in the course template

_SEP = r"[._:\-]?"
_PREFIX = r"(?:force|moment|forceplate|plate|fp)?"
_PLATE_FIRST = re.compile(rf"^(?:forceplate|plate|fp|force){_SEP}(?P<n>\d+){_SEP}(?P<c>[fm][xyz])$")
_COMPONENT_FIRST = re.compile(rf"^{_PREFIX}{_SEP}(?P<c>[fm][xyz]){_SEP}(?P<n>\d*)$")
_KISTLER = re.compile(rf"^(?:{_PREFIX}{_SEP}\d*{_SEP})?(?P<c>fx12|fx34|fy14|fy23|fz[1-4])(?:_\d+)?$")


@dataclass(frozen=True)
class ForcePlate:
    """One force plate of a trial.

    Attributes
    ----------
    number : int
        1-based, as the file numbers it.
    channels : dict of str to str
        Component (``'Fz'``, ``'Mx'`` …; Kistler: ``'Fz1'`` … ``'Fy23'``) -> the analog channel's label.
    load : ndarray, shape (nsamples,)
        The vertical force in N at the analog rate, positive under load (see the module docstring).
    corners : ndarray, shape (4, 3), or None
        ``FORCE_PLATFORM:CORNERS`` in mm, lab frame; None when the file does not publish them.
    found_by : str
        ``'FORCE_PLATFORM'`` or ``'channel names'``.
    """

    number: int
    channels: dict
    load: np.ndarray
    corners: np.ndarray | None
    found_by: str

    def describe(self) -> str:
        """One line: the plate, its vertical channel(s), where it is."""
        vertical = "+".join(v for k, v in self.channels.items() if k.startswith("Fz"))
        where = "corners known" if self.corners is not None else "no corners in the file"
        return f"plate {self.number}: vertical {vertical} (found by {self.found_by}; {where})"


def channel_name(label: str) -> tuple[int, str] | None:
    """``(plate, component)`` of a force channel's label as vendors write it, else None.

    ``'Force.Fz1'`` -> ``(1, 'Fz')``; ``'FZ2'`` -> ``(2, 'Fz')``; ``'FP1Mx'`` -> ``(1, 'Mx')``; ``'Fz'`` -> ``(1, 'Fz')``.
    Kistler's raw sensor names (``Fz1`` … ``Fz4`` with ``Fx12`` …) are :func:`kistler_groups`'.
    """
    key = re.sub(r"[\s\[\]()]", "", str(label)).lower()
    for pattern in (_PLATE_FIRST, _COMPONENT_FIRST):
        m = pattern.match(key)
        if m:
            return int(m.group("n") or 1), m.group("c").capitalize()
    return None


def kistler_groups(labels: Sequence[str]) -> list[dict]:
    """Kistler's raw channels, a plate each time all eight names appear (in the labels' order)."""
    groups, current = [], {}
    for label in labels:
        m = _KISTLER.match(re.sub(r"[\s\[\]()]", "", str(label)).lower())
        if not m:
            continue
        name = KISTLER[[k.lower() for k in KISTLER].index(m.group("c"))]
        if name in current:
            current = {}
        current[name] = label
        if len(current) == len(KISTLER):
            groups.append({k: current[k] for k in KISTLER})
            current = {}
    return groups


def force_channels(labels: Sequence[str]) -> dict[int, dict[str, str]]:
    """Plate number -> {component: label} from the channels' names alone (see the module docstring)."""
    labels = list(labels)
    kistler = kistler_groups(labels)
    if kistler:  # all eight raw names: their Fz1 ... Fz4 are sensors, not plates
        return {k + 1: g for k, g in enumerate(kistler)}
    plates: dict[int, dict[str, str]] = {}
    for label in labels:
        parsed = channel_name(label)
        if parsed:
            plates.setdefault(parsed[0], {}).setdefault(parsed[1], label)
    return {n: c for n, c in sorted(plates.items()) if "Fz" in c}


def find_channel(names: Sequence[str], plate: int, component: str = "Fz") -> str | None:
    """The label among ``names`` of one plate's component (``'Fz1'``, ``'Force.Fz1'``, ``'FZ1'`` …), else None."""
    return force_channels(names).get(plate, {}).get(component)


def _vertical(channels: Mapping[str, str], analogs: Mapping[str, np.ndarray], calibration=None) -> np.ndarray:
    if "Fz1" in channels and "Fx12" in channels:  # Kistler: four vertical sensors
        fz = sum(np.asarray(analogs[channels[f"Fz{k}"]], dtype=float) for k in range(1, 5))
    elif calibration is not None:
        six = np.stack([np.asarray(analogs[channels[c]], dtype=float) for c in TYPE_COMPONENTS[4]])
        fz = np.asarray(calibration, dtype=float)[2] @ six
    else:
        fz = np.asarray(analogs[channels["Fz"]], dtype=float)
    return upward(fz)


def upward(fz: np.ndarray) -> np.ndarray:
    """``fz`` with the sign that makes the load positive: the sign of its largest excursion from 0."""
    fz = np.asarray(fz, dtype=float)
    if not np.isfinite(fz).any():
        return fz
    return -fz if abs(np.nanmin(fz)) >= abs(np.nanmax(fz)) else fz


def _param(params, group, name, dtype=float) -> np.ndarray:
    """A parameter's value as an array (empty when the file does not have it)."""
    try:
        value = params[group][name]["value"]
    except KeyError:
        return np.empty(0, dtype=dtype)
    return np.asarray(value if value is not None else [], dtype=dtype)


def read_plates(params: Mapping, analogs: Mapping[str, np.ndarray]) -> dict[int, ForcePlate]:
    """The plates of a file: from ``FORCE_PLATFORM`` when it lists its channels, else from the channels' names.

    Parameters
    ----------
    params : mapping
        The file's parameters (ezc3d's ``c3d['parameters']``).
    analogs : mapping of str to ndarray, shape (nsamples,)
        The analog channels in the order of ``ANALOG:LABELS`` (labels made unique by the reader).
    """
    labels = list(analogs)
    corners = _param(params, "FORCE_PLATFORM", "CORNERS")  # [3, 4, nplates]
    corner_of = {k + 1: corners[:, :, k].T for k in range(corners.shape[2])} if corners.ndim == 3 else {}
    used = _param(params, "FORCE_PLATFORM", "USED", int).ravel()
    used = int(used[0]) if used.size else 0
    channel = _param(params, "FORCE_PLATFORM", "CHANNEL", int)
    if channel.ndim == 1 and used == 1:
        channel = channel[:, np.newaxis]
    types = _param(params, "FORCE_PLATFORM", "TYPE", int).ravel()
    calibration = _param(params, "FORCE_PLATFORM", "CAL_MATRIX")
    plates = {}
    if channel.ndim == 2 and channel.shape[1] >= used > 0:
        for k in range(used):
            kind = int(types[k]) if k < types.size else 2
            names = TYPE_COMPONENTS.get(kind, TYPE_COMPONENTS[2])
            index = channel[:len(names), k]
            if index.size < len(names) or index.min() < 1 or index.max() > len(labels):
                plates = {}
                break  # CHANNEL does not fit the analog channels: fall back to the names
            chans = {c: labels[i - 1] for c, i in zip(names, index)}
            cal = (calibration[:, :, k] if kind == 4 and calibration.ndim == 3 and calibration.shape[:2] == (6, 6)
                   and calibration.shape[2] > k else None)
            plates[k + 1] = ForcePlate(k + 1, chans, _vertical(chans, analogs, cal), corner_of.get(k + 1),
                                       "FORCE_PLATFORM")
    if plates:
        return plates
    return {n: ForcePlate(n, chans, _vertical(chans, analogs), corner_of.get(n), "channel names")
            for n, chans in force_channels(labels).items()}


def unloaded_limit(body_mass: float | None, share: float = 0.05) -> tuple[float, str]:
    """The load (N) above which a plate counts as loaded, and the rule in words.

    ``share`` of body weight when the body mass is known (the course template's 5 %), else
    :data:`UNLOADED_NEWTONS`.
    """
    if body_mass and body_mass > 0:
        limit = share * body_mass * GRAVITY
        return limit, f"{share:.0%} of body weight ({body_mass:g} kg): {limit:.1f} N"
    return UNLOADED_NEWTONS, (f"{UNLOADED_NEWTONS:g} N (the file records no body mass; with one: {share:.0%} of "
                              "body weight)")


def loaded_frames(load: np.ndarray, limit: float, point_rate: float, analog_rate: float) -> tuple[int, int] | None:
    """First and last marker frame (0-based) holding an analog sample with ``load > limit``; None if none does."""
    above = np.flatnonzero(np.asarray(load, dtype=float) > limit)
    if above.size == 0:
        return None
    return int(above[0] * point_rate // analog_rate), int(above[-1] * point_rate // analog_rate)
