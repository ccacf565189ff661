"""How every check of the homework builds its inputs and expected results: one builder per check id.

Usage: ``python tools/check_cases.py`` (``make check-data``) rewrites the public part,
``lib/given/checkdata/public.json`` + ``.npz``, which the student edition carries and
``check(...)`` / ``make check`` read.  Commit both files; ``tests/test_catalogue.py``
fails when they no longer match what this file builds.

Which checks exist, what each checks and its points are the spec's
(:data:`lib.given.course.CHECKS`, ``course.toml``); here each check id has its builder
(registered with :func:`builds`).  Each check has a *public* part (the inputs students' checks run, stored with the
results expected from the reference solution and digests of what the modelled
mistakes return, :mod:`error_model`) and a *hidden* part (other random inputs and extra cases, built here at grading time
and never written to disk).  The grader runs both; the student edition holds
neither this file nor anything of the hidden part.  How results are judged and
diagnosed is :mod:`lib.given.catalogue`.  Advisory checks (0 points) test the
workbook's conventions beyond the handout (NaN frames stay NaN, solution 1 is the
default branch); they are reported but never scored.
The hidden part is seeded by the course's secret (:mod:`course_secret`), which
is never in git: two installations of the course grade on different hidden data.
Every hidden input follows it, the course trial's too (its frames drawn and each
turned by a small random rotation, the static trial moved: :meth:`Builder.jittered`,
:meth:`Builder.moved`); ``tests/test_sandbox_round3.py`` checks that no hidden
input of one secret is an input of another's.
"""

from __future__ import annotations

import argparse
import warnings
import zlib
from pathlib import Path

import numpy as np

import course_secret
import digest_cache
import error_model
import synthetic_subject
from lib.given import catalogue, mistakes
from lib.given import course as lib_course
from lib.given.catalogue import Call, Check, ResultOf
from lib.given.anatomy import JOINTS, SEGMENTS
from lib.given.limbs import segment_rotations
from lib.joints import joint_rotations, largest_difference, static_joint_rotations
from lib.given.mocap import course_file, load_trial
from lib.given.rotation_tools import SEQUENCES
from lib.rotations import Ang2Rot, RotAngConvFix, RotFormula, Rot2Ang
from lib.segments import CoordFoot, CoordG2L, CoordL2G, CoordPelvis, CoordShank, CoordThigh

SPEC = {c.id: c for c in lib_course.CHECKS}
#: Frames of the synthetic subject's walk (one gait cycle; tools/synthetic_subject.py)
SYNTHETIC_FRAMES = 60
#: how far from gimbal lock (degrees) the near-lock checks put t2 (rot2ang-near); the edition's tests go as near
#: (tests/helpers.py CHECKED_NEAREST)
NEAR_LOCK_OFFSETS = 10.0 ** -np.arange(1, 8)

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


def formula_call(sequence: str, points: np.ndarray, label: str | None = None) -> Call:
    """RotFormula(sequence) evaluated at ``points`` (radians, one column per symbol)."""
    import sympy as sp

    n = len(sequence)
    pts = points[:, :n]
    f = sp.lambdify(sp.symbols(f"t1:{n + 1}"), RotFormula(sequence), "numpy")
    values = np.stack([np.array(f(*p), dtype=float) for p in pts])
    return Call([sequence], {}, label or f"'{sequence}'", "formula", output="formula",
                data={"points": pts, "expected": values, "nsym": np.array(n)})


# --------------------------------------------------------------------------- the checks


