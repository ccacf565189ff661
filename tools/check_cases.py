"""Every check of the homework, defined once: the table of points, the inputs, the expected results.

Usage: ``python tools/check_cases.py`` (``make check-data``) rewrites the public part,
``lib/checkdata/public.json`` + ``.npz``, which the student edition carries and
``check(...)`` / ``make check`` read.  Commit both files; ``tests/test_catalogue.py``
fails when they no longer match what this file builds.

Each check has a *public* part (the inputs students' checks run, stored with the
results expected from the reference solution and from the usual mistakes) and a
*hidden* part (other random inputs and extra cases, built here at grading time
and never written to disk).  The grader runs both; the student edition holds
neither this file nor anything of the hidden part.  How results are judged and
diagnosed is :mod:`lib.catalogue`.  Checks worth 0 points are *advisory*: they
test the workbook's conventions beyond the handout (NaN frames stay NaN, solution
1 is the default branch); they are reported but never scored.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

from lib import catalogue
from lib.catalogue import Call, Check, ResultOf
from lib.joints import joint_rotations, static_joint_rotations
from lib.mocap import course_file, load_trial
from lib.rotations import SEQUENCES, Ang2Rot, RotAngConvFix, RotFormula, Rot2Ang
from lib.segments import CoordFoot, CoordG2L, CoordL2G, CoordPelvis, CoordShank, CoordThigh

PUBLIC_SEED = 2026
#: A mistake's result is stored for the first frames only: enough to recognise it, and the data stay small.
VARIANT_FRAMES = 6
HIDDEN_SEED = 91_824_317  # never shipped: the student edition holds no copy of this file

EXERCISES = ("習題一", "習題二", "習題三", "作業一座標系統")

# The table of checks: id, function, exercise, points, what the public part checks.
# Points 0: advisory (reported, never scored).  The order is the order of every report.
TABLE = [
    ("formula-zxy", "RotFormula", "習題一", 1, "'zxy' as in the handout"),
    ("formula-yxy", "RotFormula", "習題一", 1, "'yxy' as in the handout"),
    ("formula-12", "RotFormula", "習題一", 1, "all 12 sequences"),
    ("formula-any", "RotFormula", "習題一", 1, "any-length strings 'xyzx', 'zz', 'x'"),
    ("ang2rot-12", "Ang2Rot", "習題二", 1, "12 sequences, [40, 3] degrees -> [40, 3, 3]"),
    ("ang2rot-gaps", "Ang2Rot", "習題二", 0, "a NaN frame gives a NaN matrix, the other frames untouched"),
    ("rot2ang-12", "Rot2Ang", "習題二", 1, "12 sequences, random rotations [60, 3, 3]"),
    ("rot2ang-branch", "Rot2Ang", "習題二", 0, "solution 1 is the handout's branch (cos t2 > 0, sin t2 > 0)"),
    ("rot2ang-near", "Rot2Ang", "習題二", 1, "zxy within 1e-7 to 0.1 deg of gimbal lock"),
    ("rot2ang-lock", "Rot2Ang", "習題二", 1, "zxy at gimbal lock (t2 = +-90 deg)"),
    ("rot2ang-course", "Rot2Ang", "習題二", 1, "walking.c3d: right hip, knee, ankle in zxy"),
    ("rot2ang-gaps", "Rot2Ang", "習題二", 0, "a NaN frame gives NaN angles, the other frames untouched"),
    ("convert-m2a", "RotAngConvert", "習題二", 1, "matrices [30, 3, 3] -> angles (rebuilt)"),
    ("convert-a2m", "RotAngConvert", "習題二", 1, "angles [40, 3] -> matrices"),
    ("convert-three", "RotAngConvert", "習題二", 1, "three frames of angles [3, 3] are angles, not a matrix"),
    ("convert-twice", "RotAngConvert", "習題二", 1, "handout (i): convert twice gives rRt2s back"),
    ("fix-a2m", "RotAngConvFix", "習題二", 1, "12 sequences, fixed angles -> R_c(t3) R_b(t2) R_a(t1)"),
    ("fix-m2a", "RotAngConvFix", "習題二", 1, "12 sequences, matrices -> fixed angles (rebuilt)"),
    ("fix-three", "RotAngConvFix", "習題二", 1, "three frames of fixed angles [3, 3] are angles"),
    ("offset-rc1", "JointAngOffset", "習題三", 1, "Rc1 = Rs.T @ Rd (default), right knee of the course data"),
    ("offset-rc2", "JointAngOffset", "習題三", 1, "Rc2 = Rd @ Rs.T (method=2)"),
    ("offset-gaps", "JointAngOffset", "習題三", 0, "a NaN frame of Rd stays NaN"),
    ("pelvis", "CoordPelvis", "作業一座標系統", 1, "both sides, 20 frames of walking.c3d"),
    ("thigh", "CoordThigh", "作業一座標系統", 1, "both sides, 20 frames of walking.c3d"),
    ("thigh-gaps", "CoordThigh", "作業一座標系統", 0, "a frame with a missing marker gives a NaN frame"),
    ("shank", "CoordShank", "作業一座標系統", 1, "both sides, 20 frames of walking.c3d"),
    ("foot", "CoordFoot", "作業一座標系統", 1, "both sides, 20 frames of walking.c3d"),
    ("g2l", "CoordG2L", "作業一座標系統", 1, "global -> local, [25, 3] points in 25 frames"),
    ("l2g", "CoordL2G", "作業一座標系統", 1, "local -> global, [25, 3] points in 25 frames"),
]

SEGMENT_BUILDERS = {"CoordPelvis": CoordPelvis, "CoordThigh": CoordThigh, "CoordShank": CoordShank,
                    "CoordFoot": CoordFoot}


# --------------------------------------------------------------------------- reference results


def quiet(func, *args, **kwargs):
    """Call a reference function without its warnings (gimbal lock in the test data is on purpose)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return func(*args, **kwargs)


