"""Tests of lib.given.mocap on the course's C3D files and on synthetic ones written with ezc3d."""

from __future__ import annotations

import ezc3d
import numpy as np
import pytest

from lib.given.mocap import MISSING_FLAGS, course_file, gait_cycle, load_trial, plate_contact, readc3d, unique_labels
from lib.given.plates import KISTLER, channel_name
from tests import c3d_variants


@pytest.mark.parametrize(
    "name, frames, markers, mass, channels",
    [("subcali.c3d", 1, 28, 73.5, 0), ("walking.c3d", 159, 28, 73.5, 12), ("walking_3fp.c3d", 168, 52, None, 19)],
)
def test_course_files(name, frames, markers, mass, channels):
    trial = load_trial(course_file(name))
    assert trial.n_frames == frames and len(trial.markers) == markers
    assert trial.point_rate == 120.0 and trial.body_mass == mass and trial.name == name
    assert len(trial.analogs) == channels
    if channels:
        assert trial.analog_rate == 120.0 and all(v.shape == (frames,) for v in trial.analogs.values())
    assert all(v.shape == (frames, 3) and np.isfinite(v).all() for v in trial.markers.values())
    assert {"RASI", "LASI", "RTRO", "LHEE"} <= trial.markers.keys()


def test_readc3d_matches_the_handout():
    vicon_data, names, frame_rate, analog_rate = readc3d(course_file("walking.c3d"))
    assert isinstance(frame_rate, int) and isinstance(analog_rate, int) and frame_rate == analog_rate == 120
    assert names == list(vicon_data) and names[0] == "RASI" and names[-1] == "Mz2"
    assert vicon_data["RASI"].shape == (159, 5) and vicon_data["Fz1"].shape == (159,)
    trial = load_trial(course_file("walking.c3d"))
    np.testing.assert_array_equal(vicon_data["LTOE"][:, :3], trial.markers["LTOE"])


def test_gait_cycle_of_walking_3fp():
    """Subject B strikes plates 3, 2, 1: the cycle of the foot on plates 3 and 1."""
    vicon_data, _, frame_rate, analog_rate = readc3d(course_file("walking_3fp.c3d"))
    start, end = gait_cycle(58, vicon_data, frame_rate, analog_rate)
    assert (start, end) == (1, 110)
    limit = 0.05 * 58 * 9.81
    for plate, frame in ((3, start), (1, end)):
        load = -vicon_data[f"Fz{plate}"]
        assert load[frame] > limit and (load[:frame] <= limit).all()
    assert gait_cycle(58, vicon_data, frame_rate, analog_rate, plates=(3, 1)) == (start, end)


def test_gait_cycle_errors():
    trial = load_trial(course_file("walking.c3d"))
    with pytest.raises(ValueError, match=r"plate 3: no vertical force channel \(Fz3, FZ3, Force.Fz3.*"
                                         r"vertical force channels: Fz1, Fz2"):
        gait_cycle(73.5, trial.analogs, 120, 120)
    quiet = {"Fz1": np.full(50, -10.0), "Fz2": -trial.analogs["Fz2"]}
    with pytest.raises(ValueError, match=r"plate 1: no contact.*36\.1 N.*largest load seen: 10\.0 N"):
        gait_cycle(73.5, quiet, 120, 120, plates=(1, 2))
    with pytest.raises(ValueError, match="BW"):
        gait_cycle(0, trial.analogs, 120, 120, plates=(1, 2))


def test_analog_samples_map_to_marker_frames():
    fz = np.zeros(40)
    fz[13:] = -500.0  # contact from analog sample 13; 4 analog samples per marker frame
    second = np.r_[np.zeros(30), np.full(10, -500.0)]  # contact from sample 30
    assert gait_cycle(50, {"Fz1": fz, "Fz2": second}, 100, 400, plates=(1, 2)) == (3, 7)


def write_synthetic(path, labels, points, residuals, analogs=None, mass=None):
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = labels
    pts = np.ones((4, *points.shape[1:]))
    pts[:3] = points
    c3d["data"]["points"] = pts
    cams = np.zeros((7, *points.shape[1:]), dtype=bool)
    c3d["data"]["meta_points"] = {"residuals": residuals[np.newaxis], "camera_masks": cams}
    if analogs is not None:
        c3d["parameters"]["ANALOG"]["RATE"]["value"] = [200.0]
        c3d["parameters"]["ANALOG"]["LABELS"]["value"] = list(analogs)
        c3d["data"]["analogs"] = np.stack(list(analogs.values()))[np.newaxis]
    if mass is not None:
        c3d.add_parameter("PROCESSING", "Bodymass", [mass])
    c3d.write(str(path))


def test_synthetic_labels_gaps_and_analogs(tmp_path, rng):
    points = rng.uniform(10, 100, (3, 5, 6))
    residuals = np.zeros((5, 6))
    residuals[0, 2] = -1.0  # gap by residual
    points[:, 1, 4] = 0.0  # gap by exact zeros
    path = tmp_path / "synthetic.c3d"
    labels = ["Sub01:RASI", " LASI", "", "RASI", "Sub01:X"]
    write_synthetic(path, labels, points, residuals, {"Fz1": np.arange(12.0), "Fz1 ": -np.arange(12.0)}, mass=61.0)
    trial = load_trial(path)
    assert list(trial.markers) == ["RASI", "LASI", "unnamed_3", "RASI_2", "X"]
    assert np.isnan(trial.markers["RASI"][2]).all() and np.isnan(trial.markers["LASI"][4]).all()
    assert np.isnan(trial.markers["RASI"]).any(axis=1).sum() == 1
    np.testing.assert_allclose(trial.markers["X"], points[:, 4, :].T, rtol=1e-6)  # stored as float32
    assert list(trial.analogs) == ["Fz1", "Fz1_2"] and trial.analog_rate == 200.0
    np.testing.assert_allclose(trial.analogs["Fz1_2"], -np.arange(12.0))
    assert trial.body_mass == 61.0 and trial.point_rate == 100.0
    vicon_data, *_ = readc3d(path)
    np.testing.assert_array_equal(vicon_data["RASI"][2, 3:], MISSING_FLAGS)
    assert np.isnan(vicon_data["RASI"][2, :3]).all() and (vicon_data["RASI"][0, 3:] == 0).all()


