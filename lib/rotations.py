"""Rotation matrices, Euler angles and fixed angles: the handout's functions of HW2.

Conventions (stated once; every function here and every notebook follows them)
-------------------------------------------------------------------------------
* **Active rotations, right-handed, pre-multiplication.**  The elemental matrices
  are the handout's::

      Rx(t) = [[1, 0, 0], [0, cos t, -sin t], [0, sin t, cos t]]
      Ry(t) = [[cos t, 0, sin t], [0, 1, 0], [-sin t, 0, cos t]]
      Rz(t) = [[cos t, -sin t, 0], [sin t, cos t, 0], [0, 0, 1]]

* **Euler angles** (rotating axes, intrinsic) for ``sequence = 'abc'``:
  ``R = R_a(t1) @ R_b(t2) @ R_c(t3)``; columns of ``theta`` in rotation order.
* **Fixed angles** (fixed axes, extrinsic) for ``sequence = 'abc'``:
  ``R = R_c(t3) @ R_b(t2) @ R_a(t1)`` -- first about the fixed axis ``a`` by
  ``t1``, then ``b``, then ``c``; columns of ``theta`` in the order of ``sequence``.
* **Degrees** by default; ``degrees=False`` for radians.
* **Stacks** have the frame axis first: matrices ``[nframes, 3, 3]``, angles
  ``[nframes, 3]``.  One ``[3, 3]`` matrix or one ``[3]`` angle triple is accepted
  where the handout allows it and gives an unstacked result.
* **Gaps**: a frame holding NaN gives NaN, never an error.
* The 12 three-angle sequences: Cardan (Tait-Bryan) ``xyz xzy yxz yzx zxy zyx``
  and proper Euler ``xyx xzx yxy yzy zxz zyz``.  Letters are case-insensitive.

Inverse (``Rot2Ang``)
---------------------
One algorithm serves all 12 sequences (no branch per sequence).  ``solution=1``
is the handout's branch, ``cos t2 > 0`` (Cardan) or ``sin t2 > 0`` (proper
Euler); ``solution=2`` the other one.  The angles rebuild ``R`` to rounding error
in every frame, next to gimbal lock too.  At gimbal lock (``cos t2 = 0`` for
Cardan, ``sin t2 = 0`` for proper Euler) only ``t1 ± t3`` is determined: the
convention here is **t3 = 0 and the whole rotation about the locked axis goes
into t1**, with one :class:`GimbalLockWarning` per call saying how many frames.
The 12 sequences, the tolerance and the helpers this module uses are the given
:mod:`lib.given.rotation_tools` (this file holds the handout's functions only).
"""

from __future__ import annotations

import warnings

import numpy as np
import sympy as sp

from lib.given.checks import (
    BLOCK,
    ORTHO_TOL,
    angle_stack,
    block_defects,
    check_rotations,
    is_rotation_matrix,
    iter_blocks,
    matrix_stack,
    raise_for_defects,
)
from lib.given.rotation_tools import LOCK_TOL, GimbalLockWarning, parse_axes
from lib.given.trig import atan2

__all__ = ["RotFormula", "Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset"]

#: The student edition (``make student``) keeps these functions' signatures and
#: docstrings and replaces their bodies; it drops the helpers of ``__solution_only__`` (and that list).
__exercises__ = ("RotFormula", "Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset")
__solution_only__ = ("_levi_civita", "_elemental_symbolic", "_mix", "_compose", "_locked", "gimbal_lock_mask",
                     "_rot2ang_block", "_input_kind")

def _levi_civita(a: int, b: int, c: int) -> int:
    """ε_abc for axis indices in {0, 1, 2}: +1 cyclic, -1 anticyclic, 0 repeated."""
    return (a - b) * (b - c) * (c - a) // 2


# --------------------------------------------------------------------------- exercise 1


def _elemental_symbolic(axis: int, t: sp.Symbol) -> sp.Matrix:
    """Symbolic elemental rotation about axis ``axis`` by ``t`` (the handout's Rx, Ry, Rz)."""
    c, s = sp.cos(t), sp.sin(t)
    u, v = (axis + 1) % 3, (axis + 2) % 3
    R = sp.eye(3)
    R[u, u], R[u, v], R[v, u], R[v, v] = c, -s, s, c
    return R


