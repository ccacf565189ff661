"""A lab's own C3D file against the workbook: its model's joint angles reproduced two ways (given).

A file processed by Plug-in Gait (PiG) or the Conventional Gait Model (pyCGM2)
carries the model's segment axes (``PELO PELA PELL PELP``, ``LFEO`` …: origin and
a point on each of the anterior, lateral and proximal axes) and its joint angles
(``LHipAngles`` … ``RAnkleAngles``), often for several models side by side, each with its
suffix (``LHipAngles_PyCGM1``, ``LHipAngles_CGM_2.4``, and its axes ``PELO_CGM_2.4`` …).  The
model's hip and knee angles are a Cardan sequence: flexion about the proximal
segment's lateral axis, ab/adduction about the floating axis, rotation about the
distal long axis.  With the workbook's axes (x anterior, y up, z to the right)
that is the course's **ZXY**.  :func:`compare` measures that two ways:

``from_axes``
    joint matrices from the file's own segment axes (relabelled to x, y, z by the
    marker set's ``[model.frames]``), decomposed by the student's ``Rot2Ang`` with
    ``'zxy'``, given clinical signs (:func:`lib.given.anatomy.clinical_angles`),
    minus the model's angles;
``from_markers``
    the same with the workbook's own frames built from the markers (the student's
    ``Coord*`` on the marker set's landmarks).

Angles are ``[flexion, adduction, internal rotation]`` (the model's X, Y, Z
components); differences are RMS over the frames where both are recorded, in degrees.

Command line (``python -m lib.labdata``)::

    python -m lib.labdata compare FILE.c3d [--markerset NAME] [--json]
"""

from __future__ import annotations

import argparse
import json
import re
import sys

import numpy as np

from lib.given import markersets
from lib.given.anatomy import JOINTS, SEGMENTS, SIDES, clinical_angles
from lib.given.mocap import _read_c3d, _trial_from

#: The angle components, in the order of the columns (the model's X, Y, Z).
COMPONENTS = ("flexion", "adduction", "rotation")

#: Why the model's ankle is not expected to agree.
ANKLE_NOTE = ("the model's ankle angles are taken between the tibia turned by the subject's tibial torsion "
              "(not stored in the file) and a foot reference set in the static trial, so the ankle is "
              "reported, not expected to agree")


def joint_key(side: str, joint: str) -> str:
    """``'LHip'``, ``'RKnee'``, … (the model's joint names)."""
    return f"{side}{joint.capitalize()}"


def model_name(suffix: str) -> str:
    """How a model is called in reports: its suffix (``'_CGM_2.4'``), or ``'no suffix'``."""
    return suffix or "no suffix"


def model_outputs(points, mset) -> dict[str, dict[str, str]]:
    """Every model's angle outputs in a file: ``{suffix: {'LHip': 'LHipAngles' + suffix, …}}``.

    The set's ``[model] angles`` names (``{S}HipAngles``) are matched exactly (suffix ``''``) and
    with any suffix of letters, digits, ``_``, ``.`` and ``-`` (``_PyCGM1``, ``_CGM_2.4``): a file
    processed by several models (PiG and pyCGM2's CGM 2.4, say) holds each beside the others.
    Outputs never recorded are left out.  Models are ordered: no suffix first, then by suffix.
    """
    pattern = mset.model.get("angles", {})
    found: dict[str, dict[str, str]] = {}
    for side in SIDES:
        for joint in JOINTS:
            stem = pattern.get(joint)
            if not stem:
                continue
            stem = stem.format(S=side)
            for name in points:
                m = re.fullmatch(re.escape(stem) + r"(?P<suffix>[\w.\-]*)", name)
                if m and not np.isnan(points[name]).all():
                    found.setdefault(m["suffix"], {})[joint_key(side, joint)] = name
    order = [f"{side}{joint.capitalize()}" for side in SIDES for joint in JOINTS]
    return {suffix: dict(sorted(names.items(), key=lambda kv: order.index(kv[0])))
            for suffix, names in sorted(found.items(), key=lambda kv: (kv[0] != "", kv[0]))}


def axis_points(mset, side: str, suffix: str = "") -> list[str]:
    """The names of one side's model axis points (``PELO``, ``PELA`` …, with the model's suffix)."""
    axes = mset.model.get("axes", {})
    return [axes[s].format(S=side) + c + suffix for s in SEGMENTS for c in "OAPL" if s in axes]