class Builder:
    """The calls of each check: ``public[id]`` and ``hidden[id]``, from two seeded generators.

    Public calls of the handout's quantities (segment frames, joint matrices and their angles, ``Rs``,
    ``Rc1``/``Rc2``) run on the synthetic subject (:mod:`synthetic_subject`, seeded by the public seed):
    the public data that ships is no answer key of the homework.  Hidden calls may use the course's trial
    (``walking.c3d``, ``subcali.c3d``): they never ship.
    """

    def __init__(self, course):
        self.walk = load_trial(course_file("walking.c3d")).markers
        self.static = load_trial(course_file("subcali.c3d")).markers
        self.segments = {side: segment_rotations(self.walk, side) for side in "LR"}
        self.static_segments = {side: segment_rotations(self.static, side) for side in "LR"}
        self.course = {side: joint_rotations(self.segments[side]) for side in "LR"}
        self.static_joints = {side: static_joint_rotations(self.static_segments[side]) for side in "LR"}
        rng = np.random.default_rng(course.public_seed_of("synthetic-subject"))
        self.synthetic_walk, self.synthetic_static = synthetic_subject.subject(rng, SYNTHETIC_FRAMES)
        self.synthetic = {side: segment_rotations(self.synthetic_walk, side) for side in "LR"}
        self.synthetic_static_segments = {side: segment_rotations(self.synthetic_static, side) for side in "LR"}
        self.synthetic_joints = {side: joint_rotations(self.synthetic[side]) for side in "LR"}
        self.synthetic_static_joints = {side: static_joint_rotations(self.synthetic_static_segments[side])
                                        for side in "LR"}

    # -- RotFormula
    def formula(self, rng, sequences, hidden=False):
        points = rng.uniform(-np.pi, np.pi, (5, 8))
        return [formula_call(s, points, (f"hidden · '{s}'" if hidden else None)) for s in sequences]

    # -- Ang2Rot and the angles -> matrices directions
    def a2m(self, theta, sequences, label="", degrees=True):
        kwargs = {} if degrees else {"degrees": False}
        return [Call([theta, s], kwargs, f"{label}'{s}'", "matrices",
                     data={"expected": Ang2Rot(theta, s, degrees=degrees)}) for s in sequences]

    def fix_a2m(self, theta, sequences, label="", degrees=True):
        # a [3, 3] input is three frames (the warning says so)
        kwargs = {} if degrees else {"degrees": False}
        return [Call([theta, s], dict(kwargs), f"{label}'{s}'", "matrices",
                     data={"expected": quiet(RotAngConvFix, theta, s, degrees=degrees)}) for s in sequences]

    # -- Rot2Ang and the matrices -> angles directions
    def m2a(self, R, sequences, label="", judge="angles", fixed=False, **kwargs):
        calls = []
        for s in sequences:
            data = angle_data(R, s, fixed)
            if kwargs.get("degrees") is False:
                data["unit"] = np.array("rad")  # the judge reads the result in degrees
            calls.append(Call([R, s], dict(kwargs), f"{label}'{s}'", judge, data=data))
        return calls

    def near_lock(self, rng, sequence, n=7):
        proper = sequence[0] == sequence[2]
        rows = []
        for d in NEAR_LOCK_OFFSETS:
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

    def synthetic_frames(self, frames):
        return {name: m[frames] for name, m in self.synthetic_walk.items()}

    def moved_frames(self, rng, n=12):
        """Held-back frames: walking.c3d frames, each moved by its own random rigid motion."""
        frames = np.sort(rng.choice(len(next(iter(self.walk.values()))), n, replace=False))
        Q = random_rotations(rng, n)
        T = rng.uniform(-3000, 3000, (n, 3))
        return {name: np.einsum("fij,fj->fi", Q, m[frames]) + T for name, m in self.walk.items()}

    def coord_g2l(self, rng, n=25, label=""):
        R, V, P = random_rotations(rng, n), rng.uniform(-2000, 2000, (n, 3)), rng.uniform(-2000, 2000, (n, 3))
        return [Call([R, V, P], {}, label + f"[{n}, 3] points", "points", data={"expected": CoordG2L(R, V, P)})]

    def coord_l2g(self, rng, n=25, label=""):
        R, V, P = random_rotations(rng, n), rng.uniform(-2000, 2000, (n, 3)), rng.uniform(-500, 500, (n, 3))
        return [Call([R, V, P], {}, label + f"[{n}, 3] points", "points", data={"expected": CoordL2G(R, V, P)})]

    # -- joints
    def joints_calls(self, Rg2: dict, label: str, gaps: bool = False) -> list[Call]:
        expected = joint_rotations(Rg2)
        return [Call([Rg2], {}, f"{label}, {joint}", "matrices", output=f"joint:{joint}",
                     data={"expected": expected[joint]}, error_tag="nan-frames" if gaps else None) for joint in JOINTS]

    def static_calls(self, Rg2: dict, label: str, gaps: bool = False) -> list[Call]:
        expected = static_joint_rotations(Rg2)
        return [Call([Rg2], {}, f"{label}, {joint}", "matrices", output=f"static:{joint}",
                     data={"expected": expected[joint][np.newaxis]}, error_tag="nan-frames" if gaps else None)
                for joint in JOINTS]

    def static_frames(self, rng, source: dict, side: str, n: int, gaps, spread: float = 0.01) -> dict:
        """A static trial of ``n`` frames from a one-frame one (``source``: the segment matrices of the synthetic
        subject's or subcali.c3d's): each frame seen in its own random global orientation, each segment wobbling
        by about ``spread`` rad; the frames ``gaps`` NaN."""
        Q = random_rotations(rng, n)
        out = {}
        for segment, R in source[side].items():
            wobble = Ang2Rot(np.rad2deg(rng.normal(0.0, spread, (n, 3))), "zxy")
            out[segment] = Q @ R[0] @ wobble
            out[segment][list(gaps)] = np.nan
        return out

    def moved_segments(self, rng, side: str, n: int = 20) -> dict:
        """Segment matrices of ``n`` walking.c3d frames, each frame turned by its own random global rotation."""
        frames = np.sort(rng.choice(len(self.segments[side]["pelvis"]), n, replace=False))
        Q = random_rotations(rng, n)
        return {segment: Q @ R[frames] for segment, R in self.segments[side].items()}

    @staticmethod
    def curves(rng, n: int = 130):
        """Two angle curves (deg) and a window: the largest ``|after - before|`` inside the window is negative,
        a larger one lies outside it, the next largest inside has the other sign, two NaN frames before it."""
        t = np.arange(n)
        before = sum(rng.uniform(5, 30) * np.sin(2 * np.pi * (k + 1) * t / 100 + rng.uniform(0, 2 * np.pi))
                     for k in range(3))
        offset = rng.uniform(-4, 4) + rng.uniform(1, 3) * np.sin(2 * np.pi * t / 100 + rng.uniform(0, 2 * np.pi))
        within = (t >= 10) & (t < n - 10)
        k0 = int(rng.integers(25, n - 20))
        offset[k0] = -rng.uniform(12, 15)
        offset[k0 + 3] = rng.uniform(9, 11)
        offset[int(rng.integers(0, 8))] = rng.uniform(20, 25)
        after = before + offset
        before[k0 - 5] = np.nan
        after[k0 - 2] = np.nan
        return before, after, within

    @staticmethod
    def largest_call(before, after, within, label) -> Call:
        k, d = largest_difference(before, after, within=within)
        kwargs = {} if within is None else {"within": within}
        return Call([before, after], kwargs, label, "largest", data={"expected": np.array([k, d])})

    def offset(self, Rs, Rd, method, label):
        kwargs = {"method": method} if method == 2 else {}
        expected = Rs.T @ Rd if method == 1 else Rd @ Rs.T
        return Call([Rs, Rd], kwargs, label, "matrices", data={"expected": expected})

    # -- hidden inputs from the course's data that still follow the secret (issue 35)
    @staticmethod
    def jittered(rng, R, n=None, degrees=2.0):
        """``n`` frames of ``R`` (drawn, in order; all of them when None) each turned by its own small random
        rotation (about ``degrees``): the course trial's ranges, values no installation shares."""
        frames = np.sort(rng.choice(len(R), n, replace=False)) if n else np.arange(len(R))
        return R[frames] @ Ang2Rot(rng.normal(0.0, degrees, (len(frames), 3)), "zxy")

    @staticmethod
    def moved(rng, markers: dict) -> dict:
        """Every frame of ``markers`` moved by its own random rigid motion (a static trial seen anew)."""
        n = len(next(iter(markers.values())))
        Q, T = random_rotations(rng, n), rng.uniform(-3000, 3000, (n, 3))
        return {name: np.einsum("fij,fj->fi", Q, m) + T for name, m in markers.items()}