def RotFormula(sequence: str) -> sp.Matrix:
    """Symbolic rotation matrix of a rotation sequence (exercise 1).

    Parameters
    ----------
    sequence : str
        Any non-empty string of the letters x, y, z, e.g. ``'zxy'`` or ``'xyzx'``.

    Returns
    -------
    R : sympy.Matrix, shape (3, 3)
        ``R_a(t1) R_b(t2) ...`` in the order of ``sequence`` (rotating axes), with
        plain sympy symbols ``t1, t2, ..., tn`` (no assumptions, so they equal
        ``sympy.symbols('t1 t2 t3')``).

    Raises
    ------
    ValueError
        Empty string, or a letter other than x, y, z.

    Examples
    --------
    >>> RotFormula('x')  # one letter: the handout's elemental Rx
    Matrix([
    [1,       0,        0],
    [0, cos(t1), -sin(t1)],
    [0, sin(t1),  cos(t1)]])
    """
    axes = parse_axes(sequence, three=False)
    symbols = sp.symbols(f"t1:{len(axes) + 1}")
    R = sp.eye(3)
    for axis, t in zip(axes, symbols):
        R = R * _elemental_symbolic(axis, t)
    return R


# --------------------------------------------------------------------------- exercise 2


_ONE = object()  # a structural one in the sparse products of _compose (None: a zero)


def _mix(a, x, b, y, sign: float):
    """``a*x + sign*b*y`` where ``x``/``y`` are arrays, ``_ONE`` or ``None`` (zero)."""
    ax = None if x is None else (a if x is _ONE else a * x)
    by = None if y is None else (b if y is _ONE else b * y)
    if by is None:
        return ax
    if ax is None:
        return by if sign > 0 else -by
    return ax + by if sign > 0 else ax - by


def _compose(cos: np.ndarray, sin: np.ndarray, axes: tuple[int, ...]) -> list:
    """Entries of ``R_axes[0](t1) R_axes[1](t2) ...`` from per-frame cosines and sines.

    ``cos``, ``sin``: shape (len(axes), nframes).  Returns the 9 entries in
    row-major order, each an array of shape (nframes,), ``_ONE`` or ``None`` (zero).
    Built from the right: each elemental matrix applied from the left mixes only
    the two rows other than its own axis, ``row_u <- c row_u - s row_v`` and
    ``row_v <- s row_u + c row_v`` with ``(axis, u, v)`` cyclic.
    """
    M = [[_ONE if r == k else None for k in range(3)] for r in range(3)]
    for step in range(len(axes) - 1, -1, -1):
        a = axes[step]
        u, v = (a + 1) % 3, (a + 2) % 3
        c, s = cos[step], sin[step]
        row_u, row_v = M[u], M[v]
        M[u] = [_mix(c, row_u[k], s, row_v[k], -1.0) for k in range(3)]
        M[v] = [_mix(s, row_u[k], c, row_v[k], +1.0) for k in range(3)]
    return [M[r][k] for r in range(3) for k in range(3)]


def Ang2Rot(theta, sequence: str, *, degrees: bool = True) -> np.ndarray:
    """Rotation matrices from Euler angles (rotating axes).

    Parameters
    ----------
    theta : array_like, shape (nframes, 3) or (3,)
        Euler angles, columns in rotation order (t1, t2, t3).  NaN rows stay NaN.
    sequence : str
        One of the 12 sequences, e.g. ``'zxy'``.
    degrees : bool, default True
        Angles in degrees (False: radians).

    Returns
    -------
    Rot : ndarray, shape (nframes, 3, 3) or (3, 3)
        ``R_a(t1) R_b(t2) R_c(t3)`` for ``sequence = 'abc'``.

    Raises
    ------
    ValueError
        Invalid sequence, wrong shape, or infinite angles.
    """
    axes = parse_axes(sequence, three=True)
    t, single = angle_stack(theta, "theta")
    R = np.empty((t.shape[0], 3, 3))
    flat = R.reshape(-1, 9)
    for start in range(0, t.shape[0], BLOCK):
        block = t[start:start + BLOCK].T
        if degrees:
            block = np.deg2rad(block)
        entries = _compose(np.cos(block), np.sin(block), axes)
        out = flat[start:start + BLOCK]
        for k, value in enumerate(entries):
            out[:, k] = 0.0 if value is None else 1.0 if value is _ONE else value
    gaps = np.isnan(t).any(axis=1)
    if gaps.any():
        R[gaps] = np.nan  # a frame with any missing angle is missing as a whole
    return R[0] if single else R


def _locked(w_j: np.ndarray, w_n: np.ndarray, tol: float) -> np.ndarray:
    """The lock test on ``w = R e_c``: ``hypot(w_j, w_n) <= tol`` (``|cos t2|`` Cardan, ``|sin t2|`` proper).

    Written without the square root; :func:`gimbal_lock_mask` and ``Rot2Ang`` both use it.
    """
    return w_j * w_j + w_n * w_n <= tol * tol


