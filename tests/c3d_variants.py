"""C3D files as other labs' software writes them, made with ezc3d from the course's files (no binary committed).

Each builder reads a course file, changes what another lab's file would have differently, and writes the
copy (ezc3d writes float C3D: ``POINT:SCALE`` negative).  ``python -m tests.c3d_variants OUT`` writes them
all into the folder ``OUT``, e.g. to run the notebooks on one (``[trial] dynamic = "OUT/vicon_cgm.c3d"``).

``vicon_cgm``
    A pyCGM2/Vicon walking trial: the Plug-in Gait sample (frames 30-300 of it) with one force plate (its second, struck by the
    left foot) whose channels are named as Vicon Nexus names them (``Force.Fx1`` … ``Moment.Mz1``), a body
    mass, float storage, and two more models beside PiG's unsuffixed outputs: ``_CGM_2.4`` with its own
    segment axes (its tibia turned 20° about its long axis, so its knee rotation differs by 20°) and
    ``_PyCGM1`` (angles only, the same as PiG's).
``amti_names``, ``kistler_names``, ``plates_by_parameters``, ``no_plates``
    The course's ``walking.c3d`` with its plates' channels named ``FZ1`` (AMTI), as Kistler's eight raw
    channels per plate, as ``Channel 1`` … with only ``FORCE_PLATFORM`` saying which is which, or no plates.
"""

from __future__ import annotations

import sys
from pathlib import Path

import ezc3d
import numpy as np

from lib.given.mocap import course_file

#: The tibia of ``_CGM_2.4`` turned about its long axis (proximal axis) by this, in degrees.
CGM24_TIBIA_TURN = 20.0
CGM24, PYCGM1 = "_CGM_2.4", "_PyCGM1"
BODY_MASS = 71.0


def _read(name: str):
    return ezc3d.c3d(str(course_file(name)))


def _set_analogs(c3d, labels: list[str], rows: np.ndarray, units: list[str] | None = None) -> None:
    """Replace the analog channels (the parameters that go with them, too)."""
    n = len(labels)
    c3d["data"]["analogs"] = np.asarray(rows, dtype=float)[np.newaxis]
    analog = c3d["parameters"]["ANALOG"]
    analog["LABELS"]["value"] = list(labels)
    analog["DESCRIPTIONS"]["value"] = [""] * n
    analog["SCALE"]["value"] = [1.0] * n
    analog["OFFSET"]["value"] = [0] * n
    analog["UNITS"]["value"] = units or ["N"] * n
    for key in ("GAIN",):
        if key in analog:
            analog[key]["value"] = [0] * n


def _set_plates(c3d, channel: np.ndarray | None, corners: np.ndarray | None, types=None) -> None:
    """FORCE_PLATFORM: ``channel`` [nchannels, nplates] (1-based), ``corners`` [3, 4, nplates]; None: none."""
    fp = c3d["parameters"]["FORCE_PLATFORM"]
    used = 0 if channel is None else channel.shape[1]
    fp["USED"]["value"] = [used]
    fp["CHANNEL"]["value"] = np.zeros((6, 0), int) if channel is None else channel
    fp["TYPE"]["value"] = [] if channel is None else list(types or [2] * used)
    fp["CORNERS"]["value"] = np.zeros((3, 4, 0)) if corners is None else corners
    origin = np.zeros((3, used))
    if "ORIGIN" in fp and channel is not None and np.asarray(fp["ORIGIN"]["value"]).shape[-1] >= used:
        origin = np.asarray(fp["ORIGIN"]["value"])[:, :used]
    fp["ORIGIN"]["value"] = origin


def _add_points(c3d, labels: list[str], xyz: list[np.ndarray]) -> None:
    """Append points (each [nframes, 3], NaN = a gap) after the file's own."""
    points = np.asarray(c3d["data"]["points"], dtype=float)
    new = np.ones((4, len(labels), points.shape[2]))
    new[:3] = np.transpose(np.stack(xyz), (2, 0, 1))
    gaps = ~np.isfinite(new[:3]).all(axis=0)
    new[:3][:, gaps] = 0.0
    residuals = np.asarray(c3d["data"]["meta_points"]["residuals"], dtype=float)
    masks = np.asarray(c3d["data"]["meta_points"]["camera_masks"], dtype=bool)
    res_new = np.zeros((1, len(labels), points.shape[2]))
    res_new[0][gaps] = -1.0
    c3d["data"]["points"] = np.concatenate([points, new], axis=1)
    c3d["data"]["meta_points"] = {
        "residuals": np.concatenate([residuals, res_new], axis=1),
        "camera_masks": np.concatenate([masks, np.zeros((masks.shape[0], len(labels), points.shape[2]), bool)],
                                       axis=1)}
    point = c3d["parameters"]["POINT"]
    point["LABELS"]["value"] = list(point["LABELS"]["value"]) + labels
    point["DESCRIPTIONS"]["value"] = list(point["DESCRIPTIONS"]["value"]) + [""] * len(labels)