# --------------------------------------------------------------------------- one builder per check id

#: check id -> ``builder(b, rng, hidden, h)``: the calls of that check (``b`` a :class:`Builder`, ``h`` the
#: label prefix of a hidden call).  Every id of :data:`lib.given.course.CHECKS` has exactly one (a test says so).
BUILDERS: dict = {}


def builds(*check_ids: str):
    """Register the decorated function as the builder of ``check_ids`` (beside the spec's id, never by position)."""
    def register(func):
        for check_id in check_ids:
            if check_id in BUILDERS:
                raise ValueError(f"two builders for check {check_id!r}")
            BUILDERS[check_id] = func
        return func
    return register


@builds("formula-zxy", "formula-yxy", "formula-12", "formula-any")
def _formula(b, rng, hidden, h, check_id):
    # hidden, the 12 sequences' formulas are not asked again in full: six of them, drawn, at other points
    # (a symbolic result is the same wherever it is evaluated; RotFormula's sympy work is most of a grading)
    twelve = [str(s) for s in rng.choice(SEQUENCES, 6, replace=False)] if hidden else list(SEQUENCES)
    sequences = {"formula-zxy": ["zxy"], "formula-yxy": ["yxy"], "formula-12": twelve,
                 "formula-any": ["zyxzy", "yy", "xzxzxz", "z"] if hidden else ["xyzx", "zz", "x"]}[check_id]
    return b.formula(rng, sequences, hidden)


