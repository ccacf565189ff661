"""Mistakes written as a student would write them, beyond the planted ones (tests/planted.py).

Each entry: (the diagnoses that are true of it, the function whose checks judge it, the function replaced, the
module file, the source appended there).  The source is student-style code -- written out, not a transform of
the reference's result where a student would write the formula -- so that a diagnosis is a reproduction of
real code by the error model (tools/error_model.py), not of itself.  ``tests/test_catalogue.py`` runs each through
``check()``: every failing check must carry a diagnosis, and every diagnosis given must be one of the true ones.
An empty set: no mistake of the model is this one, and nothing may be claimed.
"""

from __future__ import annotations

import textwrap

ROT, SEG, JNT = "lib/rotations.py", "lib/segments.py", "lib/joints.py"


def _src(text: str) -> str:
    return "\n\n" + textwrap.dedent(text).strip() + "\n"


#: Elemental matrices and the handout's inverse formulas, as a student writes them once at the top of a file
_HELPERS = '''
def _rx(t):
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)

def _ry(t, wrong=False):
    c, s = np.cos(t), np.sin(t)
    if wrong:  # written with the same pattern as Rx and Rz
        s = -s
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)

def _rz(t):
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)

def _eps(a, b, c):
    return (a - b) * (b - c) * (c - a) // 2

def _inverse(R, seq, branch=1, eps_cardan=None, eps_proper=None, t2_element=None, atan=np.arctan2):
    """The inverse formulas of the 12 sequences from the axis letters (no lock handling), radians."""
    R = np.asarray(R, float)
    i, j, k = ("xyz".index(a) for a in seq)
    s = 1.0 if branch == 1 else -1.0
    if i == k:
        n = 3 - i - j
        e = _eps(i, j, n) if eps_proper is None else eps_proper
        a, b = t2_element or (i, i)
        t2 = s * np.arccos(np.clip(R[:, a, b], -1, 1))
        t1 = atan(s * R[:, j, i], s * -e * R[:, n, i])
        t3 = atan(s * R[:, i, j], s * e * R[:, i, n])
    else:
        e = _eps(i, j, k) if eps_cardan is None else eps_cardan
        a2 = np.arcsin(np.clip(e * R[:, i, k], -1, 1))
        t2 = a2 if branch == 1 else np.where(a2 >= 0, np.pi - a2, -np.pi - a2)
        t1 = atan(s * -e * R[:, j, k], s * R[:, k, k])
        t3 = atan(s * -e * R[:, i, j], s * R[:, i, i])
    return np.column_stack([t1, t2, t3])

def _atan(y, x):
    return np.arctan(y / x)
'''



def _helped(text: str) -> str:
    """``text`` after the helpers (each dedented on its own)."""
    return "\n\n" + _HELPERS.strip() + _src(text)

