"""The error model: the realistic ways to get each graded function wrong, as small rewrites of the reference.

Instructor's tool (it uses the reference solution; nothing of it ships).  For each
graded function, :data:`MODEL` lists its *mistakes* -- each a tag of
:data:`lib.given.catalogue.TAGS` -- and :func:`results` computes what the
function returns with one mistake, or with two of different kinds, on one call's
inputs.  ``tools/check_cases.py`` stores a digest of each of these results beside
every public call (``make check-data``) and computes them again for the hidden
calls at grading; :mod:`lib.given.catalogue` gives a diagnosis only when one of
them *reproduces* the student's result on the failing case, so every diagnosis is
a mistake shown to produce exactly what the student's code produced.

A mistake is a flag of a rewrite of the reference: an elemental matrix's sin
signs flipped, a product's order reversed, an operand order of a cross product
swapped, a matrix element's index from the handout's example, ``atan`` for
``atan2``, degrees and radians mixed on one output, the sequence or the columns
not reversed, one side's sign, a frame skipped or shifted, the mean of angles or a
QR factor for the mean rotation, the difference of magnitudes for the magnitude of
the difference, the window's indices, ...  Where a function calls another graded
function (``RotAngConvert`` calls ``Rot2Ang`` and ``Ang2Rot``), that function's
mistakes are modelled inside it too (``Ang2Rot:radians``).

Results that equal the reference's are left out: a mistake that changes nothing
on these inputs says nothing about them.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Mapping

import numpy as np

from lib.given.anatomy import JOINTS, SEGMENTS, side_prefix
from lib.given.rotation_tools import LOCK_TOL
from lib.joints import _mean_rotation, joint_rotations, largest_difference, static_joint_rotations
from lib.rotations import Ang2Rot, JointAngOffset, Rot2Ang
from lib.segments import CoordFoot, CoordG2L, CoordL2G, CoordPelvis, CoordShank, CoordThigh

AXES = "xyz"


def _quiet(func, *args, **kwargs):
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return func(*args, **kwargs)


def _eps(a: int, b: int, c: int) -> int:
    """ε_abc for axis indices: +1 cyclic, -1 anticyclic, 0 repeated."""
    return (a - b) * (b - c) * (c - a) // 2


def _wrap(deg):
    return (np.asarray(deg, dtype=float) + 180.0) % 360.0 - 180.0


# --------------------------------------------------------------------------- generic rewrites of a stack


#: Rewrites of a result stacked over frames (``[nframes, ...]``): a loop's bounds or indices off by one.
FRAME_MISTAKES = ("skipped-frame", "skipped-first-frame", "frame-shift", "frame-shift-wrap", "frame-shift-back")


def _frames(out: np.ndarray, flag: str) -> np.ndarray:
    out = np.array(out, dtype=float)
    if out.ndim == 0 or (len(out) < 2 and flag.startswith("frame-shift")):
        return out
    if flag == "skipped-frame":  # the loop stops one frame early: the preallocated last frame stays 0
        out[-1] = 0.0
    elif flag == "skipped-first-frame":  # the loop starts at 1
        out[0] = 0.0
    elif flag == "frame-shift":  # out[k] = f(x[k + 1]): the last frame stays 0
        out[:-1], out[-1] = out[1:].copy(), 0.0
    elif flag == "frame-shift-wrap":  # out[k] = f(x[(k + 1) % n])
        out = np.roll(out, -1, axis=0)
    elif flag == "frame-shift-back":  # out[k] = f(x[k - 1]): x[-1] is the last frame
        out = np.roll(out, 1, axis=0)
    return out


#: Rewrites of a result's shape
SHAPE_MISTAKES = ("squeeze", "keeps-stack")


# --------------------------------------------------------------------------- elemental matrices


def _elemental(axis: int, t: np.ndarray, sign: float = 1.0) -> np.ndarray:
    """R_axis(t) for each t (radians), [n, 3, 3]; ``sign=-1``: the sin signs flipped (R_axis(-t))."""
    c, s = np.cos(t), sign * np.sin(t)
    u, v = (axis + 1) % 3, (axis + 2) % 3
    R = np.zeros(t.shape + (3, 3))
    R[..., axis, axis] = 1.0
    R[..., u, u], R[..., u, v], R[..., v, u], R[..., v, v] = c, -s, s, c
    return R


def _product(radians: np.ndarray, axes: list[int], flags) -> np.ndarray:
    """``R_a(t1) R_b(t2) ...`` of angles ``[n, len(axes)]`` (radians) with the product's mistakes."""
    factors = []
    for k, axis in enumerate(axes):
        flipped = (f"elemental-sign-{k + 1}" in flags or ("elemental-sign-y" in flags and axis == 1)
                   or "elemental-sign-all" in flags)
        column = k - 1 if f"repeated-angle-{k + 1}" in flags else k  # a copy-paste: the previous factor's angle
        factors.append(_elemental(axis, radians[:, column], -1.0 if flipped else 1.0))
    if "fixed-vs-euler" in flags:  # the factors multiplied the other way round: R_c R_b R_a
        factors = factors[::-1]
    R = np.broadcast_to(np.eye(3), (radians.shape[0], 3, 3)).copy()
    for F in factors:
        R = R @ F
    return np.swapaxes(R, -1, -2) if "transposed" in flags else R


