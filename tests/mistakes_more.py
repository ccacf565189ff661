"""More mistakes written as a student would write them (issue 30): the gaps a held-out trial found, and the slips
most likely in each graded function's lines that the error model did not have before.

Same form and same test as :data:`tests.mistakes_own.OWN_MISTAKES` (``tests/test_catalogue.py`` runs each through
``check()``): (the diagnoses that are true of it, the function whose checks judge it, the function replaced, the
module file, the source appended there).  Every failing check must carry a diagnosis among the true ones, and no
other mistake's name.
"""

from __future__ import annotations

import textwrap

from tests.mistakes_own import JNT, ROT, SEG, _helped, _src

#: A lock-handling Rot2Ang as a student writes it around the general formulas: ``_lock(R, sequence)`` gives the locked
#: frames, the lock sign ``s`` (only ``t1 + s t3`` is determined there) and the frames at t2 = +90° (Cardan) / 0°.
_LOCK = '''
def _lock(R, sequence):
    i, j, k = ("xyz".index(a) for a in sequence)
    n = 3 - i - j
    locked = np.hypot(R[:, j, k], R[:, n, k]) <= 1e-12
    proper = i == k
    first = R[:, i, k] > 0 if proper else _eps(i, j, k) * R[:, i, k] > 0
    return locked, i, j, n, first
'''


def _locked(text: str) -> str:
    """``text`` after the helpers and :data:`_LOCK`."""
    return _helped(_LOCK.strip() + "\n\n" + textwrap.dedent(text).strip())