OWN_MISTAKES = [
    # -- Ang2Rot
    ({"elemental-sign-y"}, "Ang2Rot", "Ang2Rot", ROT, _helped('''
        def Ang2Rot(theta, sequence, *, degrees=True):
            t = np.deg2rad(np.atleast_2d(np.asarray(theta, float))) if degrees else np.atleast_2d(theta)
            make = {"x": _rx, "y": lambda a: _ry(a, wrong=True), "z": _rz}
            R = make[sequence[0]](t[:, 0]) @ make[sequence[1]](t[:, 1]) @ make[sequence[2]](t[:, 2])
            return R[0] if np.ndim(theta) == 1 else R
    ''')),
    ({"fixed-vs-euler"}, "Ang2Rot", "Ang2Rot", ROT, _helped('''
        def Ang2Rot(theta, sequence, *, degrees=True):
            t = np.deg2rad(np.atleast_2d(np.asarray(theta, float))) if degrees else np.atleast_2d(theta)
            make = {"x": _rx, "y": _ry, "z": _rz}
            R = make[sequence[2]](t[:, 2]) @ make[sequence[1]](t[:, 1]) @ make[sequence[0]](t[:, 0])
            return R[0] if np.ndim(theta) == 1 else R
    ''')),
    ({"degrees-ignored"}, "Ang2Rot", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            """The degrees argument is never read."""
            return _ok(theta, sequence)
    ''')),
    ({"keeps-stack"}, "Ang2Rot", "Ang2Rot", ROT, _helped('''
        def Ang2Rot(theta, sequence, *, degrees=True):
            t = np.atleast_2d(np.asarray(theta, float))
            t = np.deg2rad(t) if degrees else t
            make = {"x": _rx, "y": _ry, "z": _rz}
            return make[sequence[0]](t[:, 0]) @ make[sequence[1]](t[:, 1]) @ make[sequence[2]](t[:, 2])
    ''')),
    ({"skipped-first-frame"}, "Ang2Rot", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            t = np.asarray(theta, float)
            if t.ndim == 1:
                return _ok(t, sequence, degrees=degrees)
            out = np.zeros((len(t), 3, 3))
            for k in range(1, len(t)):
                out[k] = _ok(t[k], sequence, degrees=degrees)
            return out
    ''')),
    # -- Rot2Ang
    ({"t2-radians"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            theta = _ok(Rot, sequence, solution=solution, degrees=False)
            if degrees:
                theta[..., 0] = np.rad2deg(theta[..., 0])
                theta[..., 2] = np.rad2deg(theta[..., 2])
            return theta
    ''')),
    ({"element-of-example-proper"}, "Rot2Ang", "Rot2Ang", ROT, _helped('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """Proper Euler: t2 from R(2,2), the handout's yxy element, whatever the sequence."""
            if sequence[0] != sequence[2]:
                return _ok(Rot, sequence, solution=solution, degrees=degrees)
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            theta[:, 1] = (1 if solution == 1 else -1) * np.arccos(np.clip(R[:, 1, 1], -1, 1))
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"epsilon-of-example+no-lock-convention", "epsilon-of-example", "no-lock-convention"}, "Rot2Ang", "Rot2Ang", ROT, _helped('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """The Cardan formulas with zxy's signs for every Cardan sequence."""
            if sequence[0] == sequence[2]:
                return _ok(Rot, sequence, solution=solution, degrees=degrees)
            theta = _inverse(np.asarray(Rot, float).reshape(-1, 3, 3), sequence, solution, eps_cardan=1)
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"quadrant-t3", "quadrant-t3+no-lock-convention"}, "Rot2Ang", "Rot2Ang", ROT, _helped('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """t3 with np.arctan of the ratio: its quadrant is lost."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            i, j, k = ("xyz".index(a) for a in sequence)
            if i == k:
                n = 3 - i - j
                y, x = R[:, i, j], _eps(i, j, n) * R[:, i, n]
            else:
                y, x = -_eps(i, j, k) * R[:, i, j], R[:, i, i]
            theta[:, 2] = np.arctan(y / x)
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"solution-ignored"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            return _ok(Rot, sequence, degrees=degrees)
    ''')),
    ({"degrees-ignored"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            return _ok(Rot, sequence, solution=solution)
    ''')),
    ({"squeeze"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            return np.squeeze(_ok(Rot, sequence, **kwargs))
    ''')),
    ({"lost-sign-1"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """t1 = atan2(R(j,k), ...): the minus of the numerator left out."""
            theta = _ok(Rot, sequence, **kwargs)
            theta[..., 0] = -theta[..., 0]
            return theta
    ''')),
    ({"transposed"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """Every R(i, j) of the formulas read as R[j, i]."""
            return _ok(np.swapaxes(np.asarray(Rot, float), -1, -2), sequence, **kwargs)
    ''')),
    # -- RotAngConvert: its own, and Ang2Rot's inside it
    ({"squeeze"}, "RotAngConvert", "RotAngConvert", ROT, _src('''
        _ok = RotAngConvert
        def RotAngConvert(Input, sequence, **kwargs):
            return np.squeeze(_ok(Input, sequence, **kwargs))
    ''')),
    ({"Ang2Rot:radians"}, "RotAngConvert", "Ang2Rot", ROT, _src('''
        _ok = Ang2Rot
        def Ang2Rot(theta, sequence, *, degrees=True):
            """Degrees never converted: RotAngConvert, which calls it, inherits the mistake."""
            return _ok(theta, sequence, degrees=False)
    ''')),
    ({"Rot2Ang:quadrant-t1+Rot2Ang:quadrant-t3"}, "RotAngConvert", "Rot2Ang", ROT, _helped('''
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """The inverse formulas with np.arctan(y / x) instead of np.arctan2(y, x)."""
            theta = _inverse(np.asarray(Rot, float).reshape(-1, 3, 3), sequence, solution, atan=_atan)
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    # -- RotAngConvFix
    ({"sequence-not-reversed", "Ang2Rot:fixed-vs-euler+Ang2Rot:column-order",
      "Rot2Ang:fixed-vs-euler+Rot2Ang:column-order"}, "RotAngConvFix", "RotAngConvFix", ROT, _src('''
        def RotAngConvFix(Input, sequence, **kwargs):
            """Columns reversed, sequence not."""
            x = np.asarray(Input, float)
            if x.ndim == 3:
                return Rot2Ang(x, sequence, **kwargs)[:, ::-1]
            return Ang2Rot(x[..., ::-1], sequence, **kwargs)
    ''')),
    ({"columns-not-reversed", "Ang2Rot:column-order", "Rot2Ang:column-order"}, "RotAngConvFix", "RotAngConvFix", ROT, _src('''
        def RotAngConvFix(Input, sequence, **kwargs):
            """Sequence reversed, columns not."""
            x = np.asarray(Input, float)
            if x.ndim == 3:
                return Rot2Ang(x, sequence[::-1], **kwargs)
            return Ang2Rot(x, sequence[::-1], **kwargs)
    ''')),
    ({"fixed-vs-euler", "Ang2Rot:fixed-vs-euler", "Rot2Ang:fixed-vs-euler"}, "RotAngConvFix", "RotAngConvFix", ROT, _src('''
        def RotAngConvFix(Input, sequence, **kwargs):
            return RotAngConvert(Input, sequence, **kwargs)
    ''')),
    # -- JointAngOffset
    ({"method-ignored", "offset-order"}, "JointAngOffset", "JointAngOffset", ROT, _src('''
        def JointAngOffset(Rs, Rd, method=1):
            return np.asarray(Rs, float).T @ np.asarray(Rd, float)
    ''')),
    ({"similarity"}, "JointAngOffset", "JointAngOffset", ROT, _src('''
        def JointAngOffset(Rs, Rd, method=1):
            S, D = np.asarray(Rs, float), np.asarray(Rd, float)
            return S.T @ D @ S
    ''')),
    ({"rd-transposed"}, "JointAngOffset", "JointAngOffset", ROT, _src('''
        def JointAngOffset(Rs, Rd, method=1):
            S, D = np.asarray(Rs, float), np.swapaxes(np.asarray(Rd, float), -1, -2)
            return S.T @ D if method == 1 else D @ S.T
    ''')),
    # -- joint_rotations
    ({"pair:ankle:thigh-foot"}, "joint_rotations", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            t = lambda R: np.swapaxes(np.asarray(R, float), -1, -2)
            return {"hip": t(Rg2["pelvis"]) @ Rg2["thigh"], "knee": t(Rg2["thigh"]) @ Rg2["shank"],
                    "ankle": t(Rg2["thigh"]) @ Rg2["foot"]}
    ''')),
    ({"global-relative-2"}, "joint_rotations", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            return {j: np.asarray(Rg2[p], float) @ np.swapaxes(np.asarray(Rg2[d], float), -1, -2)
                    for j, (p, d) in JOINTS.items()}
    ''')),
    ({"skipped-frame"}, "joint_rotations", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            out = {}
            for j, (p, d) in JOINTS.items():
                P, D = np.asarray(Rg2[p], float), np.asarray(Rg2[d], float)
                out[j] = np.zeros_like(P)
                for k in range(len(P) - 1):
                    out[j][k] = P[k].T @ D[k]
            return out
    ''')),
    # -- static_joint_rotations
    ({"qr-projection"}, "static_joint_rotations", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            out = {}
            for j, R in joint_rotations(Rg2).items():
                mean = R[~np.isnan(R).any(axis=(1, 2))].mean(axis=0)
                out[j] = np.linalg.qr(mean)[0]
            return out
    ''')),
    ({"last-frame"}, "static_joint_rotations", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            return {j: R[~np.isnan(R).any(axis=(1, 2))][-1] for j, R in joint_rotations(Rg2).items()}
    ''')),
    ({"gram-schmidt"}, "static_joint_rotations", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            out = {}
            for j, R in joint_rotations(Rg2).items():
                M = R[~np.isnan(R).any(axis=(1, 2))].mean(axis=0)
                x = M[:, 0] / np.linalg.norm(M[:, 0])
                y = M[:, 1] - (M[:, 1] @ x) * x
                y /= np.linalg.norm(y)
                out[j] = np.column_stack([x, y, np.cross(x, y)])
            return out
    ''')),
    # -- largest_difference
    ({"magnitudes", "magnitudes-value"}, "largest_difference", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            b, a = np.asarray(before, float), np.asarray(after, float)
            size = np.abs(a) - np.abs(b)
            if within is not None:
                size = np.where(within, size, np.nan)
            k = int(np.nanargmax(size))
            return k, float(a[k] - b[k])
    ''')),
    ({"max-not-abs"}, "largest_difference", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            d = np.asarray(after, float) - np.asarray(before, float)
            if within is not None:
                d = np.where(within, d, np.nan)
            k = int(np.nanargmax(d))
            return k, float(d[k])
    ''')),
    # -- the segments
    ({"cross-swapped-y"}, "CoordPelvis", "CoordPelvis", SEG, _src('''
        def CoordPelvis(Pcoord, side):
            S = side_prefix(side)
            rasi, lasi, asi, psi = get_markers(Pcoord, ["RASI", "LASI", f"{S}ASI", f"{S}PSI"], "pelvis")
            z = _unit(rasi - lasi)
            y = _unit(np.cross(asi - psi, z))
            x = np.cross(y, z)
            return _segment((x, y, z), asi, ["RASI", "LASI", f"{S}ASI", f"{S}PSI"], [rasi, lasi, asi, psi])
    ''')),
    ({"cross-swapped-x"}, "CoordThigh", "CoordThigh", SEG, _src('''
        def CoordThigh(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}TRO", f"{S}LFC", f"{S}MFC"]
            tro, lfc, mfc = get_markers(Pcoord, names, "thigh")
            z = (1.0 if S == "R" else -1.0) * _unit(lfc - mfc)
            x = _unit(np.cross(z, tro - lfc))
            y = np.cross(z, x)
            return _segment((x, y, z), tro, names, [tro, lfc, mfc])
    ''')),
    ({"cross-swapped-x", "side-sign-reversed"}, "CoordShank", "CoordShank", SEG, _src('''
        def CoordShank(Pcoord, side):
            """The cross product's operands swapped, on both sides (the ± right)."""
            S = side_prefix(side)
            names = [f"{S}TT", f"{S}SHA", f"{S}LMA", f"{S}MMA"]
            tt, sha, lma, mma = get_markers(Pcoord, names, "shank")
            x = (1.0 if S == "R" else -1.0) * _unit(np.cross(lma - mma, sha - mma))
            z = _unit(np.cross(x, tt - (lma + mma) / 2))
            y = np.cross(z, x)
            return _segment((x, y, z), tt, names, [tt, sha, lma, mma])
    ''')),
    ({"origin-wrong"}, "CoordShank", "CoordShank", SEG, _src('''
        _ok = CoordShank
        def CoordShank(Pcoord, side):
            """The origin between the malleoli."""
            S = side_prefix(side)
            R, V, local = _ok(Pcoord, side)
            return R, (np.asarray(Pcoord[f"{S}LMA"], float) + np.asarray(Pcoord[f"{S}MMA"], float)) / 2, local
    ''')),
    ({"toe-for-midpoint"}, "CoordFoot", "CoordFoot", SEG, _src('''
        def CoordFoot(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}HEE", f"{S}FOO", f"{S}TOE"]
            hee, foo, toe = get_markers(Pcoord, names, "foot")
            x = _unit(toe - hee)
            y = (1.0 if S == "R" else -1.0) * _unit(np.cross(x, foo - toe))
            z = np.cross(x, y)
            return _segment((x, y, z), hee, names, [hee, foo, toe])
    ''')),
    ({"cross-swapped-y", "side-sign-reversed"}, "CoordFoot", "CoordFoot", SEG, _src('''
        def CoordFoot(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}HEE", f"{S}FOO", f"{S}TOE"]
            hee, foo, toe = get_markers(Pcoord, names, "foot")
            x = _unit((foo + toe) / 2 - hee)
            y = (1.0 if S == "R" else -1.0) * _unit(np.cross(foo - toe, x))
            z = np.cross(x, y)
            return _segment((x, y, z), hee, names, [hee, foo, toe])
    ''')),
    ({"transposed"}, "CoordG2L", "CoordG2L", SEG, _src('''
        def CoordG2L(Rg2l, Vg2l, P_global):
            R, V, P = (np.asarray(a, float) for a in (Rg2l, Vg2l, P_global))
            return np.einsum("...ij,...j->...i", R, P - V)
    ''')),
    ({"origin"}, "CoordL2G", "CoordL2G", SEG, _src('''
        def CoordL2G(Rg2l, Vg2l, P_local):
            R, V, P = (np.asarray(a, float) for a in (Rg2l, Vg2l, P_local))
            return np.einsum("...ij,...j->...i", R, P + V)
    ''')),
    # -- RotFormula
    ({"column-order"}, "RotFormula", "RotFormula", ROT, _src('''
        def RotFormula(sequence):
            """The symbols numbered from the last rotation."""
            n = len(sequence)
            ts = sp.symbols(f"t1:{n + 1}")[::-1]
            R = sp.eye(3)
            for axis, t in zip(sequence, ts):
                c, s = sp.cos(t), sp.sin(t)
                R = R * {"x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
                         "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                         "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]
            return R
    ''')),
    ({"elemental-sign-y"}, "RotFormula", "RotFormula", ROT, _src('''
        def RotFormula(sequence):
            R = sp.eye(3)
            for k, axis in enumerate(sequence):
                t = sp.Symbol(f"t{k + 1}")
                c, s = sp.cos(t), sp.sin(t)
                R = R * {"x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
                         "y": sp.Matrix([[c, 0, -s], [0, 1, 0], [s, 0, c]]),
                         "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]
            return R
    ''')),
    ({"fixed-vs-euler"}, "RotFormula", "RotFormula", ROT, _src('''
        def RotFormula(sequence):
            R = sp.eye(3)
            for k, axis in enumerate(sequence):
                t = sp.Symbol(f"t{k + 1}")
                c, s = sp.cos(t), sp.sin(t)
                R = {"x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
                     "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                     "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis] * R
            return R
    ''')),
    # -- no mistake of the model: nothing may be claimed
    (set(), "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, **kwargs):
            """A small, frame-dependent error in t2: no modelled mistake."""
            theta = _ok(Rot, sequence, **kwargs)
            theta[..., 1] += 0.01 * np.arange(theta.size // 3).reshape(theta.shape[:-1])
            return theta
    ''')),
    (set(), "joint_rotations", "joint_rotations", JNT, _src('''
        _ok = joint_rotations
        def joint_rotations(Rg2):
            """The knee half-way between two frames' matrices: no modelled mistake."""
            out = _ok(Rg2)
            out["knee"] = (out["knee"] + np.roll(out["knee"], 1, axis=0)) / 2
            return out
    ''')),
]
