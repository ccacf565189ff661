"""Planted mistakes: each a wrapper around a correct function, appended to the module that defines it.

``PLANTED``: (tag the checks must name, function, module file, source appended).
The source redefines the function in terms of the correct one (kept as ``_ok``), so
exactly one mistake is present.  Used by the self-check tests (tests/test_catalogue.py
in-process, tests/test_student.py through ``python -m lib.given.selfcheck`` in the student
edition) and by the grader's tests.
"""

from __future__ import annotations

import textwrap

ROT, SEG, JNT = "lib/rotations.py", "lib/segments.py", "lib/joints.py"


def _src(text: str) -> str:
    return "\n\n" + textwrap.dedent(text).strip() + "\n"


PLANTED = [
    ("radians", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            return _ok(theta, sequence, degrees=False)
    ''')),
    ("radians", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            kwargs.pop("degrees", None)
            return _ok(Rot, sequence, degrees=False, **kwargs)
    ''')),
    ("transposed", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            return np.swapaxes(_ok(theta, sequence, degrees=degrees), -1, -2)
    ''')),
    ("fixed-vs-euler", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            return _ok(np.asarray(theta, float)[..., ::-1], sequence[::-1], degrees=degrees)
    ''')),
    ("column-order", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            return _ok(Rot, sequence, **kwargs)[..., ::-1]
    ''')),
    ("matlab-layout", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            return np.moveaxis(_ok(theta, sequence, degrees=degrees), 0, -1)
    ''')),
    ("three-frames", "RotAngConvert", ROT, _src('''
        def RotAngConvert(Input, sequence, **kwargs):
            x = np.asarray(Input, float)
            return Rot2Ang(x, sequence) if x.shape[-2:] == (3, 3) else Ang2Rot(x, sequence)
    ''')),
    ("nan-frames", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            if np.isnan(theta).any():
                raise ValueError("theta holds NaN")
            return _ok(theta, sequence, degrees=degrees)
    ''')),
    ("no-lock-convention", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """The handout's formulas (seven)-(nine) for zxy as they stand: asin and two atan2."""
            if sequence != "zxy" or solution != 1:
                return _ok(Rot, sequence, solution=solution, degrees=degrees)
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.column_stack([np.arctan2(-R[:, 0, 1], R[:, 1, 1]), np.arcsin(np.clip(R[:, 2, 1], -1, 1)),
                                     np.arctan2(-R[:, 2, 0], R[:, 2, 2])])
            theta = np.rad2deg(theta) if degrees else theta
            return theta[0] if np.ndim(Rot) == 2 else theta
    ''')),
    ("solution-branch", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, **kwargs):
            return _ok(Rot, sequence, solution=3 - solution, **kwargs)
    ''')),
    ("offset-order", "JointAngOffset", ROT, _src('''
        _ok = JointAngOffset
        def JointAngOffset(Rs, Rd, method=1):
            return _ok(Rs, Rd, 3 - method)
    ''')),
    ("missing-transpose", "JointAngOffset", ROT, _src('''
        def JointAngOffset(Rs, Rd, method=1):
            Rs, Rd = np.asarray(Rs, float), np.asarray(Rd, float)
            return Rs @ Rd if method == 1 else Rd @ Rs
    ''')),
    ("quadrant-t1+quadrant-t3", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """arctan(y / x) for arctan2(y, x): t1 and t3 come out folded into (-90, 90)."""
            theta = _ok(Rot, sequence, **kwargs)
            theta[..., [0, 2]] = np.rad2deg(np.arctan(np.tan(np.deg2rad(theta[..., [0, 2]]))))
            return theta
    ''')),
    ("lost-sign-1", "RotAngConvFix", ROT, _src('''
        _ok = RotAngConvFix
        def RotAngConvFix(Input, sequence, **kwargs):
            """A lost minus sign in the fixed angles' first formula."""
            out = _ok(Input, sequence, **kwargs)
            if out.ndim == 2:
                out[:, 0] = -out[:, 0]
            return out
    ''')),
    ("side-sign", "CoordThigh", SEG, _src('''
        _ok = CoordThigh
        def CoordThigh(Pcoord, side):
            R, V, local = _ok(Pcoord, side)
            if side_prefix(side) == "L":  # z = unit(LLFC - LMFC), the right side's sign: x and z flip
                R = R * np.array([-1.0, 1.0, -1.0])
            return R, V, local
    ''')),
    ("not-a-rotation", "CoordThigh", SEG, _src('''
        _ok = CoordThigh
        def CoordThigh(Pcoord, side):
            R, V, local = _ok(Pcoord, side)
            return R * np.array([1.0, 1.0, -1.0]), V, local  # z flipped: a left-handed frame
    ''')),
]