@builds("ang2rot-12")
def _ang2rot(b, rng, hidden, h, check_id):
    calls = b.a2m(rng.uniform(-180, 180, (40, 3)), SEQUENCES, h)
    if hidden:  # angles beyond one turn are angles too
        calls += b.a2m(rng.uniform(-720, 720, (20, 3)), ["zxy", "yzy"], "hidden · beyond ±180 deg, ")
    return calls


@builds("ang2rot-gaps")
def _ang2rot_gaps(b, rng, hidden, h, check_id):
    theta = b.with_gap(rng.uniform(-180, 180, (6, 3)))
    return [Call([theta, s], {}, f"{h}'{s}', frame 2 NaN", "matrices", data={"expected": Ang2Rot(theta, s)},
                 error_tag="nan-frames") for s in ("zxy", "xzx")]


@builds("ang2rot-one")
def _ang2rot_one(b, rng, hidden, h, check_id):
    theta = rng.uniform(-180, 180, (1, 3))
    one, triple = ("xzy", "zyz") if hidden else ("zxy", "yxy")
    return [Call([theta, one], {}, f"{h}[1, 3] '{one}'", "matrices", data={"expected": Ang2Rot(theta, one)}),
            Call([theta[0], triple], {}, f"{h}[3] '{triple}'", "matrices",
                 data={"expected": Ang2Rot(theta[0], triple), "single": np.array(True)})]


@builds("ang2rot-radians")
def _ang2rot_radians(b, rng, hidden, h, check_id):
    return b.a2m(rng.uniform(-np.pi, np.pi, (20, 3)), ["yzx", "zyz"] if hidden else ["zxy", "xzx"], h, degrees=False)


@builds("rot2ang-solution2")
def _rot2ang_solution2(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 30), SEQUENCES, h, judge="branch2", solution=2)