# --------------------------------------------------------------------------- the functions' rewrites


def _ang2rot(flags, theta, sequence, degrees=True):
    t = np.asarray(theta, dtype=float)
    single = t.ndim == 1
    t = np.atleast_2d(t)
    if "column-order" in flags:
        t = t[:, ::-1]
    convert = (degrees or "degrees-ignored" in flags) and "radians" not in flags
    gaps = np.isnan(t).any(axis=1)
    if convert and "degrees-inverted" in flags:  # np.rad2deg for np.deg2rad
        t = np.rad2deg(t)
    elif convert:
        t = np.deg2rad(np.deg2rad(t) if "degrees-twice" in flags else t)
    R = _product(t, [AXES.index(a) for a in sequence.lower()], flags)
    R[gaps] = np.nan
    out = _finish(R, single, flags)
    return np.moveaxis(out, 0, -1) if "matlab-layout" in flags else out  # [3, 3, nframes] (a [3, 3] transposed)


def _finish(out, single: bool, flags):
    """A stacked result made single, squeezed or shifted as the flags say."""
    for flag in FRAME_MISTAKES:
        if flag in flags:
            out = _frames(out, flag)
    if "squeeze" in flags:
        return np.squeeze(out)
    if single and "keeps-stack" not in flags:
        return out[0]
    return out


def _lock_state(R, theta, i, j, k, proper):
    """The frames at gimbal lock (the reference's test), the lock sign ``s`` (only ``t1 + s t3`` is determined
    there) and which of the two locks each frame is at (``True``: t2 = +90° Cardan, 0° proper)."""
    n = 3 - i - j
    locked = np.hypot(R[:, j, k], R[:, n, k]) <= LOCK_TOL
    first = np.cos(theta[:, 1]) > 0 if proper else np.sin(theta[:, 1]) > 0
    t2 = np.where(first, 0.0, np.pi) if proper else np.where(first, np.pi / 2, -np.pi / 2)
    E = _elemental(j, t2)  # R_j(t2) maps e_c to s e_i
    return locked, np.sign(np.round(E[:, i, k])), first


#: Rot2Ang's mistakes at gimbal lock only (the other frames right): what each does to (t1, t3) on the locked frames
LOCK_MISTAKES = ("lock-sign-t1", "lock-sign-t1-case1", "lock-sign-t1-case2", "lock-cos-sign", "lock-t3-sign",
                 "lock-t3-case1", "lock-t3-case2")


def _at_lock(theta, flags, locked, s, first):
    for flag in LOCK_MISTAKES:
        if flag not in flags:
            continue
        case = {"case1": first, "case2": ~first}.get(flag.rsplit("-", 1)[-1], np.ones_like(first))
        where = locked & case
        if flag.startswith("lock-sign-t1"):  # s1 = -eps R(n, j) at lock: t1 negated there
            theta[where, 0] = -theta[where, 0]
        elif flag == "lock-cos-sign":  # c1 = -R(j, j) at lock: t1 -> 180 - t1
            theta[where, 0] = np.pi - theta[where, 0]
        else:  # t1 = 0 and the rotation put in t3 with the wrong sign (on every locked frame, or one lock only)
            t1 = theta[:, 0].copy()
            theta[locked, 0] = 0.0
            theta[locked, 2] = (s * t1)[locked]
            theta[where, 2] = -theta[where, 2]
    return theta