def random_rotations(rng, n):
    return Ang2Rot(rng.uniform(-180, 180, (n, 3)), "zxy")


def angle_data(R: np.ndarray, sequence: str, fixed: bool = False) -> dict:
    """What the ``angles`` judge needs: both solutions (in the function's column order),
    ``cond`` (|cos t2| or |sin t2|), ``lock_sign`` and the column ``order`` of the rotations."""
    euler = sequence[::-1] if fixed else sequence
    order = [2, 1, 0] if fixed else [0, 1, 2]
    sol1 = quiet(Rot2Ang, R, euler, solution=1)
    sol2 = quiet(Rot2Ang, R, euler, solution=2)
    t2 = np.deg2rad(sol1[:, 1])
    proper = euler[0] == euler[2]
    cond = np.abs(np.sin(t2)) if proper else np.abs(np.cos(t2))
    i, c = "xyz".index(euler[0]), "xyz".index(euler[2])
    if proper:
        lock = np.where(np.cos(t2) >= 0, 0.0, 180.0)
    else:
        lock = np.where(np.sin(t2) >= 0, 90.0, -90.0)
    lock_sign = np.array([Ang2Rot([0.0, L, 0.0], euler)[i, c] for L in lock]).round()
    gaps = np.isnan(R).any(axis=(1, 2))
    cond[gaps] = 0.0
    lock_sign[gaps] = 1.0
    return {"expected": sol1[:, order], "sol2": sol2[:, order], "cond": cond, "lock_sign": lock_sign,
            "order": np.array(order)}


def quadrant_variants(angles: np.ndarray, columns=(0, 2)) -> list[np.ndarray]:
    """The angles with the two usual quadrant mistakes: ``arctan(y / x)`` for ``arctan2(y, x)`` in one or
    both of ``columns`` (the angle folded into (-90, 90]), and one lost minus sign (any one angle negated)."""
    def folded(cols):
        out = angles.copy()
        out[:, cols] = (out[:, cols] + 90.0) % 180.0 - 90.0
        return out

    def negated(col):
        out = angles.copy()
        out[:, col] = -out[:, col]
        return out

    return [folded(list(columns))] + [folded([c]) for c in columns] + [negated(c) for c in range(3)]