@builds("rot2ang-radians")
def _rot2ang_radians(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 30), ["xyz", "zxz"] if hidden else ["zxy", "yzy"], h, degrees=False)


@builds("rot2ang-one")
def _rot2ang_one(b, rng, hidden, h, check_id):
    R = random_rotations(rng, 1)
    one, single = ("yxz", "xyx") if hidden else ("zxy", "xzx")
    data = angle_data(R, single)
    data = {k: v[0] if k in ("expected", "sol2") else v for k, v in data.items()} | {"single": np.array(True)}
    return [Call([R, one], {}, f"{h}[1, 3, 3] '{one}'", "angles", data=angle_data(R, one)),
            Call([R[0], single], {}, f"{h}[3, 3] '{single}'", "angles", data=data)]


@builds("convert-one")
def _convert_one(b, rng, hidden, h, check_id):
    R, theta = random_rotations(rng, 1), rng.uniform(-180, 180, (1, 3))
    seq = "yzx" if hidden else "zxy"
    return [Call([R, seq], {}, f"{h}[1, 3, 3] '{seq}' -> angles", "angles", data=angle_data(R, seq)),
            Call([theta, seq], {}, f"{h}[1, 3] '{seq}' -> matrices", "matrices", data={"expected": Ang2Rot(theta, seq)})]


@builds("rot2ang-12")
def _rot2ang(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 60), SEQUENCES, h)


@builds("rot2ang-branch")
def _rot2ang_branch(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 40), SEQUENCES, h, judge="branch")


@builds("rot2ang-near")
def _rot2ang_near(b, rng, hidden, h, check_id):
    if hidden:
        return [c for s in ("yxy", "xyz", "zyz", "yzx") for c in b.m2a(b.near_lock(rng, s), [s], h)]
    return b.m2a(b.near_lock(rng, "zxy"), ["zxy"])


@builds("rot2ang-lock")
def _rot2ang_lock(b, rng, hidden, h, check_id):
    if hidden:
        return [c for s in SEQUENCES for c in b.m2a(b.at_lock(rng, s, n=2), [s], "hidden · at lock, ")]
    combos = np.array([[30, 90, 20], [-40, -90, 10], [100, 90, -60]], float)
    return b.m2a(b.at_lock(rng, "zxy", combos), ["zxy"])


@builds("rot2ang-course")
def _rot2ang_course(b, rng, hidden, h, check_id):
    if hidden:  # the course trial's left side: drawn frames, each turned a little (they follow the secret)
        return b.m2a(np.concatenate([b.jittered(rng, b.course["L"][j], 40) for j in ("hip", "knee", "ankle")]),
                     ["zxy", "yxz"], h)
    return b.m2a(np.concatenate([b.synthetic_joints["R"][j] for j in ("hip", "knee", "ankle")]), ["zxy"],
                 "synthetic subject, ")


@builds("rot2ang-gaps")
def _rot2ang_gaps(b, rng, hidden, h, check_id):
    R = b.with_gap(random_rotations(rng, 6))
    R[4, 0, 0] = np.nan  # one element of a frame (one zxy's angles do not read): the frame is a gap all the same
    return [Call([R, s], {}, f"{h}'{s}', frame 2 NaN, frame 4 one NaN element", "angles", data=angle_data(R, s),
                 error_tag="nan-frames") for s in ("zxy", "yxy")]


@builds("convert-m2a")
def _convert_m2a(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 30), ["yzx", "xyx"] if hidden else ["zxy"], h)


@builds("convert-a2m")
def _convert_a2m(b, rng, hidden, h, check_id):
    return b.a2m(rng.uniform(-180, 180, (40, 3)), ["zxy", "zyz"] if hidden else ["yxy"], h)