def model_frames(points, mset, side: str, suffix: str = "") -> dict[str, np.ndarray]:
    """The four segment matrices ``Rg2x`` of one side from the file's model axes (``suffix``: whose).

    Raises
    ------
    ValueError
        The set describes no model axes, or the file lacks (or never recorded) an
        axis point; the message names them.
    """
    axes, labels = mset.model.get("axes", {}), mset.model.get("frames", {})
    if not axes or sorted(labels) != sorted(SEGMENTS):
        raise ValueError(f"marker set {mset.name!r} describes no model segment axes ([model] axes and frames)")
    missing = [n for n in axis_points(mset, side, suffix) if n not in points or np.isnan(points[n]).all()]
    if missing:
        raise ValueError(f"the file has no model segment axes {', '.join(missing)}")
    frames = {}
    for segment in SEGMENTS:
        stem = axes[segment].format(S=side)
        origin = points[stem + "O" + suffix]
        columns = []
        for spec in labels[segment]:
            v = points[stem + spec[-1] + suffix] - origin
            columns.append(-v if spec.startswith("-") else v)
        R = np.stack([c / np.linalg.norm(c, axis=1, keepdims=True) for c in columns], axis=-1)
        frames[segment] = _orthonormal(R)  # the file's points are rounded: orthonormal to about 1e-3
    return frames


def workbook_angles(Rg2: dict, side: str) -> dict[str, np.ndarray]:
    """Clinical ZXY angles ``[nframes, 3]`` of each joint of one side from segment matrices.

    Uses the student's ``joint_rotations`` and ``Rot2Ang``; frames with NaN stay NaN.
    """
    from lib.joints import joint_rotations
    from lib.rotations import Rot2Ang

    out = {}
    for joint, R in joint_rotations(Rg2).items():
        theta = np.full((R.shape[0], 3), np.nan)
        ok = np.isfinite(R).all(axis=(1, 2))
        if ok.any():
            theta[ok] = Rot2Ang(R[ok], "zxy")
        out[joint] = clinical_angles(theta, joint, side)
    return out


def difference(ours: np.ndarray, model: np.ndarray) -> dict:
    """RMS, mean and largest ``|ours - model|`` per component over the frames both have."""
    both = np.isfinite(ours).all(axis=1) & np.isfinite(model).all(axis=1)
    if not both.any():
        return {"frames": 0}
    d = ours[both] - model[both]
    return {"frames": int(both.sum()),
            "rms_deg": np.sqrt(np.mean(d ** 2, axis=0)).round(4).tolist(),
            "mean_deg": d.mean(axis=0).round(4).tolist(),
            "max_deg": np.abs(d).max(axis=0).round(4).tolist()}


def compare(path, markerset=None) -> dict:
    """Compare every model's angles in a processed file with the workbook's, from its axes and from its markers.

    Parameters
    ----------
    path : str or Path
        A C3D file with model outputs (Plug-in Gait, CGM, or several models side by side).
    markerset : str, Path or MarkerSet, optional
        Default: the first built-in set the file's markers fit (for ``from_markers``)
        and ``'plugin-gait'``'s model names (for ``from_axes``).

    Returns
    -------
    report : dict
        ``file``, ``subject``, ``markerset``, ``frames``, ``rate_hz``,
        ``resolution`` (the file's POINT:SCALE when stored as integers, else None),
        ``components``; ``models``: one entry per model the file holds (``suffix``,
        ``name``, ``outputs``: joint -> output name, ``axes``: the suffix of the axes it
        was compared on, None when none); ``from_axes`` and ``from_markers``: output name
        (``'LHipAngles_CGM_2.4'``) -> :func:`difference`, so each model's rows keep their
        own names; ``notes``, and ``cannot_compare`` (what could not be compared, and why).

    Raises
    ------
    ValueError
        The file cannot be read, or names a marker set that does not exist.
    """
    trial = _trial_from(_read_c3d(path), path)
    points = trial.points
    cannot = []
    if markerset is None:
        try:
            marker_set = markersets.detect(points)
        except ValueError as exc:
            marker_set = None
            cannot.append(f"from_markers: {exc}")
    else:
        marker_set = markersets.load(markerset)
    model_set = marker_set if marker_set is not None and marker_set.model else markersets.load("plugin-gait")
    found = model_outputs(points, model_set)
    report = {"file": trial.name, "subject": trial.subject, "markerset": marker_set.name if marker_set else None,
              "frames": trial.n_frames, "rate_hz": trial.point_rate, "resolution": trial.point_scale,
              "components": list(COMPONENTS), "models": [], "from_axes": {}, "from_markers": {},
              "notes": [], "cannot_compare": cannot}
    if not found:
        stems = ", ".join(model_set.model.get("angles", {}).values())
        cannot.append(f"the file has no model joint angles ({stems}, for S = L and R, with or without a "
                      "suffix): nothing to compare with")
        return report
    if any(k.endswith("Ankle") for names in found.values() for k in names):
        report["notes"].append(f"ankle: {ANKLE_NOTE}")
    landmarks = None
    if marker_set is not None:
        try:
            landmarks = marker_set.build(points, trial=trial.name)
        except ValueError as exc:
            cannot.append(f"from_markers: {exc}")
    from lib.given.limbs import segment_rotations

    markers_angles = {side: workbook_angles(segment_rotations(landmarks, side), side)
                      for side in SIDES} if landmarks is not None else {}
    for suffix, names in found.items():
        entry = {"suffix": suffix, "name": model_name(suffix), "outputs": names, "axes": None}
        report["models"].append(entry)
        for side in SIDES:
            frames, used = None, None
            for axes_suffix in dict.fromkeys([suffix, ""]):
                try:
                    frames, used = model_frames(points, model_set, side, axes_suffix), axes_suffix
                    break
                except ValueError as exc:
                    error = exc
            if frames is None:
                cannot.append(f"from_axes, model {model_name(suffix)} ({side}): {error}")
            elif used != suffix:
                report["notes"].append(f"model {model_name(suffix)} ({side}): the file has no segment axes of "
                                       f"its own ({', '.join(axis_points(model_set, side, suffix)[:2])} …): "
                                       "compared on the unsuffixed axes, another model's")
            if frames is not None:
                entry["axes"] = used
            sources = [("from_axes", workbook_angles(frames, side))] if frames is not None else []
            if side in markers_angles:
                sources.append(("from_markers", markers_angles[side]))
            for kind, angles in sources:
                for joint in JOINTS:
                    key = joint_key(side, joint)
                    if key in names:
                        report[kind][names[key]] = difference(angles[joint], points[names[key]])
    return report