def euler_angle_variants(R, sequence) -> dict:
    """Angles a student's Rot2Ang gives with the usual mistakes (either branch)."""
    Rt = np.swapaxes(R, -1, -2)
    return {"transposed": [quiet(Rot2Ang, Rt, sequence, solution=s) for s in (1, 2)],
            "fixed-vs-euler": [quiet(RotAngConvFix, R, sequence)],
            "quadrant": quadrant_variants(quiet(Rot2Ang, R, sequence))}


def matrix_variants(theta, sequence) -> dict:
    """Matrices a student's Ang2Rot gives with the usual mistakes."""
    flips = [np.diag(d) for d in ((-1, 1, 1), (1, -1, 1), (1, 1, -1))]
    return {"radians": [Ang2Rot(theta, sequence, degrees=False)],
            "fixed-vs-euler": [quiet(RotAngConvFix, theta, sequence)],
            "column-order": [Ang2Rot(theta[:, ::-1], sequence)],
            "elemental-sign": [Ang2Rot(theta @ F, sequence) for F in flips]}


def formula_call(sequence: str, points: np.ndarray, label: str | None = None) -> Call:
    """RotFormula(sequence) evaluated at ``points`` (radians, one column per symbol)."""
    import sympy as sp

    n = len(sequence)
    pts = points[:, :n]

    def values(seq, at):
        R = RotFormula(seq)
        f = sp.lambdify(sp.symbols(f"t1:{n + 1}"), R, "numpy")
        return np.stack([np.array(f(*p), dtype=float) for p in at])

    variants = {"radians": [values(sequence, np.deg2rad(pts))]}
    if n > 1:
        # R_c(t3) R_b(t2) R_a(t1): the reversed sequence with the symbols in reverse
        variants["fixed-vs-euler"] = [values(sequence[::-1], pts[:, ::-1])]
        variants["column-order"] = [values(sequence, pts[:, ::-1])]
    variants["elemental-sign"] = [values(sequence, pts * np.where(np.arange(n) == k, -1.0, 1.0)) for k in range(n)]
    return Call([sequence], {}, label or f"'{sequence}'", "formula", output="formula",
                data={"points": pts, "expected": values(sequence, pts), "nsym": np.array(n)}, variants=variants)


# --------------------------------------------------------------------------- the checks