MORE_OWN_MISTAKES = [
    # -- gap 1: degrees= not passed on by the conversions
    ({"degrees-ignored"}, "RotAngConvert", "RotAngConvert", ROT, _src('''
        def RotAngConvert(Input, sequence, *, kind=None, degrees=True):
            """degrees is accepted and never passed on."""
            x = np.asarray(Input, float)
            return Rot2Ang(x, sequence) if x.ndim == 3 else Ang2Rot(x, sequence)
    ''')),
    ({"degrees-ignored", "Rot2Ang:degrees-ignored", "Ang2Rot:degrees-ignored"}, "RotAngConvFix", "RotAngConvFix", ROT,
     _src('''
        def RotAngConvFix(Input, sequence, *, kind=None, degrees=True):
            x = np.asarray(Input, float)
            if x.ndim == 3:
                return Rot2Ang(x, sequence[::-1])[:, ::-1]
            return Ang2Rot(x[:, ::-1], sequence[::-1])
    ''')),
    ({"Rot2Ang:degrees-ignored"}, "RotAngConvert", "RotAngConvert", ROT, _src('''
        def RotAngConvert(Input, sequence, *, kind=None, degrees=True):
            """degrees passed to Ang2Rot only."""
            x = np.asarray(Input, float)
            return Rot2Ang(x, sequence) if x.ndim == 3 else Ang2Rot(x, sequence, degrees=degrees)
    ''')),
    # -- gap 2: a sign slip in the gimbal-lock lines only
    ({"lock-sign-t1"}, "Rot2Ang", "Rot2Ang", ROT, _locked('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """At lock: t3 = 0 and t1 from column j of R, its sine's sign the wrong way round."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            locked, i, j, n, first = _lock(R, sequence)
            theta[locked, 0] = np.arctan2(-_eps(i, j, n) * R[locked, n, j], R[locked, j, j])
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"lock-cos-sign"}, "Rot2Ang", "Rot2Ang", ROT, _locked('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """At lock: t1 = atan2(eps R(n, j), -R(j, j)): the cosine's sign wrong."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            locked, i, j, n, first = _lock(R, sequence)
            theta[locked, 0] = np.arctan2(_eps(i, j, n) * R[locked, n, j], -R[locked, j, j])
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"lock-t3-case2"}, "Rot2Ang", "Rot2Ang", ROT, _locked('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """At lock: t1 = 0 and the rotation in t3, by the formula worked out at t2 = +90 deg (0 deg), also used
            at -90 deg (180 deg)."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            locked, i, j, n, first = _lock(R, sequence)
            theta[locked, 2] = np.arctan2(_eps(i, j, n) * R[locked, n, j], R[locked, j, j])
            theta[locked, 0] = 0.0
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    # -- gap 3: the branch sign of the proper sequences, and solution 2 half done
    ({"solution-branch-proper"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """sigma of the proper sequences with the wrong sign: their two solutions trade places."""
            if sequence[0] == sequence[2]:
                solution = 3 - solution
            return _ok(Rot, sequence, solution=solution, degrees=degrees)
    ''')),
    ({"solution2-t2-only"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """solution=2: only t2 is moved to the other branch."""
            theta = _ok(Rot, sequence, degrees=False)
            if solution == 2:
                t2 = theta[..., 1]
                theta[..., 1] = -t2 if sequence[0] == sequence[2] else np.where(t2 >= 0, np.pi - t2, -np.pi - t2)
            return np.rad2deg(theta) if degrees else theta
    ''')),
    ({"solution2-t2-kept"}, "Rot2Ang", "Rot2Ang", ROT, _helped('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """Cardan: t2 = arcsin(...) for both solutions; t1 and t3 of the branch asked for."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            i, j, k = ("xyz".index(a) for a in sequence)
            if i != k:
                theta[:, 1] = np.arcsin(np.clip(_eps(i, j, k) * R[:, i, k], -1, 1))
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    # -- gap 4: a midpoint's operator precedence
    ({"midpoint-precedence"}, "CoordShank", "CoordShank", SEG, _src('''
        def CoordShank(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}TT", f"{S}SHA", f"{S}LMA", f"{S}MMA"]
            tt, sha, lma, mma = get_markers(Pcoord, names, "shank")
            x = (1.0 if S == "R" else -1.0) * _unit(np.cross(sha - mma, lma - mma))
            z = _unit(np.cross(x, tt - lma + mma / 2))
            y = np.cross(z, x)
            return _segment((x, y, z), tt, names, [tt, sha, lma, mma])
    ''')),
    ({"midpoint-precedence"}, "CoordFoot", "CoordFoot", SEG, _src('''
        def CoordFoot(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}HEE", f"{S}FOO", f"{S}TOE"]
            hee, foo, toe = get_markers(Pcoord, names, "foot")
            x = _unit(foo + toe / 2 - hee)
            y = (1.0 if S == "R" else -1.0) * _unit(np.cross(x, foo - toe))
            z = np.cross(x, y)
            return _segment((x, y, z), hee, names, [hee, foo, toe])
    ''')),
    ({"midpoint-no-half"}, "CoordFoot", "CoordFoot", SEG, _src('''
        def CoordFoot(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}HEE", f"{S}FOO", f"{S}TOE"]
            hee, foo, toe = get_markers(Pcoord, names, "foot")
            x = _unit(foo + toe - hee)
            y = (1.0 if S == "R" else -1.0) * _unit(np.cross(x, foo - toe))
            z = np.cross(x, y)
            return _segment((x, y, z), hee, names, [hee, foo, toe])
    ''')),
    ({"lma-for-midpoint"}, "CoordShank", "CoordShank", SEG, _src('''
        def CoordShank(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}TT", f"{S}SHA", f"{S}LMA", f"{S}MMA"]
            tt, sha, lma, mma = get_markers(Pcoord, names, "shank")
            x = (1.0 if S == "R" else -1.0) * _unit(np.cross(sha - mma, lma - mma))
            z = _unit(np.cross(x, tt - lma))
            y = np.cross(z, x)
            return _segment((x, y, z), tt, names, [tt, sha, lma, mma])
    ''')),
    # -- Rot2Ang: one formula's slip
    ({"atan2-swapped-t3"}, "Rot2Ang", "Rot2Ang", ROT, _locked('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """t3 = np.arctan2(x, y): the arguments the wrong way round (t3 = 0 at lock)."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            locked, i, j, n, first = _lock(R, sequence)
            y, x = np.sin(theta[:, 2]), np.cos(theta[:, 2])
            theta[:, 2] = np.where(locked, 0.0, np.arctan2(x, y))
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"transposed-t1"}, "Rot2Ang", "Rot2Ang", ROT, _helped('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """t1's formula reads its elements transposed (R[k, j] for R[j, k]); t3 = 0 at lock."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            other = _inverse(np.swapaxes(R, -1, -2), sequence, solution)
            i, j, k = ("xyz".index(a) for a in sequence)
            n = 3 - i - j
            free = np.hypot(R[:, j, k], R[:, n, k]) > 1e-12
            theta[free, 0] = other[free, 0]
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"epsilon-of-example-t3"}, "Rot2Ang", "Rot2Ang", ROT, _helped('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """Cardan: t3's sign taken from zxy's formula (eps = +1) for every sequence."""
            R = np.asarray(Rot, float).reshape(-1, 3, 3)
            theta = np.deg2rad(_ok(R, sequence, solution=solution))
            i, j, k = ("xyz".index(a) for a in sequence)
            if i != k and _eps(i, j, k) < 0:
                theta[:, 2] = -theta[:, 2]
            out = np.rad2deg(theta) if degrees else theta
            return out[0] if np.ndim(Rot) == 2 else out
    ''')),
    ({"t1-radians"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            theta = _ok(Rot, sequence, solution=solution, degrees=False)
            if degrees:
                theta[..., 1:] = np.rad2deg(theta[..., 1:])
            return theta
    ''')),
    # degrees=False not passed on either: the radians check sees degrees (degrees-ignored is true of it too)
    ({"degrees-twice", "degrees-ignored"}, "Rot2Ang", "Rot2Ang", ROT, _src('''
        _ok = Rot2Ang
        def Rot2Ang(Rot, sequence, *, solution=1, degrees=True):
            """Converted inside (degrees=True by default) and once more here."""
            theta = _ok(Rot, sequence, solution=solution)
            return np.rad2deg(theta) if degrees else theta
    ''')),
    # -- Ang2Rot
    ({"degrees-inverted"}, "Ang2Rot", "Ang2Rot", ROT, _helped('''
        def Ang2Rot(theta, sequence, *, degrees=True):
            t = np.atleast_2d(np.asarray(theta, float))
            t = np.rad2deg(t) if degrees else t
            make = {"x": _rx, "y": _ry, "z": _rz}
            R = make[sequence[0]](t[:, 0]) @ make[sequence[1]](t[:, 1]) @ make[sequence[2]](t[:, 2])
            return R[0] if np.ndim(theta) == 1 else R
    ''')),
    ({"repeated-angle-3"}, "Ang2Rot", "Ang2Rot", ROT, _helped('''
        def Ang2Rot(theta, sequence, *, degrees=True):
            t = np.atleast_2d(np.asarray(theta, float))
            t = np.deg2rad(t) if degrees else t
            make = {"x": _rx, "y": _ry, "z": _rz}
            R = make[sequence[0]](t[:, 0]) @ make[sequence[1]](t[:, 1]) @ make[sequence[2]](t[:, 1])
            return R[0] if np.ndim(theta) == 1 else R
    ''')),
    ({"elemental-sign-all"}, "Ang2Rot", "Ang2Rot", ROT, _helped('''
        def Ang2Rot(theta, sequence, *, degrees=True):
            """Each elemental matrix written with its sines the other way round."""
            t = np.atleast_2d(np.asarray(theta, float))
            t = np.deg2rad(t) if degrees else t
            make = {"x": _rx, "y": _ry, "z": _rz}
            R = make[sequence[0]](-t[:, 0]) @ make[sequence[1]](-t[:, 1]) @ make[sequence[2]](-t[:, 2])
            return R[0] if np.ndim(theta) == 1 else R
    ''')),
    ({"elemental-sign-all"}, "RotFormula", "RotFormula", ROT, _src('''
        def RotFormula(sequence):
            R = sp.eye(3)
            for k, axis in enumerate(sequence):
                t = sp.Symbol(f"t{k + 1}")
                c, s = sp.cos(t), sp.sin(t)
                R = R * {"x": sp.Matrix([[1, 0, 0], [0, c, s], [0, -s, c]]),
                         "y": sp.Matrix([[c, 0, -s], [0, 1, 0], [s, 0, c]]),
                         "z": sp.Matrix([[c, s, 0], [-s, c, 0], [0, 0, 1]])}[axis]
            return R
    ''')),
    # -- RotAngConvFix
    ({"frames-reversed"}, "RotAngConvFix", "RotAngConvFix", ROT, _src('''
        def RotAngConvFix(Input, sequence, *, kind=None, degrees=True):
            """[::-1] for [..., ::-1]: the frames reversed, not the columns."""
            x = np.asarray(Input, float)
            if x.ndim == 3:
                return Rot2Ang(x, sequence[::-1], degrees=degrees)[::-1]
            return Ang2Rot(x[::-1], sequence[::-1], degrees=degrees)
    ''')),
    # -- segments
    ({"norm-of-stack"}, "CoordThigh", "CoordThigh", SEG, _src('''
        def CoordThigh(Pcoord, side):
            S = side_prefix(side)
            names = [f"{S}TRO", f"{S}LFC", f"{S}MFC"]
            tro, lfc, mfc = get_markers(Pcoord, names, "thigh")
            unit = lambda v: v / np.linalg.norm(v)
            z = (1.0 if S == "R" else -1.0) * unit(lfc - mfc)
            x = unit(np.cross(tro - lfc, z))
            y = np.cross(z, x)
            return _segment((x, y, z), tro, names, [tro, lfc, mfc])
    ''')),
    ({"norm-over-frames"}, "CoordPelvis", "CoordPelvis", SEG, _src('''
        def CoordPelvis(Pcoord, side):
            S = side_prefix(side)
            names = ["RASI", "LASI", f"{S}ASI", f"{S}PSI"]
            rasi, lasi, asi, psi = get_markers(Pcoord, names, "pelvis")
            unit = lambda v: v / np.linalg.norm(v, axis=0)
            z = unit(rasi - lasi)
            y = unit(np.cross(z, asi - psi))
            x = np.cross(y, z)
            return _segment((x, y, z), asi, names, [rasi, lasi, asi, psi])
    ''')),
    ({"stacked-first"}, "CoordFoot", "CoordFoot", SEG, _src('''
        _ok = CoordFoot
        def CoordFoot(Pcoord, side):
            """np.stack([x, y, z]): the axes along the first dimension."""
            R, V, local = _ok(Pcoord, side)
            return np.stack([R[..., 0], R[..., 1], R[..., 2]]), V, local
    ''')),
    ({"no-origin"}, "CoordG2L", "CoordG2L", SEG, _src('''
        def CoordG2L(Rg2l, Vg2l, P_global):
            R, P = np.asarray(Rg2l, float), np.asarray(P_global, float)
            return np.einsum("...ji,...j->...i", R, P)
    ''')),
    ({"no-origin"}, "CoordL2G", "CoordL2G", SEG, _src('''
        def CoordL2G(Rg2l, Vg2l, P_local):
            R, P = np.asarray(Rg2l, float), np.asarray(P_local, float)
            return np.einsum("...ij,...j->...i", R, P)
    ''')),
    # -- joints
    ({"both-transposed"}, "joint_rotations", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            return {j: np.einsum("fji,fkj->fik", Rg2[p], Rg2[d]) for j, (p, d) in JOINTS.items()}
    ''')),
    ({"product-transposed"}, "joint_rotations", "joint_rotations", JNT, _src('''
        def joint_rotations(Rg2):
            return {j: np.einsum("fij,fjk->fki", Rg2[p], Rg2[d]) for j, (p, d) in JOINTS.items()}
    ''')),
    ({"column-normalised"}, "static_joint_rotations", "static_joint_rotations", JNT, _src('''
        def static_joint_rotations(Rg2):
            out = {}
            for j, R in joint_rotations(Rg2).items():
                M = R[~np.isnan(R).any(axis=(1, 2))].mean(axis=0)
                out[j] = M / np.linalg.norm(M, axis=0)
            return out
    ''')),
    # -- largest_difference
    ({"window-inverted"}, "largest_difference", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            d = np.asarray(after, float) - np.asarray(before, float)
            size = np.abs(d) if within is None else np.where(within, np.nan, np.abs(d))
            k = int(np.nanargmax(size))
            return k, float(d[k])
    ''')),
    ({"argmax-nan"}, "largest_difference", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            d = np.asarray(after, float) - np.asarray(before, float)
            size = np.abs(d) if within is None else np.where(within, np.abs(d), np.nan)
            k = int(np.argmax(size))
            return k, float(d[k])
    ''')),
    ({"outputs-swapped"}, "largest_difference", "largest_difference", JNT, _src('''
        _ok = largest_difference
        def largest_difference(before, after, within=None):
            k, d = _ok(before, after, within)
            return d, k
    ''')),
    ({"window-index-both"}, "largest_difference", "largest_difference", JNT, _src('''
        def largest_difference(before, after, within=None):
            d = np.asarray(after, float) - np.asarray(before, float)
            inside = d if within is None else d[np.asarray(within)]
            k = int(np.nanargmax(np.abs(inside)))
            return k, float(d[k])
    ''')),
]