def gimbal_lock_mask(Rot, sequence: str, tol: float = LOCK_TOL) -> np.ndarray:
    """Which frames are at gimbal lock for ``sequence``.

    Parameters
    ----------
    Rot : array_like, shape (nframes, 3, 3) or (3, 3)
    sequence : str
        One of the 12 sequences.
    tol : float, default :data:`LOCK_TOL`
        A frame is locked when ``|cos t2| <= tol`` (Cardan, t2 = ±90°) or
        ``|sin t2| <= tol`` (proper Euler, t2 = 0° or 180°).  Pass a larger value
        (e.g. ``np.sin(np.deg2rad(1))``) to flag frames *near* lock.

    Returns
    -------
    mask : ndarray of bool, shape (nframes,) or ()
        False for NaN frames.
    """
    i, j, c = parse_axes(sequence, three=True)
    R, single = matrix_stack(Rot, "Rot")
    mask = _locked(R[:, j, c], R[:, 3 - i - j, c], tol)
    return mask[0] if single else mask


def _rot2ang_block(X: np.ndarray, axes, sigma: float, lock_tol: float, scale: float, out: np.ndarray) -> int:
    """Angles of one block into ``out`` (radians times ``scale``); returns the number of locked frames.

    ``X``: shape (9, nblock), element (a, b) in row ``3 a + b`` (see
    :func:`lib.given.checks.iter_blocks`); ``out``: shape (nblock, 3); ``sigma``: the
    branch factor.

    The algorithm (only in the instructor's edition: this helper is solution-only):

    One algorithm serves all 12 sequences.  For ``sequence = (i, j, c)`` (axis
    indices) let ``n`` be the axis other than ``i`` and ``j``, ``eps`` the
    Levi-Civita symbol ``ε_ijn`` and ``w = R[:, c]`` the image of the last axis.

    1. ``t1`` makes ``R_i(t1)ᵀ R e_c`` free of a component along ``j``:
       ``t1 = atan2(-σ ε w_j, σ w_n)``, where the branch factor ``σ = ±1`` selects
       ``cos t2 > 0`` (Cardan) or ``sin t2 > 0`` (proper Euler) for ``solution=1``
       and the other sign for ``solution=2``.
    2. ``M = R_i(t1)ᵀ R = R_j(t2) R_c(t3)``; ``t3`` is read from row ``j`` of ``M``
       and ``t2`` from column ``c`` of ``M``.  Both are O(1) quantities, so the
       three angles always rebuild ``R`` to rounding error, even next to gimbal
       lock where ``t1`` and ``t3`` on their own are ill-conditioned (a plain
       ``asin`` with three independent ``atan2`` loses the matrix there).
    3. At gimbal lock (``hypot(w_j, w_n) <= lock_tol``: ``cos t2 = 0`` for Cardan,
       ``sin t2 = 0`` for proper Euler) only ``t1 ± t3`` is determined.  The
       convention here: **t3 = 0 and the whole rotation about the locked axis goes
       into t1**, read from column ``j`` of ``R``; one :class:`GimbalLockWarning`
       per call says how many frames.
    """
    i, j, c = axes
    n = 3 - i - j
    p = 3 - c - j  # the axis other than c and j: i for Cardan, n for proper Euler
    eps = _levi_civita(i, j, n)

    def R(a, b):
        return X[3 * a + b]

    w_i, w_j, w_n = R(i, c), R(j, c), R(n, c)
    locked = _locked(w_j, w_n, lock_tol)
    nlock = int(np.count_nonzero(locked))

    # Step 1: (sin t1, cos t1) up to a positive factor.
    s1 = (-sigma * eps) * w_j
    c1 = sigma * w_n
    if nlock:
        # t3 = 0: column j of R is R_i(t1) e_j = cos t1 e_j + eps sin t1 e_n.
        s1 = np.where(locked, eps * R(n, j), s1)
        c1 = np.where(locked, R(j, j), c1)
    out[:, 0] = atan2(s1, c1)

    # Step 2: row j of M = R_i(t1)ᵀ R is row j of R_c(t3) ...
    es1 = eps * s1
    m_jp = c1 * R(j, p) + es1 * R(n, p)
    m_jj = c1 * R(j, j) + es1 * R(n, j)
    out[:, 2] = atan2(_levi_civita(c, p, j) * m_jp, m_jj)
    # ... and column c of M is R_j(t2) e_c; its component along n is q.
    q = (c1 * w_n - es1 * w_j) / np.sqrt(s1 * s1 + c1 * c1)
    comp = {i: w_i, n: q}
    out[:, 1] = atan2(_levi_civita(j, c, p) * comp[p], comp[c])
    if nlock:
        out[locked, 2] = 0.0
    out[out == -np.pi] = np.pi  # the range is (-pi, pi]
    out *= scale
    return nlock