class Builder:
    """The calls of each check: ``public[id]`` and ``hidden[id]``, from two seeded generators."""

    def __init__(self):
        self.walk = load_trial(course_file("walking.c3d")).markers
        self.static = load_trial(course_file("subcali.c3d")).markers
        self.course = {side: joint_rotations(self.walk, side) for side in "LR"}
        self.static_joints = {side: static_joint_rotations(self.static, side) for side in "LR"}

    # -- RotFormula
    def formula(self, rng, sequences, hidden=False):
        points = rng.uniform(-np.pi, np.pi, (5, 8))
        return [formula_call(s, points, (f"hidden · '{s}'" if hidden else None)) for s in sequences]

    # -- Ang2Rot and the angles -> matrices directions
    def a2m(self, theta, sequences, label=""):
        return [Call([theta, s], {}, f"{label}'{s}'", "matrices", data={"expected": Ang2Rot(theta, s)},
                     variants=matrix_variants(theta, s)) for s in sequences]

    def fix_a2m(self, theta, sequences, label=""):
        calls = []
        for s in sequences:
            variants = {"fixed-vs-euler": [Ang2Rot(theta, s)], "column-order": [Ang2Rot(theta, s[::-1])],
                        "radians": [quiet(RotAngConvFix, theta, s, degrees=False)]}
            expected = quiet(RotAngConvFix, theta, s)  # a [3, 3] input is three frames (the warning says so)
            calls.append(Call([theta, s], {}, f"{label}'{s}'", "matrices", data={"expected": expected},
                              variants=variants))
        return calls

    # -- Rot2Ang and the matrices -> angles directions
    def m2a(self, R, sequences, label="", judge="angles", fixed=False):
        calls = []
        for s in sequences:
            if fixed:  # the Euler angles of the same sequence instead of the fixed ones
                variants = {"fixed-vs-euler": [quiet(Rot2Ang, R, s, solution=k) for k in (1, 2)],
                            "quadrant": quadrant_variants(quiet(RotAngConvFix, R, s))}
            else:
                variants = euler_angle_variants(R, s)
            calls.append(Call([R, s], {}, f"{label}'{s}'", judge, data=angle_data(R, s, fixed), variants=variants))
        return calls

    def near_lock(self, rng, sequence, n=7):
        proper = sequence[0] == sequence[2]
        rows = []
        for d in 10.0 ** -np.arange(1, 8):
            for base in ((0.0, 180.0) if proper else (90.0, -90.0)):
                t2 = base + d if base <= 0 else base - d
                rows.append(np.column_stack([rng.uniform(-180, 180, n), np.full(n, t2), rng.uniform(-180, 180, n)]))
        return Ang2Rot(np.concatenate(rows), sequence)

    def at_lock(self, rng, sequence, combos=None, n=3):
        """Matrices exactly at gimbal lock, built as ``R_i(a) E R_c(b)`` with ``E`` the exact ``R_j(±90°)``
        (or ``R_j(0°)``, ``R_j(180°)``): like measured data, and unlike ``Ang2Rot(t2=90)``, their
        lock entries are exact zeros, not ``cos(90°) * sin(t1)``.  Followed by ``n`` ordinary frames."""
        proper = sequence[0] == sequence[2]
        if combos is None:
            locks = np.tile([0.0, 180.0] if proper else [90.0, -90.0], n)
            combos = np.column_stack([rng.uniform(-180, 180, 2 * n), locks, rng.uniform(-180, 180, 2 * n)])
        i, j, c = sequence
        R = np.stack([self._elemental(i, a) @ np.round(self._elemental(j, L)) @ self._elemental(c, b)
                      for a, L, b in combos])
        return np.concatenate([R, random_rotations(rng, n)])

    @staticmethod
    def _elemental(axis, degrees):
        """R_axis(degrees) as a matrix (the reference's Ang2Rot of one rotation)."""
        seq = axis + ("y" if axis != "y" else "x") + axis
        return Ang2Rot([degrees, 0.0, 0.0], seq)

    @staticmethod
    def with_gap(a, frame=2):
        a = a.copy()
        a[frame] = np.nan
        return a

    # -- segments
    def frames_call(self, function, markers, side, label, gaps=False):
        R, V, _ = quiet(SEGMENT_BUILDERS[function], markers, side)
        return Call([markers, side], {}, label, "frames", output="frames", data={"expected": R, "origin": V},
                    error_tag="nan-frames" if gaps else None)

    def walking_frames(self, frames):
        return {name: m[frames] for name, m in self.walk.items()}

    def moved_frames(self, rng, n=12):
        """Held-back frames: walking.c3d frames, each moved by its own random rigid motion."""
        frames = np.sort(rng.choice(len(next(iter(self.walk.values()))), n, replace=False))
        Q = random_rotations(rng, n)
        T = rng.uniform(-3000, 3000, (n, 3))
        return {name: np.einsum("fij,fj->fi", Q, m[frames]) + T for name, m in self.walk.items()}

    def coord_g2l(self, rng, n=25, label=""):
        R, V, P = random_rotations(rng, n), rng.uniform(-2000, 2000, (n, 3)), rng.uniform(-2000, 2000, (n, 3))
        return [Call([R, V, P], {}, label + f"[{n}, 3] points", "points", data={"expected": CoordG2L(R, V, P)},
                     variants={"transposed": [np.einsum("fij,fj->fi", R, P - V)],
                               "origin": [np.einsum("fji,fj->fi", R, P) - V, np.einsum("fji,fj->fi", R, P + V)]})]

    def coord_l2g(self, rng, n=25, label=""):
        R, V, P = random_rotations(rng, n), rng.uniform(-2000, 2000, (n, 3)), rng.uniform(-500, 500, (n, 3))
        return [Call([R, V, P], {}, label + f"[{n}, 3] points", "points", data={"expected": CoordL2G(R, V, P)},
                     variants={"transposed": [np.einsum("fji,fj->fi", R, P) + V],
                               "origin": [np.einsum("fij,fj->fi", R, P + V), np.einsum("fij,fj->fi", R, P) - V]})]

    def offset(self, Rs, Rd, method, label):
        variants = {"offset-order": [Rd @ Rs.T if method == 1 else Rs.T @ Rd],
                    "missing-transpose": [Rs @ Rd if method == 1 else Rd @ Rs]}
        kwargs = {"method": method} if method == 2 else {}
        expected = Rs.T @ Rd if method == 1 else Rd @ Rs.T
        return Call([Rs, Rd], kwargs, label, "matrices", data={"expected": expected}, variants=variants)

    # -- all calls of one check, public or hidden
    def calls(self, check_id: str, rng, hidden: bool) -> list[Call]:
        h = "hidden · " if hidden else ""
        course, static = self.course, self.static_joints
        if check_id == "formula-zxy":
            return self.formula(rng, ["zxy"], hidden)
        if check_id == "formula-yxy":
            return self.formula(rng, ["yxy"], hidden)
        if check_id == "formula-12":
            return self.formula(rng, list(SEQUENCES), hidden)
        if check_id == "formula-any":
            return self.formula(rng, ["zyxzy", "yy", "xzxzxz", "z"] if hidden else ["xyzx", "zz", "x"], hidden)
        if check_id == "ang2rot-12":
            theta = rng.uniform(-180, 180, (40, 3))
            calls = self.a2m(theta, SEQUENCES, h)
            if hidden:  # angles beyond one turn are angles too
                calls += self.a2m(rng.uniform(-720, 720, (20, 3)), ["zxy", "yzy"], "hidden · beyond ±180 deg, ")
            return calls
        if check_id == "ang2rot-gaps":
            theta = self.with_gap(rng.uniform(-180, 180, (6, 3)))
            return [Call([theta, s], {}, f"'{s}', frame 2 NaN", "matrices", data={"expected": Ang2Rot(theta, s)},
                         variants=matrix_variants(theta, s), error_tag="nan-frames") for s in ("zxy", "xzx")]
        if check_id == "rot2ang-12":
            return self.m2a(random_rotations(rng, 60), SEQUENCES, h)
        if check_id == "rot2ang-branch":
            return self.m2a(random_rotations(rng, 40), SEQUENCES, h, judge="branch")
        if check_id == "rot2ang-near":
            if hidden:
                return [c for s in ("yxy", "xyz", "zyz", "yzx") for c in self.m2a(self.near_lock(rng, s), [s], h)]
            return self.m2a(self.near_lock(rng, "zxy"), ["zxy"])
        if check_id == "rot2ang-lock":
            if hidden:
                return [c for s in SEQUENCES for c in self.m2a(self.at_lock(rng, s, n=2), [s], "hidden · at lock, ")]
            combos = np.array([[30, 90, 20], [-40, -90, 10], [100, 90, -60]], float)
            return self.m2a(self.at_lock(rng, "zxy", combos), ["zxy"])
        if check_id == "rot2ang-course":
            side = "L" if hidden else "R"
            R = np.concatenate([course[side][j] for j in ("hip", "knee", "ankle")])
            return self.m2a(R, ["zxy", "yxz"] if hidden else ["zxy"], h)
        if check_id == "rot2ang-gaps":
            R = self.with_gap(random_rotations(rng, 6))
            return [Call([R, s], {}, f"'{s}', frame 2 NaN", "angles", data=angle_data(R, s),
                         variants=euler_angle_variants(R, s), error_tag="nan-frames") for s in ("zxy", "yxy")]
        if check_id == "convert-m2a":
            R = random_rotations(rng, 30)
            return self.m2a(R, ["yzx", "xyx"] if hidden else ["zxy"], h)
        if check_id == "convert-a2m":
            return self.a2m(rng.uniform(-180, 180, (40, 3)), ["zxy", "zyz"] if hidden else ["yxy"], h)
        if check_id in ("convert-three", "fix-three"):
            three = rng.uniform(-60, 60, (3, 3))
            inputs = [(three, "")]
            if hidden:  # angles that also happen to form a rotation matrix
                inputs = [(three, "hidden · "), (np.eye(3), "hidden · the identity as three frames of angles, ")]
            build = self.a2m if check_id == "convert-three" else self.fix_a2m
            seq = ["zxy"] if check_id == "convert-three" else ["yxz"]
            calls = [c for a, lab in inputs for c in build(a, seq, lab)]
            for c in calls:
                c.error_tag = "three-frames"
            return calls
        if check_id == "convert-twice":
            side, label = ("L", "hidden · lRt2s") if hidden else ("R", "rRt2s")
            R = course[side]["knee"]
            return [Call([R, "zxy"], {}, f"{label} -> angles", None),
                    Call([ResultOf(0), "zxy"], {}, f"{label} -> angles -> matrices", "matrices", data={"expected": R})]
        if check_id == "fix-a2m":
            return self.fix_a2m(rng.uniform(-180, 180, (40, 3)), SEQUENCES, h)
        if check_id == "fix-m2a":
            return self.m2a(random_rotations(rng, 30), SEQUENCES, h, fixed=True)
        if check_id in ("offset-rc1", "offset-rc2"):
            method = 1 if check_id == "offset-rc1" else 2
            side, joint = ("L", "hip") if hidden else ("R", "knee")
            return [self.offset(static[side][joint], course[side][joint], method, f"{h}{side} {joint}")]
        if check_id == "offset-gaps":
            Rd = self.with_gap(course["R"]["ankle"][:8])
            Rs = static["R"]["ankle"]
            call = self.offset(Rs, Rd, 1, "right ankle, frame 2 NaN")
            call.error_tag = "nan-frames"
            return [call]
        function = dict((t[0], t[1]) for t in TABLE)[check_id]
        if function in SEGMENT_BUILDERS and not check_id.endswith("-gaps"):
            if hidden:
                markers = self.moved_frames(rng)
                calls = [self.frames_call(function, markers, s, f"hidden · side {s}, moved frames") for s in "LR"]
                return calls + [self.frames_call(function, self.static, s, f"hidden · side {s}, subcali.c3d")
                                for s in "LR"]
            markers = self.walking_frames(np.arange(0, 159, 8))
            return [self.frames_call(function, markers, s, f"side {s}") for s in "LR"]
        if check_id == "thigh-gaps":
            markers = self.walking_frames(np.arange(0, 40, 8))
            markers["LLFC"] = self.with_gap(markers["LLFC"])
            return [self.frames_call("CoordThigh", markers, "L", "side L, LLFC missing in frame 2", gaps=True)]
        if check_id == "g2l":
            return self.coord_g2l(rng, label=h)
        if check_id == "l2g":
            return self.coord_l2g(rng, label=h)
        raise KeyError(check_id)