def table(report: dict) -> str:
    """The report as text: one row per model output, RMS (deg) of the three angles, both ways."""
    lines = [f"{report['file']}: subject {report['subject'] or '(none)'}, marker set {report['markerset']}, "
             f"{report['frames']} frames at {report['rate_hz']:g} Hz"
             + (f", stored as integers (resolution {report['resolution']:.3g})" if report["resolution"]
                else ", stored as floats")]
    if report["models"]:
        lines.append(f"{len(report['models'])} model(s): " + ", ".join(m["name"] for m in report["models"]))
        lines.append("RMS difference (deg) from the model's angles, " + " / ".join(COMPONENTS) + ":")
        width = max(18, *(len(n) for m in report["models"] for n in m["outputs"].values()))
        lines.append(f"{'joint':<7} {'output':<{width}} {'from_axes':<22} {'from_markers':<22}")
        for model in report["models"]:
            for key, name in model["outputs"].items():
                cells = []
                for kind in ("from_axes", "from_markers"):
                    row = report[kind].get(name)
                    cells.append(" ".join(f"{v:6.2f}" for v in row["rms_deg"]) if row and row["frames"] else "-")
                lines.append(f"{key:<7} {name:<{width}} {cells[0]:<22} {cells[1]:<22}")
    lines += [f"note: {n}" for n in report["notes"]]
    lines += [f"cannot compare: {c}" for c in report["cannot_compare"]]
    return "\n".join(lines)


def main(argv=None) -> int:
    """``python -m lib.labdata compare FILE.c3d [--markerset NAME] [--json]``."""
    parser = argparse.ArgumentParser(prog="python -m lib.labdata",
                                     description="A lab's C3D file against the workbook's joint angles.")
    commands = parser.add_subparsers(dest="command", required=True)
    cmp = commands.add_parser("compare", help="the model's joint angles against the workbook's, from the "
                                              "file's segment axes and from its markers")
    cmp.add_argument("file", help="a C3D file processed by Plug-in Gait or the CGM")
    cmp.add_argument("--markerset", help=f"a built-in set ({', '.join(markersets.names())}) or a .toml file "
                                         "(default: the first set the file fits)")
    cmp.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    try:
        report = compare(args.file, args.markerset)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(report, indent=2, ensure_ascii=False) if args.json else table(report))
    return 0


def _orthonormal(R: np.ndarray) -> np.ndarray:
    """The file's axes ``[nframes, 3, 3]``, orthonormal to about 1e-3 after its rounding, made exactly
    orthonormal (the nearest rotation, ``U diag(1, 1, det(U Vᵀ)) Vᵀ``); a frame with NaN stays NaN."""
    out = np.full_like(R, np.nan)
    ok = np.isfinite(R).all(axis=(1, 2))
    U, _, Vt = np.linalg.svd(R[ok])
    D = np.ones((ok.sum(), 3))
    D[:, 2] = np.sign(np.linalg.det(U @ Vt))
    out[ok] = (U * D[:, None, :]) @ Vt
    return out