def _rot2ang(flags, Rot, sequence, solution=1, degrees=True):
    R = np.asarray(Rot, dtype=float)
    single = R.ndim == 2
    R = R.reshape(-1, 3, 3)
    seq = sequence.lower()
    if "transposed" in flags:  # R(i, j) read as R(j, i)
        R = np.swapaxes(R, -1, -2)
    if "fixed-vs-euler" in flags:  # the fixed angles instead: Euler angles of the reversed sequence, reversed
        theta = _rot2ang(set(flags) - {"fixed-vs-euler", "squeeze", "keeps-stack"}, R, seq[::-1], solution,
                         degrees)
        return _finish(np.asarray(theta)[:, ::-1], single, flags)
    i, j, k = (AXES.index(a) for a in seq)
    proper = i == k
    branch = solution
    if "solution-branch" in flags or ("solution-branch-proper" in flags and proper) or (
            "solution-branch-cardan" in flags and not proper):
        branch = 3 - solution
    elif "solution-ignored" in flags:
        branch = 1
    theta = np.deg2rad(_quiet(Rot2Ang, R, seq, solution=branch))  # radians, the reference's
    if solution == 2:  # solution 2 with some angles still of solution 1
        kept = {"solution2-t2-only": [0, 2], "solution2-t1-kept": [0], "solution2-t3-kept": [2],
                "solution2-t2-kept-proper" if proper else "solution2-t2-kept": [1]}
        for flag, columns in kept.items():
            if flag in flags:
                theta[:, columns] = np.deg2rad(_quiet(Rot2Ang, R, seq, solution=1))[:, columns]
    n = 3 - i - j
    # the frames at gimbal lock, where t1 and t3 come from the lock's own lines (t3 = 0), not the general formulas
    free = ~(np.hypot(R[:, j, k], R[:, n, k]) <= LOCK_TOL)
    for col in range(3):
        if f"transposed-t{col + 1}" in flags:  # one formula's elements read as R(j, i)
            where = slice(None) if col == 1 else free
            theta[where, col] = np.deg2rad(_quiet(Rot2Ang, np.swapaxes(R, -1, -2), seq, solution=branch))[where, col]
    eps = _eps(i, j, n) if proper else _eps(i, j, k)
    example = -1 if proper else 1  # the handout's yxy and zxy
    if eps != example:
        # the sign of the handout's example (zxy for Cardan, yxy for proper Euler) used for every sequence, in all
        # of the formulas or in one (t1, t2 or t3)
        if proper:
            for col in (0, 2):
                if {"epsilon-of-example-proper", f"epsilon-of-example-proper-t{col + 1}"} & set(flags):
                    theta[:, col] = np.pi - theta[:, col]
        else:
            for col in range(3):
                if {"epsilon-of-example", f"epsilon-of-example-t{col + 1}"} & set(flags):
                    theta[:, col] = -theta[:, col]
    if f"element-of-example{'-proper' if proper else ''}" in flags:
        # t2 from the element the handout's example uses (zxy's R(3,2), yxy's R(2,2)), for every sequence
        if proper:
            theta[:, 1] = (1.0 if branch == 1 else -1.0) * np.arccos(np.clip(R[:, 1, 1], -1.0, 1.0))
        else:
            a = np.arcsin(np.clip(R[:, 2, 1], -1.0, 1.0))
            theta[:, 1] = a if branch == 1 else np.where(a >= 0, np.pi - a, -np.pi - a)
    if "no-lock-convention" in flags:  # the inverse formulas as they stand: atan2(0, 0) at lock
        s = 1.0 if branch == 1 else -1.0
        if proper:
            y1, x1, y3, x3 = R[:, j, i], -eps * R[:, n, i], R[:, i, j], eps * R[:, i, n]
            locked = np.hypot(R[:, j, i], R[:, n, i]) <= LOCK_TOL
        else:
            y1, x1, y3, x3 = -eps * R[:, j, k], R[:, k, k], -eps * R[:, i, j], R[:, i, i]
            locked = np.hypot(R[:, j, k], R[:, k, k]) <= LOCK_TOL
        theta[locked, 0] = np.arctan2(s * y1, s * x1)[locked]
        theta[locked, 2] = np.arctan2(s * y3, s * x3)[locked]
    if set(LOCK_MISTAKES) & set(flags):
        theta = _at_lock(theta, flags, *_lock_state(R, theta, i, j, k, proper))
    for col in (0, 2):
        if f"quadrant-t{col + 1}" in flags:  # atan(y / x) for atan2(y, x): the angle folded into (-90, 90)
            theta[:, col] = np.arctan(np.tan(theta[:, col]))
        if f"atan2-swapped-t{col + 1}" in flags:  # atan2(x, y) for atan2(y, x): 90 deg - t (the lock's lines right)
            theta[free, col] = np.pi / 2 - theta[free, col]
    for col in range(3):
        if f"lost-sign-{col + 1}" in flags:
            theta[:, col] = -theta[:, col]
    convert = (degrees or "degrees-ignored" in flags) and "radians" not in flags
    if convert and "degrees-inverted" in flags:  # np.deg2rad for np.rad2deg (pi / 180 for 180 / pi)
        theta = np.deg2rad(theta)
    elif convert:
        theta = np.rad2deg(np.rad2deg(theta) if "degrees-twice" in flags else theta)
    for col in range(3):
        if f"t{col + 1}-radians" in flags and convert:
            theta[:, col] = np.deg2rad(theta[:, col])
    if "column-order" in flags:
        theta = theta[:, ::-1]
    return _finish(theta, single, flags)