def test_unique_labels_only_the_points_held():
    assert unique_labels(["A", "B", "C", "D"], 2) == ["A", "B"]
    assert unique_labels(["A"], 3) == ["A", "unnamed_2", "unnamed_3"]
    assert unique_labels(["s:A", "A", "A "], 3) == ["A", "A_2", "A_3"]


def test_unreadable_files_name_the_file(tmp_path):
    text = tmp_path / "notes.c3d"
    text.write_text("this is not motion capture data")
    with pytest.raises(ValueError, match=r"notes\.c3d: not a C3D file"):
        load_trial(text)
    damaged = tmp_path / "damaged.c3d"
    damaged.write_bytes(course_file("walking.c3d").read_bytes()[:1000])
    with pytest.raises(ValueError, match=r"damaged\.c3d: ezc3d cannot read it"):
        load_trial(damaged)
    with pytest.raises(ValueError, match=r"missing\.c3d: no such file"):
        readc3d(tmp_path / "missing.c3d")
    with pytest.raises(ValueError, match=r"'nope\.c3d' is not in .*available: pig_sub_labels\.c3d, subcali\.c3d, walking\.c3d"):
        course_file("nope.c3d")


# --------------------------------------------------------------------------- other labs' files (tests/c3d_variants.py)


@pytest.fixture(scope="module")
def variants(tmp_path_factory):
    folder = tmp_path_factory.mktemp("variants")
    return {name: build(folder / f"{name}.c3d") for name, build in c3d_variants.BUILDERS.items()}


def test_plates_however_the_channels_are_named(variants):
    """AMTI's FZ1, Kistler's eight channels, channels only FORCE_PLATFORM maps (either sign): the same plates."""
    course = load_trial(course_file("walking.c3d"))
    expected = {n: -course.analogs[f"Fz{n}"] for n in (1, 2)}  # the course's load: -Fz
    assert {n: p.found_by for n, p in course.plates.items()} == {1: "FORCE_PLATFORM", 2: "FORCE_PLATFORM"}
    for name, found_by in (("amti_names", "channel names"), ("kistler_names", "channel names"),
                           ("plates_by_parameters", "FORCE_PLATFORM")):
        trial = load_trial(variants[name])
        assert sorted(trial.plates) == [1, 2], name
        for n, plate in trial.plates.items():
            assert plate.found_by == found_by and plate.corners is not None, (name, n)
            np.testing.assert_allclose(plate.load, expected[n], atol=1e-3, err_msg=f"{name} plate {n}")
    kistler = load_trial(variants["kistler_names"]).plates[2]
    assert sorted(kistler.channels) == sorted(KISTLER) and kistler.channels["Fz4"] == "Fz4_2"  # the second plate
    mapped = load_trial(variants["plates_by_parameters"]).plates
    assert mapped[1].channels["Fz"] == "Channel9" and mapped[2].channels["Fz"] == "Channel3"
    flipped = c3d_variants.plates_by_parameters(variants["no_plates"].with_name("flipped.c3d"), flip=True)  # Fz > 0
    np.testing.assert_allclose(load_trial(flipped).plates[1].load, expected[1], atol=1e-3)
    assert load_trial(variants["no_plates"]).plates == {} and load_trial(variants["no_plates"]).analogs == {}


def test_a_vicon_file_float_and_integer(variants):
    """Vicon's Force.Fz1 names the plate; POINT:SCALE gives an integer file's step and none for a float file."""
    vicon = load_trial(variants["vicon_cgm"], "plugin-gait")
    assert list(vicon.plates) == [1] and vicon.plates[1].channels["Fz"] == "Force.Fz1"
    assert vicon.point_scale is None and vicon.body_mass == c3d_variants.BODY_MASS
    assert load_trial(course_file("pig_sub_labels.c3d")).point_scale == pytest.approx(0.0805, abs=1e-4)
    assert load_trial(course_file("walking.c3d")).point_scale is None  # written by ezc3d: float
    vicon_data, _, frame_rate, analog_rate = readc3d(variants["vicon_cgm"])
    first, last = plate_contact(vicon_data, 1, c3d_variants.BODY_MASS, frame_rate, analog_rate)
    assert 0 < first < last < vicon.n_frames


@pytest.mark.parametrize("label, expected", [
    ("Fz1", (1, "Fz")), ("FZ2", (2, "Fz")), ("Force.Fz1", (1, "Fz")), ("Moment.Mx2", (2, "Mx")),
    ("FP1Fz", (1, "Fz")), ("ForcePlate3.My", (3, "My")), ("Force Plate 1 Fz", (1, "Fz")), ("Fz", (1, "Fz")),
    ("Fz_2", (2, "Fz")), ("EMG1", None), ("CH13", None), ("LFZ", None), ("Voltage.1", None)])
def test_force_channel_names(label, expected):
    assert channel_name(label) == expected
