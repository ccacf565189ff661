"""A lab's own data: marker sets as files, the trial as a parameter, and the model's angles reproduced."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lib.given import labdata, markersets
from lib.given.events import first_cycle
from lib.given.mocap import course_file, load_trial
from lib.given.trials import describe_posture, lab_parameters, trial_parameters
from tests import c3d_variants
from lib.segments import CoordFoot, CoordPelvis, CoordShank, CoordThigh

ROOT = Path(__file__).resolve().parents[1]
PIG = course_file("pig_sub_labels.c3d")
BUILDERS = {"pelvis": CoordPelvis, "thigh": CoordThigh, "shank": CoordShank, "foot": CoordFoot}


@pytest.fixture(scope="module")
def pig_report():
    return labdata.compare(PIG)


@pytest.fixture(scope="module")
def vicon_cgm(tmp_path_factory):
    """A pyCGM2/Vicon file: PiG's outputs, _CGM_2.4's with its own axes (tibia turned 20 deg), _PyCGM1's angles."""
    return c3d_variants.vicon_cgm(tmp_path_factory.mktemp("vicon") / "vicon_cgm.c3d")


def test_from_axes_reproduces_the_models_hip_and_knee(pig_report):
    """The course's ZXY on the file's own PiG axes gives PiG's hip and knee angles to the file's resolution."""
    assert pig_report["markerset"] == "plugin-gait" and pig_report["subject"] == "Matt"
    assert pig_report["resolution"] == pytest.approx(0.0805, abs=1e-4)
    for side in "LR":
        for joint in ("Hip", "Knee"):
            row = pig_report["from_axes"][f"{side}{joint}Angles"]
            assert row["frames"] >= 200, row
            assert max(row["rms_deg"]) <= 0.1, (side, joint, row)
            assert max(row["max_deg"]) <= 0.2, (side, joint, row)
    # the ankle is reported, with the reason it is not expected to agree
    assert max(pig_report["from_axes"]["RAnkleAngles"]["rms_deg"]) > 1 and any("ankle" in n for n in pig_report["notes"])
    assert [m["name"] for m in pig_report["models"]] == ["no suffix"] and pig_report["models"][0]["axes"] == ""


def test_from_markers_differs_where_the_constructions_differ(pig_report):
    """The workbook's frames from PiG's markers: the hip as PiG's (same hip centre, same knee line), the knee's
    rotation off by a constant (the malleoli, not the knee axis, turn the shank: tibial torsion)."""
    for side in "LR":
        assert max(pig_report["from_markers"][f"{side}HipAngles"]["rms_deg"]) < 0.2
        rotation = pig_report["from_markers"][f"{side}KneeAngles"]
        assert rotation["rms_deg"][2] > 5 and abs(abs(rotation["mean_deg"][2]) - rotation["rms_deg"][2]) < 0.1
        assert rotation["rms_deg"][0] < 3  # flexion stays close