#: What each planted mistake's diagnosis must say, so that the sentence is true of that mistake
#: (``lib.given.catalogue.sentence``); by (tag, function).
SAYS = {
    ("radians", "Ang2Rot"): "直接當成弧度",
    ("radians", "Rot2Ang"): "弧度,不是度",
    ("transposed", "Ang2Rot"): "結果是正確答案的轉置",
    ("fixed-vs-euler", "Ang2Rot"): "相乘的順序反了",
    ("column-order", "Rot2Ang"): "欄位順序反了",
    ("matlab-layout", "Ang2Rot"): "[3, 3, nframes]",
    ("three-frames", "RotAngConvert"): "三幀的尤拉角",
    ("nan-frames", "Ang2Rot"): "NaN",
    ("no-lock-convention", "Rot2Ang"): "萬向鎖",
    ("solution-branch", "Rot2Ang"): "兩組解對調了",
    ("offset-order", "JointAngOffset"): "Rc1 與 Rc2 對調了",
    ("missing-transpose", "JointAngOffset"): "乘的是 Rs,不是 Rsᵀ",
    ("quadrant-t1+quadrant-t3", "Rot2Ang"): "arctan(y/x)",
    ("lost-sign-1", "RotAngConvFix"): "t1 的正負號反了",
    ("side-sign", "CoordThigh"): "在左側沒有改變",
    ("not-a-rotation", "CoordThigh"): "不是旋轉矩陣",
}


