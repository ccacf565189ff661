"""A vectorised two-argument arctangent for the inner loop of ``Rot2Ang``.

numpy's ``arctan2`` calls the scalar C library routine per element (about 29 ns
per element on the course machine), while ``arctan`` has a SIMD kernel (about
10 ns).  :func:`atan2` takes ``arctan`` of ``min(|x|,|y|) / max(|x|,|y|)`` (a
ratio in [0, 1]) and reflects the result into the right octant with exact
arithmetic, without branches; it agrees with ``numpy.arctan2`` to one unit in
the last place (tested in ``tests/test_trig.py``), about 20 ns per element.
"""

from __future__ import annotations

import numpy as np


def atan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Two-argument arctangent, elementwise, in [-pi, pi] like ``numpy.arctan2``.

    Parameters
    ----------
    y, x : ndarray, same shape
        Finite, and not both zero in one element: (0, 0) and (±inf, ±inf) give
        NaN where ``numpy.arctan2`` gives a signed 0, ±pi or ±pi/4 multiples.
        NaN in gives NaN out.

    Returns
    -------
    angle : ndarray
        The angle of the point ``(x, y)``; the sign follows ``y`` (also for ±0).
    """
    ay, ax = np.abs(y), np.abs(x)
    a = np.arctan(np.minimum(ay, ax) / np.maximum(ay, ax))  # [0, pi/4]
    # reflections as m*c ± a with m in {0, 1}: one rounding, like c - a
    steep = ay > ax
    a = np.copysign(a, 0.5 - steep) + steep * (np.pi / 2)  # about pi/4: [0, pi/2]
    behind = x < 0
    a = np.copysign(a, 0.5 - behind) + behind * np.pi  # about pi/2: [0, pi]
    return np.copysign(a, y)