def _is_matrix_input(x, flags) -> bool:
    a = np.asarray(x)
    if "three-frames" in flags:  # [3, 3] taken for one matrix
        return a.shape[-2:] == (3, 3)
    return a.ndim == 3


def _split(flags):
    """A function's own flags, and its callees' (``Ang2Rot:radians``) by callee."""
    own = {f for f in flags if ":" not in f or f.startswith("pair:")}
    callee: dict[str, set] = {}
    for f in flags:
        if ":" in f and not f.startswith("pair:"):
            name, inner = f.split(":", 1)
            callee.setdefault(name, set()).add(inner)
    return own, callee


def _lost_signs(out, flags):
    out = np.array(out, dtype=float)
    for col in range(3):
        if f"lost-sign-{col + 1}" in flags and out.ndim >= 1 and out.shape[-1] == 3:
            out[..., col] = -out[..., col]
    return out


def _convert(flags, Input, sequence, degrees=True):
    own, callee = _split(flags)
    if "degrees-ignored" in own:  # degrees= not passed on to Rot2Ang / Ang2Rot
        degrees = True
    if _is_matrix_input(Input, own):
        out = _lost_signs(_rot2ang(callee.get("Rot2Ang", set()), Input, sequence, degrees=degrees), own)
    else:
        out = _ang2rot(callee.get("Ang2Rot", set()), Input, sequence, degrees=degrees)
    return np.squeeze(out) if "squeeze" in own else out


def _convfix(flags, Input, sequence, degrees=True):
    own, callee = _split(flags)
    seq = sequence.lower()
    if "degrees-ignored" in own:  # degrees= not passed on to Rot2Ang / Ang2Rot
        degrees = True
    euler = seq if {"fixed-vs-euler", "sequence-not-reversed"} & own else seq[::-1]
    flip = not ({"fixed-vs-euler", "columns-not-reversed", "frames-reversed"} & own)

    def reverse(a):  # the columns reversed, or (``[::-1]`` for ``[..., ::-1]``) the frames
        return a[::-1] if "frames-reversed" in own and a.ndim > 1 else a[..., ::-1] if flip else a

    if _is_matrix_input(Input, own):
        out = np.asarray(_rot2ang(callee.get("Rot2Ang", set()), Input, euler, degrees=degrees))
        out = _lost_signs(reverse(out), own)
    else:
        theta = np.asarray(Input, dtype=float)
        out = _ang2rot(callee.get("Ang2Rot", set()), reverse(theta), euler, degrees=degrees)
    return np.squeeze(out) if "squeeze" in own else out


def _offset(flags, Rs, Rd, method=1):
    S, D = np.asarray(Rs, dtype=float), np.asarray(Rd, dtype=float)
    if "method-ignored" in flags:
        method = 1
    if "offset-order" in flags:
        method = 3 - method
    St = S if "missing-transpose" in flags else S.T
    if "rd-transposed" in flags:
        D = np.swapaxes(D, -1, -2)
    if "similarity" in flags:  # the offset removed on both sides
        out = St @ D @ S
    else:
        out = St @ D if method == 1 else D @ St
    if "output-transposed" in flags:
        out = np.swapaxes(out, -1, -2)
    return _finish(out, False, flags)


#: joint_rotations' mistakes of one joint's pair of segments (the others right): ``pair:<joint>:<prox>-<dist>``
PAIR_MISTAKES = tuple(f"pair:{joint}:{a}-{b}" for joint, (p, d) in JOINTS.items() for a in SEGMENTS for b in SEGMENTS
                      if a != b and (a, b) != (p, d))


def _relative(flags, A, B):
    At, Bt = np.swapaxes(A, -1, -2), np.swapaxes(B, -1, -2)
    if "missing-transpose" in flags:
        return A @ B
    if "transposed" in flags:
        return Bt @ A
    if "global-relative" in flags:
        return B @ At
    if "global-relative-2" in flags:
        return A @ Bt
    if "both-transposed" in flags:
        return At @ Bt
    if "product-transposed" in flags:  # (A B)ᵀ
        return Bt @ At
    return At @ B


def _joints(flags, Rg2):
    stacks = {s: np.asarray(Rg2[s], dtype=float) for s in SEGMENTS}
    out = {}
    for joint, (p, d) in JOINTS.items():
        pair = next((f.split(":")[2].split("-") for f in flags if f.startswith(f"pair:{joint}:")), (p, d))
        out[joint] = _finish(_relative(flags, stacks[pair[0]], stacks[pair[1]]), False, flags)
    return out


