"""Input validation shared by the workbook modules.

Every check raises ``ValueError`` with what was expected and what arrived, so a
student sees the likely cause instead of a silently wrong number.  NaN frames
(gaps in marker data) are allowed everywhere and pass through untouched.
"""

from __future__ import annotations

import numpy as np

#: Largest accepted ``max |R Rᵀ − I|`` of a frame for it to count as a rotation matrix.
ORTHO_TOL = 1e-6

#: Frames per block when a long stack is processed (keeps the temporaries in cache).
BLOCK = 8192


def as_float_array(value, name: str) -> np.ndarray:
    """Return ``value`` as a float64 array, or raise a ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name}: expected an array of numbers, got {type(value).__name__} ({exc})"
        ) from None
    return arr


def matrix_stack(Rot, name: str = "Rot") -> tuple[np.ndarray, bool]:
    """Validate the shape of a rotation-matrix input and stack it.

    Parameters
    ----------
    Rot : array_like, shape (nframes, 3, 3) or (3, 3)
    name : str
        Argument name used in error messages.

    Returns
    -------
    R : ndarray, shape (nframes, 3, 3), float64
    single : bool
        True when one ``[3, 3]`` matrix was given (the caller unstacks its result).
    """
    R = as_float_array(Rot, name)
    if R.shape == (3, 3):
        return R[np.newaxis], True
    if R.ndim == 3 and R.shape[1:] == (3, 3):
        return R, False
    raise ValueError(
        f"{name}: expected rotation matrices of shape [nframes, 3, 3] (or one [3, 3]), "
        f"got an array of shape {list(R.shape)}"
    )


def angle_stack(theta, name: str = "theta", width: int = 3) -> tuple[np.ndarray, bool]:
    """Validate the shape of an angle input and stack it.

    Parameters
    ----------
    theta : array_like, shape (nframes, width) or (width,)
    name : str
        Argument name used in error messages.
    width : int
        Number of angles per frame (3 for the 12 Euler sequences).

    Returns
    -------
    angles : ndarray, shape (nframes, width), float64
    single : bool
        True when one frame ``[width]`` was given.
    """
    a = as_float_array(theta, name)
    if a.shape == (width,):
        a, single = a[np.newaxis], True
    elif a.ndim == 2 and a.shape[1] == width:
        single = False
    else:
        raise ValueError(
            f"{name}: expected angles of shape [nframes, {width}] (or one [{width}]), "
            f"got an array of shape {list(a.shape)}"
        )
    if np.isinf(a).any():
        bad = int(np.isinf(a).any(axis=1).sum())
        raise ValueError(f"{name}: {bad} frame(s) hold infinite angles; use NaN for missing frames")
    return a, single


def iter_blocks(R: np.ndarray, block: int = BLOCK):
    """Yield ``(start, X)`` over a matrix stack, block by block.

    Parameters
    ----------
    R : ndarray, shape (nframes, 3, 3)
    block : int
        Frames per block.

    Yields
    ------
    start : int
        Index of the block's first frame.
    X : ndarray, shape (9, nblock)
        Contiguous copy of the block with element ``(a, b)`` of every frame in row
        ``3 * a + b`` (the buffer is reused: consume it before the next step).
    """
    n = R.shape[0]
    flat = R.reshape(n, 9)
    buf = np.empty((9, min(block, n)))
    for start in range(0, n, block):
        rows = flat[start:start + block]
        X = buf[:, :rows.shape[0]]
        np.copyto(X, rows.T)
        yield start, X


def block_defects(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormality error and determinant of a block from :func:`iter_blocks`.

    Parameters
    ----------
    X : ndarray, shape (9, nblock)

    Returns
    -------
    ortho_err : ndarray, shape (nblock,)
        ``max |R Rᵀ − I|`` of each frame (NaN for frames holding NaN).
    det : ndarray, shape (nblock,)
    """
    r0, r1, r2 = X[0:3], X[3:6], X[6:9]
    dev = np.empty((6, X.shape[1]))
    np.einsum("kb,kb->b", r0, r0, out=dev[0])
    np.einsum("kb,kb->b", r1, r1, out=dev[1])
    np.einsum("kb,kb->b", r2, r2, out=dev[2])
    dev[0:3] -= 1.0
    np.einsum("kb,kb->b", r0, r1, out=dev[3])
    np.einsum("kb,kb->b", r0, r2, out=dev[4])
    np.einsum("kb,kb->b", r1, r2, out=dev[5])
    np.abs(dev, out=dev)
    err = dev.max(axis=0)
    det = (X[0] * (X[4] * X[8] - X[5] * X[7])
           - X[1] * (X[3] * X[8] - X[5] * X[6])
           + X[2] * (X[3] * X[7] - X[4] * X[6]))
    return err, det


def rotation_defects(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame orthonormality error and determinant of a matrix stack.

    Parameters
    ----------
    R : ndarray, shape (nframes, 3, 3)

    Returns
    -------
    ortho_err : ndarray, shape (nframes,)
        ``max |R Rᵀ − I|`` of each frame (NaN for frames holding NaN).
    det : ndarray, shape (nframes,)
    """
    err = np.empty(R.shape[0])
    det = np.empty(R.shape[0])
    for start, X in iter_blocks(R):
        sl = slice(start, start + X.shape[1])
        err[sl], det[sl] = block_defects(X)
    return err, det


def raise_for_defects(err: np.ndarray, det: np.ndarray, name: str, tol: float = ORTHO_TOL) -> None:
    """Raise ``ValueError`` for the first frames that are not proper rotations.

    Parameters
    ----------
    err, det : ndarray, shape (nframes,)
        From :func:`rotation_defects` or :func:`block_defects`.
    name : str
        Argument name used in the message.
    tol : float
        Largest accepted ``max |R Rᵀ − I|``.  NaN frames (gaps) are accepted.
    """
    n = err.shape[0]
    bad = err > tol  # NaN compares False: gaps are allowed
    if bad.any():
        idx = np.flatnonzero(bad)
        raise ValueError(
            f"{name}: expected rotation matrices (R Rᵀ = I within {tol:g}), but "
            f"{idx.size} of {n} frame(s) are not orthonormal; first is frame "
            f"{idx[0]} with max |R Rᵀ − I| = {err[idx[0]]:.3g}"
        )
    refl = det < 0
    if refl.any():
        idx = np.flatnonzero(refl)
        raise ValueError(
            f"{name}: expected proper rotations (det = +1), but {idx.size} of {n} "
            f"frame(s) have det = −1 (a reflection: is one axis flipped, e.g. a "
            f"left-handed frame?); first is frame {idx[0]}"
        )


def check_rotations(R: np.ndarray, name: str = "Rot", tol: float = ORTHO_TOL) -> None:
    """Raise ``ValueError`` unless every non-NaN frame of ``R`` is a proper rotation.

    Parameters
    ----------
    R : ndarray, shape (nframes, 3, 3)
    name : str
        Argument name used in error messages.
    tol : float
        Largest accepted ``max |R Rᵀ − I|`` per frame (default :data:`ORTHO_TOL`).
    """
    raise_for_defects(*rotation_defects(R), name, tol)


def is_rotation_matrix(R, tol: float = ORTHO_TOL) -> bool:
    """True when ``R`` is one finite ``[3, 3]`` proper rotation matrix within ``tol``."""
    a = np.asarray(R)
    if a.shape != (3, 3) or not np.issubdtype(a.dtype, np.number):
        return False
    a = a.astype(np.float64)[np.newaxis]
    if not np.isfinite(a).all():
        return False
    err, det = rotation_defects(a)
    return bool(err[0] <= tol and det[0] > 0)