def _point(c3d, label: str) -> np.ndarray:
    labels = list(c3d["parameters"]["POINT"]["LABELS"]["value"])
    k = labels.index(label)
    xyz = np.asarray(c3d["data"]["points"], dtype=float)[:3, k].T.copy()
    gaps = np.asarray(c3d["data"]["meta_points"]["residuals"])[0, k] < 0
    xyz[gaps | (xyz == 0).all(axis=1)] = np.nan
    return xyz


def _turn(axis: np.ndarray, vector: np.ndarray, degrees: float) -> np.ndarray:
    """``vector`` turned about the unit ``axis`` by ``degrees`` (Rodrigues), frame by frame."""
    k = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    t = np.radians(degrees)
    return (vector * np.cos(t) + np.cross(k, vector) * np.sin(t)
            + k * np.einsum("ni,ni->n", k, vector)[:, None] * (1 - np.cos(t)))


def _cut(c3d, first: int, last: int) -> None:
    """Keep marker frames ``first`` to ``last`` (inclusive) and the analog samples that go with them."""
    per_frame = int(round(float(c3d["parameters"]["ANALOG"]["RATE"]["value"][0])
                          / float(c3d["parameters"]["POINT"]["RATE"]["value"][0])))
    c3d["data"]["points"] = np.asarray(c3d["data"]["points"])[:, :, first:last + 1]
    c3d["data"]["meta_points"] = {k: np.asarray(v)[:, :, first:last + 1] for k, v in c3d["data"]["meta_points"].items()}
    c3d["data"]["analogs"] = np.asarray(c3d["data"]["analogs"])[:, :, first * per_frame:(last + 1) * per_frame]


def vicon_cgm(path: Path) -> Path:
    """The pyCGM2/Vicon trial (see the module docstring)."""
    c3d = _read("pig_sub_labels.c3d")
    _cut(c3d, 30, 300)  # not the sample's own frames: another trial's counts, cycle and percentages
    prefix = "Matt:"
    analogs = np.asarray(c3d["data"]["analogs"], dtype=float)[0]
    old = list(c3d["parameters"]["ANALOG"]["LABELS"]["value"])
    second = [old.index(n) for n in ("FX2", "FY2", "FZ2", "MX2", "MY2", "MZ2")]
    names = ["Force.Fx1", "Force.Fy1", "Force.Fz1", "Moment.Mx1", "Moment.My1", "Moment.Mz1"]
    _set_analogs(c3d, names, analogs[second], units=["N"] * 3 + ["Nmm"] * 3)
    corners = np.asarray(c3d["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"], dtype=float)[:, :, 1:2]
    _set_plates(c3d, np.arange(1, 7)[:, None], corners)
    c3d.add_parameter("PROCESSING", "Bodymass", [BODY_MASS])
    labels, xyz = [], []
    # _CGM_2.4: PiG's axes, the tibia turned about its proximal axis; its knee rotation follows
    for side in "LR":
        origin = _point(c3d, f"{prefix}{side}TIO")
        up = _point(c3d, f"{prefix}{side}TIP") - origin
        for axis in "AL":
            v = _point(c3d, f"{prefix}{side}TI{axis}") - origin
            labels.append(f"{prefix}{side}TI{axis}{CGM24}")
            xyz.append(origin + _turn(up, v, CGM24_TIBIA_TURN))
        for axis in "OP":
            labels.append(f"{prefix}{side}TI{axis}{CGM24}")
            xyz.append(_point(c3d, f"{prefix}{side}TI{axis}"))
        for stem in ("FE", "FO"):
            for axis in "OALP":
                labels.append(f"{prefix}{side}{stem}{axis}{CGM24}")
                xyz.append(_point(c3d, f"{prefix}{side}{stem}{axis}"))
    for axis in "OALP":
        labels.append(f"{prefix}PEL{axis}{CGM24}")
        xyz.append(_point(c3d, f"{prefix}PEL{axis}"))
    for side, turn in (("L", -CGM24_TIBIA_TURN), ("R", CGM24_TIBIA_TURN)):  # internal rotation positive, both sides
        for joint in ("Hip", "Knee", "Ankle"):
            angles = _point(c3d, f"{prefix}{side}{joint}Angles")
            labels.append(f"{prefix}{side}{joint}Angles{PYCGM1}")
            xyz.append(angles.copy())
            if joint == "Knee":
                angles = angles + [0.0, 0.0, turn]
            if joint != "Ankle":  # its ankle would follow the turned tibia too: left out, as a file may
                labels.append(f"{prefix}{side}{joint}Angles{CGM24}")
                xyz.append(angles)
    _add_points(c3d, labels, xyz)
    c3d.write(str(path))
    return path