def _static(flags, Rg2):
    own, callee = _split(flags)
    out = {}
    for joint, R in _joints(callee.get("joint_rotations", set()), Rg2).items():
        valid = ~np.isnan(R).any(axis=(1, 2))
        if "nan-included" in own:
            valid = np.ones(len(R), dtype=bool)
        if "first-frame" in own:
            out[joint] = R[np.flatnonzero(valid)[0]]
            continue
        if "last-frame" in own:
            out[joint] = R[np.flatnonzero(valid)[-1]]
            continue
        if "mean-of-angles" in own:
            theta = _quiet(Rot2Ang, R[valid], "zxy")
            out[joint] = Ang2Rot(theta.mean(axis=0), "zxy")
            continue
        M = R[valid].mean(axis=0)
        if "no-projection" in own:
            out[joint] = M
        elif "qr-projection" in own:
            out[joint] = np.linalg.qr(M)[0]
        elif "gram-schmidt" in own:
            Q, T = np.linalg.qr(M)
            out[joint] = Q * np.sign(np.diag(T))
        elif "column-normalised" in own:  # each column scaled to length 1, nothing more
            out[joint] = M / np.linalg.norm(M, axis=0, keepdims=True)
        elif not np.isfinite(M).all():
            out[joint] = M
        else:
            out[joint] = _quiet(_mean_rotation, R[valid], joint)
    return out


def _largest(flags, before, after, within=None):
    b, a = np.asarray(before, dtype=float), np.asarray(after, dtype=float)
    use_window = within is not None and "outside-window" not in flags
    mask = np.asarray(within, dtype=bool) if use_window else np.ones(b.shape, dtype=bool)
    if "window-inverted" in flags and use_window:  # np.where(within, nan, size): the frames outside it
        mask = ~mask
    if "magnitudes" in flags or "magnitudes-value" in flags:
        size = np.abs(a) - np.abs(b)
    elif "max-not-abs" in flags:
        size = a - b
    else:
        size = np.abs(a - b)
    masked = np.where(mask, size, np.nan)
    if "argmax-nan" in flags:  # np.argmax for np.nanargmax: the first NaN wins
        frame = int(np.argmax(masked))
    else:
        frame = int(np.nanargmax(masked))  # the frame of the whole trial
    value = abs(a[frame]) - abs(b[frame]) if "magnitudes-value" in flags else a[frame] - b[frame]
    if "absolute-difference" in flags:
        value = abs(value)
    if "difference-sign" in flags:
        value = -value
    k = frame
    if "window-index" in flags and use_window:  # the index into the window's frames
        k = int(np.count_nonzero(mask[:frame]))
    if "one-based" in flags:
        k += 1
    if "window-index-both" in flags and use_window:  # the window's index, and the difference read there
        k = int(np.count_nonzero(mask[:frame]))
        value = a[k] - b[k]
    if "outputs-swapped" in flags:
        return float(value), k
    return k, float(value)


# -- the segments: each definition written out with its mistakes

def _unit(v, flags, axis):
    if f"no-unit-{axis}" in flags:
        return v
    with np.errstate(invalid="ignore", divide="ignore"):
        if "norm-of-stack" in flags:  # np.linalg.norm(v): one number, the norm of every frame at once
            return v / np.linalg.norm(v)
        if "norm-over-frames" in flags:  # np.linalg.norm(v, axis=0): per coordinate, over the frames
            return v / np.linalg.norm(v, axis=0, keepdims=True)
        return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _midpoint(p, q, flags, first: str, second: str):
    """``(p + q) / 2`` with its mistakes: one of the two markers for the midpoint, or the half left out."""
    if f"{first}-for-midpoint" in flags:
        return p
    if f"{second}-for-midpoint" in flags:
        return q
    return p + q if "midpoint-no-half" in flags else (p + q) / 2


def _minus_midpoint(a, p, q, flags, first, second):
    """``a - (p + q) / 2`` with its mistakes; the precedence slips ``a - p + q / 2`` and ``a - (p + q / 2)``."""
    if "midpoint-precedence" in flags:
        return a - p + q / 2
    if "midpoint-precedence-2" in flags:
        return a - (p + q / 2)
    return a - _midpoint(p, q, flags, first, second)


def _midpoint_minus(p, q, a, flags, first, second):
    """``(p + q) / 2 - a`` with its mistakes; the precedence slip ``p + q / 2 - a``."""
    if {"midpoint-precedence", "midpoint-precedence-2"} & set(flags):
        return p + q / 2 - a
    return _midpoint(p, q, flags, first, second) - a