def test_the_command_prints_json_and_a_table():
    run = subprocess.run([sys.executable, "-m", "lib.labdata", "compare", str(PIG), "--json"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    names = {f"{s}{j}Angles" for s in "LR" for j in ("Hip", "Knee", "Ankle")}
    assert set(report["from_axes"]) == names and report["resolution"] == pytest.approx(0.0805, abs=1e-4)
    assert report["components"] == ["flexion", "adduction", "rotation"]
    run = subprocess.run([sys.executable, "-m", "lib.labdata", "compare", str(PIG), "--markerset", "plugin-gait"],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and "RMS difference" in run.stdout and "1 model(s): no suffix" in run.stdout
    rows = [line.split() for line in run.stdout.splitlines() if line.split() and line.split()[1:2] and
            line.split()[1] in names]
    assert [r[0] for r in rows] == ["LHip", "LKnee", "LAnkle", "RHip", "RKnee", "RAnkle"]
    assert all(len(r) == 8 for r in rows) and max(map(float, rows[0][2:5])) <= 0.1  # LHip from_axes


def test_the_command_says_what_it_cannot_compare(tmp_path):
    report = labdata.compare(course_file("walking.c3d"))
    assert report["markerset"] == "course" and report["from_axes"] == {} and report["from_markers"] == {}
    assert report["models"] == [] and report["resolution"] is None  # walking.c3d is a float file
    assert any("no model joint angles" in c for c in report["cannot_compare"])
    bad = tmp_path / "broken.c3d"
    bad.write_bytes(b"not a c3d file at all")
    run = subprocess.run([sys.executable, "-m", "lib.labdata", "compare", str(bad)], cwd=ROOT, capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 2 and "broken.c3d" in run.stderr and "not a C3D file" in run.stderr
    points = dict(load_trial(PIG).points)
    del points["LFEP"]
    with pytest.raises(ValueError, match="no model segment axes LFEP"):
        labdata.model_frames(points, markersets.load("plugin-gait"), "L")


def test_builtin_marker_sets_are_files_with_every_landmark():
    assert markersets.names() == ["course", "plugin-gait"]
    for name in markersets.names():
        mset = markersets.load(name)
        assert mset.source.suffix == ".toml" and mset.source.parent.name == "markersets"
        assert set(mset.landmarks) == set(markersets.LANDMARKS) and mset.title
        described = mset.describe()
        assert all(f"  {n} " in described or f"  {n:<4}" in described for n in markersets.LANDMARKS)


@pytest.mark.parametrize("name", ["course", "plugin-gait"])
def test_each_segment_uses_the_landmarks_its_file_lists(name):
    """The [segments.*] tables say which landmarks each frame uses: the student's Coord* agree, both ways."""
    mset = markersets.load(name)
    trial = load_trial(course_file("walking.c3d") if name == "course" else PIG, name)
    used = set()
    for segment, table in mset.segments.items():
        listed = set(table["landmarks"])
        used |= listed
        for side in "LR":
            for landmark in markersets.LANDMARKS:
                markers = {k: v for k, v in trial.markers.items() if k[1:] != landmark}
                if landmark in listed:
                    with pytest.raises(ValueError, match="missing marker"):
                        BUILDERS[segment](markers, side)
                else:
                    BUILDERS[segment](markers, side)
    assert used == set(markersets.LANDMARKS)


def test_the_course_set_gives_the_files_own_markers():
    raw = load_trial(course_file("walking.c3d"))
    built = load_trial(course_file("walking.c3d"), "course")
    assert built.markerset == "course" and len(built.markers) == 24 and len(built.points) == 28
    for name, value in built.markers.items():
        np.testing.assert_array_equal(value, raw.markers[name])
    assert load_trial(course_file("walking.c3d"), "auto").markerset == "course"
    assert load_trial(PIG, "auto").markerset == "plugin-gait"


def test_plugin_gait_constructions():
    trial = load_trial(PIG, "plugin-gait")
    p, m = trial.points, trial.markers
    np.testing.assert_allclose(m["LMFC"], 2 * p["LFEO"] - p["LKNE"])  # KNE mirrored through the knee centre
    np.testing.assert_array_equal(m["RTRO"], p["RFEP"])  # the model's hip centre
    np.testing.assert_array_equal(m["LHEE"], p["LTIO"])  # no heel recorded: the ankle centre
    np.testing.assert_allclose((m["RLMA"] + m["RMMA"]) / 2, p["RTIO"])  # the mirrored malleolus
    np.testing.assert_array_equal(m["LPSI"], p["SACR"])
    # without the model's hip centre, the Harrington regression from the pelvis markers
    points = {k: v for k, v in p.items() if k not in ("LFEP", "RFEP")}
    built = markersets.landmarks(points, "plugin-gait")
    for side in "LR":
        gap = np.nanmedian(np.linalg.norm(built[f"{side}TRO"] - p[f"{side}FEP"], axis=1))
        assert 5 < gap < 40, (side, gap)  # Harrington vs PiG's Davis: tens of mm apart, as published


def test_a_missing_marker_is_named_once_with_the_set():
    points = {k: v for k, v in load_trial(PIG).points.items() if k != "LKNE"}
    with pytest.raises(ValueError) as caught:
        markersets.landmarks(points, "plugin-gait", trial="pig.c3d")
    needs = str(caught.value).split("; the file has")[0]
    assert needs.startswith("pig.c3d: marker set 'plugin-gait' needs ") and needs.count("LKNE") == 1
    assert "LLFC" in needs and "RKNE" not in needs
    with pytest.raises(ValueError, match="marker set 'course' needs") as caught:
        load_trial(PIG, "course")
    assert str(caught.value).count("LTRO (") == 1
    # the student's functions: each missing marker named once (RASI was listed twice)
    with pytest.raises(ValueError) as caught:
        CoordPelvis({"LPSI": np.zeros((1, 3))}, "R")
    missing = str(caught.value).split(";")[0]
    assert missing == "pelvis: missing marker(s) RASI, LASI, RPSI"


def test_a_marker_set_file_is_checked(tmp_path):
    text = markersets.load("plugin-gait").source.read_text(encoding="utf-8")
    cases = {
        "weights": (text.replace('MFC = {"@KJC" = 2, "{S}KNE" = -1}', 'MFC = {"@KJC" = 2, "{S}KNE" = -0.5}'),
                    r"\[landmarks\] MFC: the weights must add up to 1"),
        "point": (text.replace('TRO = "@HJC"', 'TRO = "@HIP"'), r"\[landmarks\] TRO: @HIP names no point"),
        "landmark": (text.replace('TT = "@KJC"', ''), "missing TT"),
        "type": (text.replace('TT = "@KJC"', 'TT = 3'), r"\[landmarks\] TT: expected a marker name"),
    }
    for name, (body, message) in cases.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(body, encoding="utf-8")
        with pytest.raises(ValueError, match=message):
            markersets.load(path)
    with pytest.raises(ValueError, match="built-in sets: course, plugin-gait"):
        markersets.load("vicon-full-body")
    good = tmp_path / "mine.toml"
    good.write_text(text.replace('name = "plugin-gait"', 'name = "my-lab"'), encoding="utf-8")
    assert load_trial(PIG, good).markerset == "my-lab"


def test_the_trial_is_a_parameter():
    course = trial_parameters({})
    assert course.is_course_trial and course.dynamic.name == "walking.c3d" and course.static.name == "subcali.c3d"
    pig = trial_parameters({"HMA_TRIAL": "pig_sub_labels.c3d", "HMA_STATIC": "", "HMA_MARKERSET": "plugin-gait"})
    assert not pig.is_course_trial and pig.static is None and "not the course trial" in pig.describe()
    walk, static = pig.load()
    assert static is None  # a walk never stands still: no frame of it stands in for a static trial
    assert "no standing window" in describe_posture(walk, static) and "Rs = I" in describe_posture(walk, static)
    assert trial_parameters({}, {"dynamic": "walking.c3d", "markerset": "auto"}).markerset == "auto"
    with pytest.raises(ValueError, match="trial dynamic: no file 'nothere.c3d'"):
        trial_parameters({"HMA_TRIAL": "nothere.c3d"})
    with pytest.raises(ValueError, match="no such set"):
        trial_parameters({"HMA_MARKERSET": "nope"})


def test_the_first_complete_cycle_of_either_foot():
    assert first_cycle(load_trial(course_file("walking.c3d"), "course").markers) == ("L", 1, 125)
    side, start, end = first_cycle(load_trial(course_file("walking_3fp.c3d"), "course").markers)
    assert side == "R" and 0 < start < end  # subject B's left foot strikes once in the trial
    markers = dict(load_trial(course_file("walking.c3d"), "course").markers)
    markers = {k: v[:60] for k, v in markers.items()}
    with pytest.raises(ValueError, match="no complete gait cycle"):
        first_cycle(markers)


def test_cgm_names_are_found_by_their_suffix():
    """pyCGM2 writes LHipAngles_PyCGM1 (and its own LHJC/LKJC/LAJC): the outputs and centres are found."""
    points = {(k + "_PyCGM1" if k.endswith("Angles") else k): v for k, v in load_trial(PIG).points.items()}
    points["LHJC"] = points.pop("LFEP")
    found = labdata.model_outputs(points, markersets.load("plugin-gait"))
    assert list(found) == ["_PyCGM1"]
    names = found["_PyCGM1"]
    assert names["LHip"] == "LHipAngles_PyCGM1" and names["RAnkle"] == "RAnkleAngles_PyCGM1" and len(names) == 6
    built = markersets.landmarks(points, "plugin-gait")
    np.testing.assert_array_equal(built["LTRO"], points["LHJC"])


def test_every_model_is_found_whatever_its_suffix():
    """Suffixes with dots, digits and dashes beside the unsuffixed outputs: each model on its own."""
    angles = np.zeros((5, 3))
    points = {"LHipAngles": angles, "LHipAngles_CGM_2.4": angles, "LKneeAngles_CGM_2.4": angles,
              "RHipAngles.2": angles, "RKneeAngles_v1-3": angles, "LHipAnglesX": np.full((5, 3), np.nan)}
    found = labdata.model_outputs(points, markersets.load("plugin-gait"))
    assert list(found) == ["", ".2", "_CGM_2.4", "_v1-3"]  # never recorded (all NaN): left out
    assert found["_CGM_2.4"] == {"LHip": "LHipAngles_CGM_2.4", "LKnee": "LKneeAngles_CGM_2.4"}
    assert found[".2"] == {"RHip": "RHipAngles.2"} and found[""] == {"LHip": "LHipAngles"}


def test_compare_reports_every_model_under_its_own_name(vicon_cgm):
    """PiG, CGM 2.4 (its own axes; its knee rotation 20 deg apart) and PyCGM1 (no axes of its own), in one float
    file: each output is compared and reported under its own name; hip and knee within 0.1 deg on the axes."""
    report = labdata.compare(vicon_cgm)
    assert report["resolution"] is None and "stored as floats" in labdata.table(report)
    assert [(m["name"], m["axes"]) for m in report["models"]] == [("no suffix", ""), ("_CGM_2.4", "_CGM_2.4"),
                                                                  ("_PyCGM1", "")]
    for suffix in ("", "_CGM_2.4"):
        for side in "LR":
            for joint in ("Hip", "Knee"):
                row = report["from_axes"][f"{side}{joint}Angles{suffix}"]
                assert row["frames"] > 150 and max(row["rms_deg"]) <= 0.1 and max(row["max_deg"]) <= 0.2, row
    assert "LAnkleAngles_CGM_2.4" not in report["from_axes"]  # the file has no such output: none is made up
    # the workbook's knee from the markers: 20 deg of rotation more from CGM 2.4 than from PiG, on each side
    for side, sign in (("L", -1), ("R", 1)):
        pig, cgm = (report["from_markers"][f"{side}KneeAngles{s}"]["mean_deg"][2] for s in ("", "_CGM_2.4"))
        assert pig - cgm == pytest.approx(sign * c3d_variants.CGM24_TIBIA_TURN, abs=0.1)
    assert any("_PyCGM1" in n and "unsuffixed axes" in n for n in report["notes"])
    text = labdata.table(report)
    assert "3 model(s): no suffix, _CGM_2.4, _PyCGM1" in text
    assert all(f"{n} " in text for n in report["from_axes"])  # a row per output, under its own name


def test_notebook_06_reads_its_file_from_course_toml(vicon_cgm):
    """[trial] lab = auto: the trial when it holds a model's angles, else the PiG sample; lab names a file."""
    assert lab_parameters({}, {"dynamic": "walking.c3d", "markerset": "course"}).dynamic == PIG
    own = lab_parameters({}, {"dynamic": str(vicon_cgm), "markerset": "plugin-gait", "lab": "auto"})
    assert own.dynamic == vicon_cgm and own.markerset == "plugin-gait" and own.static is None
    named = lab_parameters({}, {"dynamic": "walking.c3d", "lab": str(vicon_cgm), "lab_markerset": "auto"})
    assert named.dynamic == vicon_cgm and named.markerset == "auto"
    assert lab_parameters({"HMA_LAB_FILE": str(vicon_cgm)}, {"dynamic": "walking.c3d"}).dynamic == vicon_cgm
    with pytest.raises(ValueError, match="trial lab: no file 'nope.c3d'"):
        lab_parameters({}, {"lab": "nope.c3d"})