def build(hidden: bool = False) -> list[Check]:
    """All checks of :data:`TABLE`; ``hidden=True`` appends each check's hidden calls to its public ones.

    Each check draws from its own generator (seeded with the public or hidden seed
    and its position in the table), so adding a check leaves the others' data unchanged.
    """
    builder = Builder()
    checks = []
    for k, (check_id, function, exercise, points, what) in enumerate(TABLE):
        calls = builder.calls(check_id, np.random.default_rng([PUBLIC_SEED, k]), hidden=False)
        if hidden and points > 0:  # advisory checks have no hidden part
            extra = builder.calls(check_id, np.random.default_rng([HIDDEN_SEED, k]), hidden=True)
            for call in extra:  # a hidden call's ResultOf counts from the first hidden call
                call.args = [ResultOf(a.call + len(calls)) if isinstance(a, ResultOf) else a for a in call.args]
            calls += extra
        for call in calls:  # a mistake is recognised from its first frames (see VARIANT_FRAMES)
            call.variants = {tag: [v[:VARIANT_FRAMES] for v in vs] for tag, vs in call.variants.items()}
        checks.append(Check(check_id, function, exercise, points, what, calls))
    return checks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=catalogue.PUBLIC, help="stem of the .json/.npz pair")
    args = parser.parse_args()
    checks = build(hidden=False)
    catalogue.save_checks(checks, args.out)
    size = args.out.with_suffix(".npz").stat().st_size
    print(f"{len(checks)} public checks, {sum(len(c.calls) for c in checks)} calls -> "
          f"{args.out.with_suffix('.json')} + .npz ({size / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()