def _cross(a, b, flags, axis):
    return np.cross(b, a) if f"cross-swapped-{axis}" in flags else np.cross(a, b)


def _side_sign(S: str, flags) -> float:
    sign = 1.0 if S == "R" else -1.0
    if "side-sign" in flags:  # the right side's sign used on both sides
        sign = 1.0
    if "side-sign-reversed" in flags:
        sign = -sign
    return sign


def _frame_result(flags, x, y, z, origin, names, markers):
    columns = [x, y, z]
    if "column-order" in flags:  # the axes as rows... of the other order: x and z swapped
        columns = [z, y, x]
    R = np.stack(columns, axis=-1)
    if "stacked-first" in flags:  # np.stack([x, y, z]) (axis=0): [3, nframes, 3]
        R = np.stack(columns)
    if "transposed" in flags:  # the axes as rows
        R = np.swapaxes(R, -1, -2)
    gaps = np.zeros(len(markers[0]), dtype=bool)
    for m in markers:
        gaps |= np.isnan(m).any(axis=1)
    if "stacked-first" in flags:
        R[:, gaps] = np.nan
    else:
        R[gaps] = np.nan
    V = np.array(origin, dtype=float)
    V[gaps] = np.nan
    return R, V, {}


def _get(P, names):
    return [np.asarray(P[n], dtype=float) for n in names]


def _pelvis(flags, Pcoord, side):
    S = side_prefix(side)
    other = "L" if S == "R" else "R"
    psi_name = f"{other}PSI" if "other-side-marker" in flags else f"{S}PSI"
    rasi, lasi, asi, psi = _get(Pcoord, ["RASI", "LASI", f"{S}ASI", psi_name])
    z = _unit(lasi - rasi if "side-sign-reversed" in flags else rasi - lasi, flags, "z")
    y = _unit(_cross(z, asi - psi, flags, "y"), flags, "y")
    x = _cross(y, z, flags, "x")
    origin = psi if "origin-wrong" in flags else asi
    return _frame_result(flags, x, y, z, origin, [], [rasi, lasi, asi, psi])


def _thigh(flags, Pcoord, side):
    S = side_prefix(side)
    tro, lfc, mfc = _get(Pcoord, [f"{S}TRO", f"{S}LFC", f"{S}MFC"])
    z = _side_sign(S, flags) * _unit(lfc - mfc, flags, "z")
    knee = mfc if "medial-for-lateral" in flags else lfc
    x = _unit(_cross(tro - knee, z, flags, "x"), flags, "x")
    y = _cross(z, x, flags, "y")
    origin = lfc if "origin-wrong" in flags else tro
    return _frame_result(flags, x, y, z, origin, [], [tro, lfc, mfc])


def _shank(flags, Pcoord, side):
    S = side_prefix(side)
    tt, sha, lma, mma = _get(Pcoord, [f"{S}TT", f"{S}SHA", f"{S}LMA", f"{S}MMA"])
    x = _side_sign(S, flags) * _unit(_cross(sha - mma, lma - mma, flags, "x"), flags, "x")
    z = _unit(_cross(x, _minus_midpoint(tt, lma, mma, flags, "lma", "mma"), flags, "z"), flags, "z")
    y = _cross(z, x, flags, "y")
    origin = _midpoint(lma, mma, flags, "lma", "mma") if "origin-wrong" in flags else tt
    return _frame_result(flags, x, y, z, origin, [], [tt, sha, lma, mma])


def _foot(flags, Pcoord, side):
    S = side_prefix(side)
    hee, foo, toe = _get(Pcoord, [f"{S}HEE", f"{S}FOO", f"{S}TOE"])
    x = _unit(_midpoint_minus(foo, toe, hee, flags, "foo", "toe"), flags, "x")
    y = _side_sign(S, flags) * _unit(_cross(x, foo - toe, flags, "y"), flags, "y")
    z = _cross(x, y, flags, "z")
    origin = toe if "origin-wrong" in flags else hee
    return _frame_result(flags, x, y, z, origin, [], [hee, foo, toe])


def _g2l(flags, Rg2l, Vg2l, P):
    R, V, P = (np.asarray(a, dtype=float) for a in (Rg2l, Vg2l, P))
    if "transposed" in flags:
        return np.einsum("fij,fj->fi", R, P - V)
    if "origin" in flags:
        return np.einsum("fji,fj->fi", R, P) - V
    if "origin-2" in flags:
        return np.einsum("fji,fj->fi", R, P + V)
    if "no-origin" in flags:
        return np.einsum("fji,fj->fi", R, P)
    return np.einsum("fji,fj->fi", R, P - V)