def _walking_with(path: Path, labels: list[str], rows: np.ndarray, channel=None, corners="keep", types=None):
    c3d = _read("walking.c3d")
    _set_analogs(c3d, labels, rows)
    if isinstance(corners, str):
        corners = np.asarray(c3d["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"], dtype=float)
    if channel is None and corners is not None:
        fp = c3d["parameters"]["FORCE_PLATFORM"]
        fp["USED"]["value"] = [0]  # no CHANNEL to go by: the names must do
        fp["CHANNEL"]["value"] = np.zeros((6, 0), int)
        fp["CORNERS"]["value"] = corners
    else:
        _set_plates(c3d, channel, corners, types)
    c3d.write(str(path))
    return path


def _walking_forces() -> np.ndarray:
    return np.asarray(_read("walking.c3d")["data"]["analogs"], dtype=float)[0]  # Fx1 … Mz1, Fx2 … Mz2


def amti_names(path: Path) -> Path:
    """``walking.c3d`` with AMTI's upper-case names (``FX1`` … ``MZ2``) and no FORCE_PLATFORM:CHANNEL."""
    names = [f"{c}{n}" for n in (1, 2) for c in ("FX", "FY", "FZ", "MX", "MY", "MZ")]
    return _walking_with(path, names, _walking_forces())


def kistler_names(path: Path) -> Path:
    """``walking.c3d`` with Kistler's eight raw channels per plate (the vertical force split over four sensors)."""
    forces = _walking_forces()
    rows, names = [], []
    for plate in range(2):
        fx, fy, fz = forces[6 * plate:6 * plate + 3]
        rows += [fx / 2, fx / 2, fy / 2, fy / 2, fz / 4, fz / 4, fz / 4, fz / 4]
        names += ["Fx12", "Fx34", "Fy14", "Fy23", "Fz1", "Fz2", "Fz3", "Fz4"]  # the same names for both plates
    return _walking_with(path, names, np.stack(rows))


def plates_by_parameters(path: Path, flip: bool = False) -> Path:
    """``walking.c3d`` with channels named ``Channel 1`` …, in another order, that only FORCE_PLATFORM maps;
    ``flip``: Fz positive under load (the other sign convention)."""
    forces = _walking_forces()
    order = [6, 7, 8, 9, 10, 11, 0, 1, 2, 3, 4, 5]  # plate 2's channels first
    rows = forces[order] * (-1.0 if flip else 1.0)
    channel = np.array([[order.index(k) + 1 for k in range(6 * p, 6 * p + 6)] for p in range(2)]).T
    return _walking_with(path, [f"Channel {k}" for k in range(1, 13)], rows, channel=channel)


def no_plates(path: Path) -> Path:
    """``walking.c3d`` with no analog channels and no FORCE_PLATFORM entries."""
    c3d = _read("walking.c3d")
    _set_analogs(c3d, [], np.zeros((0, np.asarray(c3d["data"]["analogs"]).shape[2])))
    _set_plates(c3d, None, None)
    c3d.write(str(path))
    return path


BUILDERS = {"vicon_cgm": vicon_cgm, "amti_names": amti_names, "kistler_names": kistler_names,
            "plates_by_parameters": plates_by_parameters, "no_plates": no_plates}


def main(argv=None) -> int:
    out = Path((argv or sys.argv[1:] or ["build/c3d_variants"])[0])
    out.mkdir(parents=True, exist_ok=True)
    for name, build in BUILDERS.items():
        print(build(out / f"{name}.c3d"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