@builds("convert-three", "fix-three")
def _three(b, rng, hidden, h, check_id):
    three = rng.uniform(-60, 60, (3, 3))
    inputs = [(three, "")]
    if hidden:  # angles that also happen to form a rotation matrix
        inputs = [(three, "hidden · "), (random_rotations(rng, 1)[0], "hidden · a rotation matrix as three frames "
                                                                       "of angles, ")]
    build, seq = (b.a2m, ["zxy"]) if check_id == "convert-three" else (b.fix_a2m, ["yxz"])
    calls = [c for a, lab in inputs for c in build(a, seq, lab)]
    for c in calls:
        c.error_tag = "three-frames"
    return calls


@builds("convert-twice")
def _convert_twice(b, rng, hidden, h, check_id):
    R, label = (b.jittered(rng, b.course["L"]["knee"]), "hidden · lRt2s") if hidden else \
        (b.synthetic_joints["R"]["knee"], "synthetic subject's rRt2s")
    # the first step is judged too: a function that hands its input back would pass the round trip alone
    return [Call([R, "zxy"], {}, f"{label} -> angles", "angles", data=angle_data(R, "zxy")),
            Call([ResultOf(0), "zxy"], {}, f"{label} -> angles -> matrices", "matrices", data={"expected": R})]


@builds("convert-radians")
def _convert_radians(b, rng, hidden, h, check_id):
    """degrees=False in both directions: matrices -> angles (radians) and angles (radians) -> matrices."""
    to_angles, to_matrices = (["xzy", "zyz"], ["yzx", "xyx"]) if hidden else (["zxy"], ["yxy"])
    return (b.m2a(random_rotations(rng, 20), to_angles, f"{h}matrices -> radians, ", degrees=False)
            + b.a2m(rng.uniform(-np.pi, np.pi, (20, 3)), to_matrices, f"{h}radians -> matrices, ", degrees=False))


# RotAngConvFix's two directions are two checks: each reverses the sequence and the columns in its own lines, so a
# mistake in one direction's lines is diagnosed on its own
@builds("fix-m2a-radians")
def _fix_m2a_radians(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 20), ["xzy", "zyz"] if hidden else ["zxy", "yxy"], h, fixed=True,
                 degrees=False)


@builds("fix-a2m-radians")
def _fix_a2m_radians(b, rng, hidden, h, check_id):
    return b.fix_a2m(rng.uniform(-np.pi, np.pi, (20, 3)), ["yzx", "xyx"] if hidden else ["zxy", "yxy"], h,
                     degrees=False)


@builds("fix-a2m")
def _fix_a2m(b, rng, hidden, h, check_id):
    return b.fix_a2m(rng.uniform(-180, 180, (40, 3)), SEQUENCES, h)


@builds("fix-m2a")
def _fix_m2a(b, rng, hidden, h, check_id):
    return b.m2a(random_rotations(rng, 30), SEQUENCES, h, fixed=True)


@builds("joints-course")
def _joints(b, rng, hidden, h, check_id):
    # the public data are the right side's (as in rot2ang-course), the hidden the left side's
    if hidden:
        calls = b.joints_calls(b.moved_segments(rng, "L"), "hidden · side L, moved frames")
        rand = {segment: random_rotations(rng, 15) for segment in SEGMENTS}
        return calls + b.joints_calls(rand, "hidden · random segment matrices")
    return b.joints_calls(b.synthetic["R"], "synthetic subject, side R")


@builds("joints-gaps")
def _joints_gaps(b, rng, hidden, h, check_id):
    Rg2 = b.moved_segments(rng, "L", 8) if hidden else {k: R[:8].copy() for k, R in b.synthetic["R"].items()}
    Rg2["thigh"][2] = np.nan
    return b.joints_calls(Rg2, f"{h}side L, moved frames, thigh NaN in frame 2" if hidden else
                          "synthetic subject, side R, thigh NaN in frame 2", gaps=True)