def Rot2Ang(
    Rot,
    sequence: str,
    *,
    solution: int = 1,
    degrees: bool = True,
    lock_tol: float = LOCK_TOL,
    ortho_tol: float = ORTHO_TOL,
) -> np.ndarray:
    """Euler angles (rotating axes) of rotation matrices.

    Parameters
    ----------
    Rot : array_like, shape (nframes, 3, 3) or (3, 3)
        Proper rotation matrices; frames holding NaN give NaN angles.
    sequence : str
        One of the 12 sequences, e.g. ``'zxy'``.
    solution : {1, 2}, default 1
        1: the handout's branch, ``cos t2 > 0`` (t2 in [-90°, 90°]) for Cardan
        sequences, ``sin t2 > 0`` (t2 in [0°, 180°]) for proper Euler ones.
        2: the other solution, ``cos t2 < 0`` (Cardan) resp. ``sin t2 < 0``
        (proper Euler).  All angles in (-180°, 180°].
    degrees : bool, default True
        Return degrees (False: radians).
    lock_tol : float, default :data:`LOCK_TOL`
        Gimbal-lock tolerance (``|cos t2|`` Cardan, ``|sin t2|`` proper Euler).  At lock t3 = 0 and
        t1 carries the rotation about the locked axis (both solutions), and one
        :class:`GimbalLockWarning` is issued.
    ortho_tol : float, default :data:`lib.given.checks.ORTHO_TOL`
        Largest accepted ``max |R Rᵀ − I|`` per frame.

    Returns
    -------
    theta : ndarray, shape (nframes, 3) or (3,)
        Columns in rotation order; ``Ang2Rot(theta, sequence)`` rebuilds ``Rot``
        to rounding error (about 1e-15) in every frame, next to gimbal lock too;
        in the frames within ``lock_tol`` of it (where t3 is set to 0) the
        rebuild error is at most about ``lock_tol``.

    Raises
    ------
    ValueError
        Invalid sequence or solution; not ``[..., 3, 3]``; a frame not orthonormal
        within ``ortho_tol``; a frame with det = -1.
    """
    axes = parse_axes(sequence, three=True)
    if solution not in (1, 2):
        raise ValueError(f"solution: expected 1 or 2, got {solution!r}")
    if not 0 <= lock_tol < 1:
        raise ValueError(f"lock_tol: expected a value in [0, 1), got {lock_tol!r}")
    R, single = matrix_stack(Rot, "Rot")

    proper = axes[0] == axes[2]
    i, j = axes[0], axes[1]
    sigma = -_levi_civita(i, j, 3 - i - j) if proper else 1.0
    if solution == 2:
        sigma = -sigma

    scale = 180.0 / np.pi if degrees else 1.0  # exactly what np.rad2deg multiplies by
    nframes = R.shape[0]
    theta = np.empty((nframes, 3))
    err, det = np.empty(nframes), np.empty(nframes)
    nlock = 0
    for start, X in iter_blocks(R):
        frames = slice(start, start + X.shape[1])
        err[frames], det[frames] = block_defects(X)
        nlock += _rot2ang_block(X, axes, sigma, lock_tol, scale, theta[frames])
    raise_for_defects(err, det, "Rot", ortho_tol)
    gaps = np.isnan(err)  # any NaN element makes the whole frame a gap
    if gaps.any():
        theta[gaps] = np.nan

    if nlock:
        kind = "|sin t2|" if proper else "|cos t2|"
        warnings.warn(
            f"{nlock} of {R.shape[0]} frame(s) at gimbal lock for '{sequence}' "
            f"({kind} <= {lock_tol:g}): only t1 ± t3 is defined there; "
            f"t3 set to 0 and the rotation put in t1",
            GimbalLockWarning,
            stacklevel=2,
        )
    return theta[0] if single else theta