def _l2g(flags, Rg2l, Vg2l, P):
    R, V, P = (np.asarray(a, dtype=float) for a in (Rg2l, Vg2l, P))
    if "transposed" in flags:
        return np.einsum("fji,fj->fi", R, P) + V
    if "origin" in flags:
        return np.einsum("fij,fj->fi", R, P + V)
    if "origin-2" in flags:
        return np.einsum("fij,fj->fi", R, P) - V
    if "no-origin" in flags:
        return np.einsum("fij,fj->fi", R, P)
    return np.einsum("fij,fj->fi", R, P) + V


def _formula(flags, sequence, points):
    """RotFormula(sequence) with its mistakes, evaluated at ``points`` ([n, len(sequence)], radians)."""
    pts = np.asarray(points, dtype=float)
    if "column-order" in flags:
        pts = pts[:, ::-1]
    if "degrees-inside" in flags:  # cos(t * pi / 180): the symbols read as degrees
        pts = np.deg2rad(pts)
    return _product(pts, [AXES.index(a) for a in sequence.lower()], flags)


# --------------------------------------------------------------------------- the model


#: function -> (its rewrite, its mistakes as groups: two mistakes are paired only from different groups)
_SEGMENT_GROUPS = (("side-sign", "side-sign-reversed"), ("cross-swapped-x", "cross-swapped-y", "cross-swapped-z"),
                   ("no-unit-x", "no-unit-y", "no-unit-z", "norm-of-stack", "norm-over-frames"),
                   ("transposed", "column-order", "stacked-first"), ("origin-wrong",))
_ELEMENTAL = ("elemental-sign-1", "elemental-sign-2", "elemental-sign-3", "elemental-sign-y", "elemental-sign-all")
MODEL = {
    "RotFormula": (_formula, (("fixed-vs-euler",), ("column-order",), ("transposed",), ("degrees-inside",),
                              _ELEMENTAL)),
    "Ang2Rot": (_ang2rot, (("radians", "degrees-ignored", "degrees-twice", "degrees-inverted"),
                           ("transposed", "matlab-layout"), ("fixed-vs-euler",), ("column-order",), _ELEMENTAL,
                           ("repeated-angle-2", "repeated-angle-3"))),
    "Rot2Ang": (_rot2ang, (("radians", "t1-radians", "t2-radians", "t3-radians", "degrees-ignored", "degrees-twice",
                            "degrees-inverted"),
                           ("transposed", "transposed-t1", "transposed-t2", "transposed-t3"), ("fixed-vs-euler",),
                           ("column-order",), ("quadrant-t1", "atan2-swapped-t1"), ("quadrant-t3", "atan2-swapped-t3"),
                           ("lost-sign-1", "lost-sign-2", "lost-sign-3"),
                           ("epsilon-of-example", "epsilon-of-example-t1", "epsilon-of-example-t2",
                            "epsilon-of-example-t3"),
                           ("epsilon-of-example-proper", "epsilon-of-example-proper-t1", "epsilon-of-example-proper-t3"),
                           ("element-of-example",), ("element-of-example-proper",),
                           ("solution-branch", "solution-ignored", "solution2-t2-only", "solution2-t1-kept",
                            "solution2-t3-kept"),
                           ("solution-branch-cardan", "solution2-t2-kept"),  # the Cardan sequences' lines only
                           ("solution-branch-proper", "solution2-t2-kept-proper"),  # the proper Euler ones' only
                           ("no-lock-convention",) + LOCK_MISTAKES)),
    "RotAngConvert": (_convert, (("three-frames",), ("squeeze",), ("lost-sign-1", "lost-sign-2", "lost-sign-3"),
                                 ("degrees-ignored",))),
    "RotAngConvFix": (_convfix, (("fixed-vs-euler", "columns-not-reversed", "sequence-not-reversed",
                                  "frames-reversed"),
                                 ("three-frames",), ("squeeze",), ("lost-sign-1", "lost-sign-2", "lost-sign-3"),
                                 ("degrees-ignored",))),
    "JointAngOffset": (_offset, (("offset-order", "method-ignored"), ("missing-transpose",), ("rd-transposed",),
                                 ("similarity",), ("output-transposed",))),
    "joint_rotations": (_joints, (("missing-transpose", "transposed", "global-relative", "global-relative-2",
                                   "both-transposed", "product-transposed"),
                                  PAIR_MISTAKES)),
    "static_joint_rotations": (_static, (("first-frame", "last-frame", "mean-of-angles", "no-projection",
                                          "qr-projection", "gram-schmidt", "column-normalised"), ("nan-included",))),
    "largest_difference": (_largest, (("absolute-difference", "difference-sign"), ("one-based",),
                                      ("window-index", "outside-window", "window-inverted", "window-index-both"),
                                      ("magnitudes", "magnitudes-value", "max-not-abs"), ("argmax-nan",),
                                      ("outputs-swapped",))),
    "CoordPelvis": (_pelvis, _SEGMENT_GROUPS + (("other-side-marker",),)),
    "CoordThigh": (_thigh, _SEGMENT_GROUPS + (("medial-for-lateral",),)),
    "CoordShank": (_shank, _SEGMENT_GROUPS + (("midpoint-precedence", "midpoint-precedence-2", "midpoint-no-half",
                                               "lma-for-midpoint", "mma-for-midpoint"),)),
    "CoordFoot": (_foot, _SEGMENT_GROUPS + (("midpoint-precedence", "midpoint-no-half", "toe-for-midpoint",
                                             "foo-for-midpoint"),)),
    "CoordG2L": (_g2l, (("transposed", "origin", "origin-2", "no-origin"),)),
    "CoordL2G": (_l2g, (("transposed", "origin", "origin-2", "no-origin"),)),
}
#: Where a function calls another graded function: that function's mistakes, modelled inside it.
CALLEES = {"RotAngConvert": ("Ang2Rot", "Rot2Ang"), "RotAngConvFix": ("Ang2Rot", "Rot2Ang"),
           "static_joint_rotations": ("joint_rotations",)}