@builds("static-course")
def _static(b, rng, hidden, h, check_id):
    # the posture turned by a random global rotation (which leaves Rs unchanged): the segment matrices of
    # subcali.c3d are the hidden part of the segment checks.  Public: the right side; hidden: the left side,
    # and one left walking frame as a one-frame static trial.
    Q = random_rotations(rng, 1)
    if hidden:
        frame = int(rng.integers(0, 159))
        return (b.static_calls({k: Q @ R for k, R in b.static_segments["L"].items()}, "hidden · side L, turned")
                + b.static_calls({k: Q @ R[[frame]] for k, R in b.segments["L"].items()},
                                 "hidden · side L, one walking frame turned"))
    return b.static_calls({k: Q @ R for k, R in b.synthetic_static_segments["R"].items()},
                          "synthetic subject's static trial, side R, turned")


@builds("static-frames")
def _static_frames(b, rng, hidden, h, check_id):
    if hidden:
        return b.static_calls(b.static_frames(rng, b.static_segments, "L", 8, gaps=(0, 5)),
                              "hidden · side L, 8 frames, 0 and 5 NaN", gaps=True)
    return b.static_calls(b.static_frames(rng, b.synthetic_static_segments, "R", 6, gaps=(3,)),
                          "synthetic subject, side R, 6 frames, frame 3 NaN", gaps=True)


@builds("largest-diff")
def _largest(b, rng, hidden, h, check_id):
    calls = []
    for k in range(3 if hidden else 1):
        before, after, within = b.curves(rng)
        # all frames first: there the largest difference is positive (see Builder.curves)
        # the window leaves the largest difference of all frames out (a window not used is seen); the other frames
        # hold it (a window used the wrong way round is told from one not used)
        calls += [b.largest_call(before, after, None, f"{h}curve {k + 1}, all frames"),
                  b.largest_call(before, after, within, f"{h}curve {k + 1}, within the window"),
                  b.largest_call(before, after, ~within, f"{h}curve {k + 1}, within the other frames")]
    return calls


@builds("offset-rc1", "offset-rc2")
def _offset(b, rng, hidden, h, check_id):
    method = 1 if check_id == "offset-rc1" else 2
    if hidden:  # the course trial's left hip, each matrix turned a little (they follow the secret)
        Rs, Rd = b.jittered(rng, b.static_joints["L"]["hip"][np.newaxis])[0], b.jittered(rng, b.course["L"]["hip"], 60)
        return [b.offset(Rs, Rd, method, f"{h}L hip")]
    return [b.offset(b.synthetic_static_joints["R"]["knee"], b.synthetic_joints["R"]["knee"], method,
                     "synthetic subject, R knee")]


@builds("offset-gaps")
def _offset_gaps(b, rng, hidden, h, check_id):
    if hidden:  # the course trial's left ankle, turned a little (it follows the secret)
        Rs = b.jittered(rng, b.static_joints["L"]["ankle"][np.newaxis])[0]
        call = b.offset(Rs, b.with_gap(b.jittered(rng, b.course["L"]["ankle"], 8)), 1,
                        f"{h}left ankle, frame 2 NaN")
    else:
        Rd = b.with_gap(b.synthetic_joints["R"]["ankle"][:8])
        call = b.offset(b.synthetic_static_joints["R"]["ankle"], Rd, 1, "synthetic subject, right ankle, frame 2 NaN")
    call.error_tag = "nan-frames"
    return [call]


@builds("pelvis", "thigh", "shank", "foot")
def _segment(b, rng, hidden, h, check_id):
    function = SPEC[check_id].function
    if hidden:
        markers = b.moved_frames(rng)
        calls = [b.frames_call(function, markers, s, f"hidden · side {s}, moved frames") for s in "LR"]
        return calls + [b.frames_call(function, b.moved(rng, b.static), s, f"hidden · side {s}, subcali.c3d moved")
                        for s in "LR"]
    markers = b.synthetic_frames(np.arange(0, SYNTHETIC_FRAMES, 3))
    return [b.frames_call(function, markers, s, f"synthetic subject, side {s}") for s in "LR"]