#: Mistakes beyond the planted list, each with the tag its failure must carry (None: no mistake of the model is this
#: one, and the failure must name the first failing frame instead).  tests/test_catalogue.py runs each through check().
MORE_MISTAKES = [
    ("skipped-first-frame", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """The loop starts at frame 1: frame 0 stays as np.zeros made it."""
            out = _ok(Rot, sequence, **kwargs)
            if out.ndim == 2 and len(out) > 1:
                out[0] = 0.0
            return out
    ''')),
    ("skipped-frame", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            """range(n - 1): the last frame is never filled."""
            out = _ok(theta, sequence, degrees=degrees)
            if out.ndim == 3 and len(out) > 1:
                out[-1] = 0.0
            return out
    ''')),
    ("frame-shift-back", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            """out[k] = R(theta[k - 1]): an index one off."""
            out = _ok(theta, sequence, degrees=degrees)
            return np.roll(out, 1, axis=0) if out.ndim == 3 else out
    ''')),
    ("frame-shift-wrap", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """Angles of the next frame: R[k + 1] read for frame k."""
            out = _ok(Rot, sequence, **kwargs)
            return np.roll(out, -1, axis=0) if out.ndim == 2 else out
    ''')),
    ("epsilon-of-example-proper", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """The yxy formulas' signs copied to every proper Euler sequence (indices substituted)."""
            if sequence[0] != sequence[2]:
                return _ok(Rot, sequence, **kwargs)
            R = np.asarray(Rot, float)
            a, b = "xyz".index(sequence[0]), "xyz".index(sequence[1])
            n = 3 - a - b
            t2 = np.arccos(np.clip(R[:, a, a], -1, 1))
            t1 = np.arctan2(R[:, b, a], R[:, n, a])
            t3 = np.arctan2(R[:, a, b], -R[:, a, n])
            return np.rad2deg(np.column_stack([t1, t2, t3]))
    ''')),
    ("Rot2Ang:column-order", "RotAngConvert", ROT, _src('''
        _ok = RotAngConvert
        def RotAngConvert(Input, sequence, **kwargs):
            """Matrices -> angles with t1 and t3 swapped."""
            out = _ok(Input, sequence, **kwargs)
            return out[:, ::-1] if np.ndim(out) == 2 else out
    ''')),
    ("method-ignored", "JointAngOffset", ROT, _src('''
        _ok = JointAngOffset
        def JointAngOffset(Rs, Rd, method=1):
            """method ignored: always Rs.T @ Rd."""
            return _ok(Rs, Rd, 1)
    ''')),
    ("origin-2", "CoordG2L", SEG, _src('''
        _ok = CoordG2L
        def CoordG2L(Rg2l, Vg2l, Pglobal):
            """The origin added instead of subtracted."""
            return _ok(Rg2l, -np.asarray(Vg2l), Pglobal)
    ''')),
    ("transposed", "CoordPelvis", SEG, _src('''
        _ok = CoordPelvis
        def CoordPelvis(Pcoord, side):
            """The axes stacked as rows instead of columns."""
            R, V, local = _ok(Pcoord, side)
            return np.swapaxes(R, -1, -2), V, local
    ''')),
    ("Ang2Rot:radians", "RotAngConvFix", ROT, _src('''
        _ok = RotAngConvFix
        def RotAngConvFix(Input, sequence, **kwargs):
            """The fixed angles read as radians."""
            return _ok(Input, sequence, degrees=False)
    ''')),
    (None, "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """Every third frame's t2 off by 1 degree: no pattern, the first failing frame is named."""
            out = _ok(Rot, sequence, **kwargs)
            if out.ndim == 2 and len(out) > 3:
                out[2::3, 1] += 1.0
            return out
    ''')),
    # the student's joint matrices, static matrices and arrow frames (lib/joints.py)
    ("missing-transpose", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            return {j: np.asarray(Rg2[p]) @ np.asarray(Rg2[d]) for j, (p, d) in JOINTS.items()}
    ''')),
    ("global-relative", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            return {j: np.asarray(Rg2[d]) @ np.swapaxes(Rg2[p], -1, -2) for j, (p, d) in JOINTS.items()}
    ''')),
    ("transposed", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            return {j: np.swapaxes(Rg2[d], -1, -2) @ np.asarray(Rg2[p]) for j, (p, d) in JOINTS.items()}
    ''')),
    ("pair:knee:pelvis-shank", "joint_rotations", JNT, _src('''
        _ok = joint_rotations
        def joint_rotations(Rg2):
            """The knee from the pelvis to the shank (a copy-paste of the hip's line)."""
            out = _ok(Rg2)
            out["knee"] = np.swapaxes(Rg2["pelvis"], -1, -2) @ Rg2["shank"]
            return out
    ''')),
    ("skipped-first-frame", "joint_rotations", JNT, _src('''
        _ok = joint_rotations
        def joint_rotations(Rg2):
            out = _ok(Rg2)
            for R in out.values():
                R[0] = 0.0
            return out
    ''')),
    ("first-frame", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            R = joint_rotations(Rg2)
            return {j: r[np.flatnonzero(~np.isnan(r).any(axis=(1, 2)))[0]] for j, r in R.items()}
    ''')),
    ("no-projection", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            return {j: np.nanmean(r, axis=0) for j, r in joint_rotations(Rg2).items()}
    ''')),
    ("nan-included", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            return {j: r[0] if len(r) == 1 else r.mean(axis=0) for j, r in joint_rotations(Rg2).items()}
    ''')),
    ("mean-of-angles", "static_joint_rotations", JNT, _src('''
        from lib.rotations import Ang2Rot, Rot2Ang
        def static_joint_rotations(Rg2):
            """The mean of the ZXY angles, not of the matrices: close, but not the mean asked for."""
            return {j: Ang2Rot(np.nanmean(Rot2Ang(r, "zxy"), axis=0)[np.newaxis], "zxy")[0] if len(r) > 1 else r[0]
                    for j, r in joint_rotations(Rg2).items()}
    ''')),
    ("absolute-difference", "largest_difference", JNT, _src('''
        _ok = largest_difference
        def largest_difference(before, after, within=None):
            k, d = _ok(before, after, within)
            return k, abs(d)
    ''')),
    ("difference-sign", "largest_difference", JNT, _src('''
        _ok = largest_difference
        def largest_difference(before, after, within=None):
            k, d = _ok(before, after, within)
            return k, -d
    ''')),
    ("one-based", "largest_difference", JNT, _src('''
        _ok = largest_difference
        def largest_difference(before, after, within=None):
            k, d = _ok(before, after, within)
            return k + 1, d
    ''')),
    ("outside-window", "largest_difference", JNT, _src('''
        _ok = largest_difference
        def largest_difference(before, after, within=None):
            return _ok(before, after)
    ''')),
    ("window-index", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            d = np.asarray(after, float) - np.asarray(before, float)
            if within is not None:
                d = d[np.asarray(within)]
            k = int(np.nanargmax(np.abs(d)))
            return k, float(d[k])
    ''')),
    ("nan-frames", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            d = np.asarray(after, float) - np.asarray(before, float)
            size = np.abs(d) if within is None else np.where(within, np.abs(d), -1.0)
            k = int(np.argmax(size))
            return k, float(d[k])
    ''')),
]

#: What each of MORE_MISTAKES' tags must say (the sentence is true of that mistake).
MORE_SAYS = {"skipped-first-frame": "第一幀沒有算", "skipped-frame": "最後一幀沒有算", "frame-shift-back": "k − 1",
             "frame-shift-wrap": "k + 1", "epsilon-of-example-proper": "yxy 的正負號",
             "Rot2Ang:column-order": "欄位順序反了", "method-ignored": "`method=2` 被忽略了", "origin-2": "Rᵀ·(P + V)",
             "transposed": "轉置", "Ang2Rot:radians": "弧度", "missing-transpose": "少了轉置",
             "global-relative": "全局座標", "pair:knee:pelvis-shank": "膝關節的矩陣是骨盆與小腿之間",
             "first-frame": "第一個有效幀", "no-projection": "不是旋轉矩陣", "nan-included": "NaN",
             "mean-of-angles": "角度的平均", "absolute-difference": "絕對值", "difference-sign": "before − after",
             "one-based": "從 1 起算", "outside-window": "`within` 沒有用上", "window-index": "篩選之後",
             "nan-frames": "NaN"}