#: Functions whose results are stacks over frames: a loop's off-by-one mistakes apply to them (alone).
STACKED = {"Ang2Rot", "Rot2Ang", "JointAngOffset", "joint_rotations", "CoordG2L", "CoordL2G"}
#: Functions that give one frame's result for one frame's input (the shape mistakes apply to them, alone).
UNSTACKING = {"Ang2Rot", "Rot2Ang"}


def mistakes(function: str) -> list[tuple[str, ...]]:
    """Every flag set modelled for ``function``: each mistake alone, pairs from different groups, the callees'
    mistakes (``Ang2Rot:radians``), the frame and shape mistakes (alone)."""
    _, groups = MODEL[function]
    singles = [(m,) for group in groups for m in group]
    pairs = [(a, b) for g1, g2 in itertools.combinations(groups, 2) for a in g1 for b in g2]
    sets = singles + pairs
    for callee in CALLEES.get(function, ()):
        sets += [tuple(f"{callee}:{m}" for m in s) for s in mistakes(callee) if not set(s) & set(FRAME_MISTAKES)]
    if function in STACKED:
        sets += [(m,) for m in FRAME_MISTAKES]
    if function in UNSTACKING:
        sets += [(m,) for m in SHAPE_MISTAKES]
    return sets


def tag_of(flags: tuple[str, ...]) -> str:
    """The variant's key: its mistakes joined by ``+`` (``radians+transposed``)."""
    return "+".join(flags)


def rewrite(function: str, flags):
    """``function`` with the mistakes ``flags``, as a function of the graded one's arguments (it raises as it
    would)."""
    do, _ = MODEL[function]

    def mistaken(*args, **kwargs):
        if function == "RotFormula":  # the model's RotFormula evaluates at points; as a function it is symbolic
            raise TypeError("RotFormula's rewrites are evaluated at points (error_model.run), not symbolically")
        return _quiet(do, set(flags), *args, **kwargs)

    return mistaken


def run(function: str, flags, args: list, kwargs: dict):
    """``function`` with the mistakes ``flags`` called on ``args``, ``kwargs``; None where it cannot run."""
    rewrite, _ = MODEL[function]
    try:
        return _quiet(rewrite, set(flags), *args, **kwargs)
    except (ValueError, IndexError, np.linalg.LinAlgError, ZeroDivisionError):
        return None


def results(function: str, args: list, kwargs: dict, normalize, same) -> dict[str, object]:
    """tag -> the normalised result of ``function`` with that mistake (or pair), for one call.

    ``normalize(result)`` puts a result in the form the call's judge compares (None: unusable),
    ``same(a, b)`` says whether two normalised results agree; results that agree with the reference's
    (``run(function, (), ...)``) are left out: that mistake changes nothing here.  Two mistakes with one
    result are both kept (the digests make them one entry)."""
    reference = normalize(run(function, (), args, kwargs))
    kept: dict[str, object] = {}
    for flags in mistakes(function):
        got = run(function, flags, args, kwargs)
        if got is None:
            continue
        got = normalize(got)
        if got is None or same(got, reference):
            continue
        kept[tag_of(flags)] = got
    return kept