@builds("thigh-gaps")
def _thigh_gaps(b, rng, hidden, h, check_id):
    markers = b.moved_frames(rng, 5) if hidden else b.synthetic_frames(np.arange(0, 40, 8))
    markers["LLFC"] = b.with_gap(markers["LLFC"])
    return [b.frames_call("CoordThigh", markers, "L", f"{h}side L, LLFC missing in frame 2" if hidden else
                          "synthetic subject, side L, LLFC missing in frame 2", gaps=True)]


@builds("g2l")
def _g2l(b, rng, hidden, h, check_id):
    return b.coord_g2l(rng, label=h)


@builds("l2g")
def _l2g(b, rng, hidden, h, check_id):
    return b.coord_l2g(rng, label=h)


def build(hidden: bool = False, course=None, secret: str | None = None) -> list[Check]:
    """Every check of :data:`lib.given.course.CHECKS`; ``hidden=True`` appends each graded check's hidden calls.

    Each check draws from its own generator, seeded by a hash of its id and the
    public seed (``course.toml``) or the course's secret (:mod:`course_secret`;
    ``secret`` overrides it), never by its position: adding, removing or moving a
    check leaves every other check's data unchanged.  Points come from the course.
    """
    course = course or lib_course.current()
    builder = Builder(course)
    checks = []
    for spec in lib_course.CHECKS:
        make = BUILDERS[spec.id]
        calls = make(builder, np.random.default_rng(course.public_seed_of(spec.id)), False, "", spec.id)
        if hidden:  # the 0-point checks too: every hidden input follows the secret
            seed = lib_course.seed_of(secret if secret is not None else course_secret.secret(), spec.id)
            extra = make(builder, np.random.default_rng(seed), True, "hidden · ", spec.id)
            for call in extra:  # a hidden call's ResultOf counts from the first hidden call
                call.args = [ResultOf(a.call + len(calls)) if isinstance(a, ResultOf) else a for a in call.args]
                call.hidden = True
            calls += extra
        for k, call in enumerate(calls):  # the modelled mistakes, when first needed (Call.digests; digest_cache): a
            if call.judge is None or any(isinstance(a, ResultOf) for a in call.args):  # failing call, or saving
                continue
            seed = zlib.crc32(f"{spec.id}/{k}".encode())
            call.model = (lambda f=spec.function, c=call, sd=seed:
                          digest_cache.cached(f, c, sd, lambda: model_digests(f, c, sd)))
        checks.append(Check(spec.id, spec.function, spec.exercise, course.points_of(spec.id), spec.what, calls))
    return checks


def model_digests(function: str, call: Call, seed: int) -> mistakes.Digests | None:
    """What the modelled mistakes of ``function`` (:mod:`error_model`) return on ``call``, as the self-check keeps
    it (:class:`lib.given.mistakes.Digests`)."""
    args, kwargs = list(call.args), dict(call.kwargs)
    if call.output == "formula":  # the model evaluates RotFormula's matrices at the call's points itself
        args = [call.args[0], call.data["points"]]

    def normalize(result):
        try:
            if call.output == "formula":
                n = len(call.args[0])
                return {"symbols": [f"t{k + 1}" for k in range(n)], "shape": [3, 3], "values": np.asarray(result)}
            return catalogue.normalize(result, call.output, call.data)
        except (TypeError, ValueError):
            return None

    def same(a, b):
        try:
            ca, cb = mistakes.canonical(a, call.judge), mistakes.canonical(b, call.judge)
        except (TypeError, ValueError, IndexError):
            return False
        return ca.shape == cb.shape and bool(np.allclose(ca, cb, rtol=0, atol=1e-9, equal_nan=True))

    found = error_model.results(function, args, kwargs, normalize, same)
    return mistakes.make(found, catalogue.expected_shape(call), lambda got: catalogue.wrong_frames(call, got),
                         call.judge, seed, bool(call.data.get("single", False)))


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