def _input_kind(Input, kind, func: str) -> str:
    """'matrix' or 'angles' for RotAngConvert/RotAngConvFix by the handout's shapes."""
    if kind is not None:
        if kind not in ("matrix", "angles"):
            raise ValueError(f"kind: expected None, 'matrix' or 'angles', got {kind!r}")
        return kind
    shape = np.shape(Input)
    if len(shape) == 3 and shape[1:] == (3, 3):
        return "matrix"
    if len(shape) == 2 and shape[1] == 3 or shape == (3,):
        if shape == (3, 3) and is_rotation_matrix(Input):
            warnings.warn(
                f"{func}: a 2-D [3, 3] input is read as three frames of angles [nframes, 3] "
                f"(the handout's shapes), although it is also a rotation matrix; to convert "
                f"one matrix pass it as [1, 3, 3] (e.g. R[None]) or use kind='matrix'",
                UserWarning,
                stacklevel=3,
            )
        return "angles"
    raise ValueError(
        f"{func}: expected rotation matrices [nframes, 3, 3] or angles [nframes, 3], "
        f"got an array of shape {list(shape)}"
    )


def RotAngConvert(Input, sequence: str, *, kind: str | None = None, degrees: bool = True):
    """Convert rotation matrices to Euler angles, or Euler angles to matrices.

    The function tells by itself which of the two ``Input`` is.  As the handout asks,
    three frames of angles (shape ``[3, 3]``) come out as three matrices
    ``[3, 3, 3]``: they are not taken for one matrix, even when they happen to form a
    rotation (a warning then says how they were read).  ``kind`` forces the reading.

    Parameters
    ----------
    Input : array_like, shape (nframes, 3, 3) or (nframes, 3)
    sequence : str
        One of the 12 sequences.
    kind : {None, 'matrix', 'angles'}
        Force the reading of ``Input``; ``kind='matrix'`` also accepts one ``[3, 3]``.
    degrees : bool, default True

    Returns
    -------
    Output : ndarray, shape (nframes, 3) or (nframes, 3, 3)
        ``Rot2Ang(Input, sequence)`` or ``Ang2Rot(Input, sequence)``.
    """
    if _input_kind(Input, kind, "RotAngConvert") == "matrix":
        return Rot2Ang(Input, sequence, degrees=degrees)
    return Ang2Rot(Input, sequence, degrees=degrees)


def RotAngConvFix(Input, sequence: str, *, kind: str | None = None, degrees: bool = True):
    """Convert rotation matrices to fixed angles, or fixed angles to matrices.

    Fixed (extrinsic) angles for ``sequence = 'abc'`` mean
    ``R = R_c(t3) R_b(t2) R_a(t1)`` (first about the fixed axis ``a`` by ``t1``,
    then ``b``, then ``c``).

    Parameters
    ----------
    Input : array_like, shape (nframes, 3, 3) or (nframes, 3)
        Shapes read as in :func:`RotAngConvert`.
    sequence : str
        One of the 12 sequences; angle columns are in this order.
    kind : {None, 'matrix', 'angles'}
    degrees : bool, default True

    Returns
    -------
    Output : ndarray, shape (nframes, 3) or (nframes, 3, 3)
    """
    parse_axes(sequence, three=True)
    reverse = sequence[::-1]
    if _input_kind(Input, kind, "RotAngConvFix") == "matrix":
        return Rot2Ang(Input, reverse, degrees=degrees)[..., ::-1]
    theta, single = angle_stack(Input, "Input")
    R = Ang2Rot(theta[:, ::-1], reverse, degrees=degrees)
    return R[0] if single else R


# --------------------------------------------------------------------------- exercise 3


def JointAngOffset(Rs, Rd, method: int = 1) -> np.ndarray:
    """Joint rotation matrices with the static-calibration offset removed.

    Parameters
    ----------
    Rs : array_like, shape (3, 3)
        Joint matrix of the static trial (e.g. ``R_ps2ts``).
    Rd : array_like, shape (nframes, 3, 3)
        Joint matrices of the dynamic trial (e.g. ``R_pd2td``); NaN frames stay NaN.
    method : {1, 2}, default 1
        1: ``Rc1 = Rsᵀ Rd`` (align the proximal frames, rotate the distal static
        frame to the distal dynamic one).  2: ``Rc2 = Rd Rsᵀ``.

    Returns
    -------
    Rc : ndarray, shape (nframes, 3, 3)
    """
    if method not in (1, 2):
        raise ValueError(f"method: expected 1 (Rs.T @ Rd) or 2 (Rd @ Rs.T), got {method!r}")
    S, single = matrix_stack(Rs, "Rs")
    if not single:
        raise ValueError(f"Rs: expected one static matrix of shape [3, 3], got {list(np.shape(Rs))}")
    check_rotations(S, "Rs")
    if not np.isfinite(S).all():
        raise ValueError("Rs: the static matrix holds NaN; average over valid static frames first")
    D, _ = matrix_stack(Rd, "Rd")
    check_rotations(D, "Rd")
    Rc = S[0].T @ D if method == 1 else D @ S[0].T
    return Rc
