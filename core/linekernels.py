"""Compiled kernel of the line extraction (:mod:`core.lines`): where to split a run of points.

Gutmann's split tests every run of a scan against its fitted line, a dozen runs per scan;
in NumPy each test was a handful of small array operations. The loop below (numba,
``cache=True``) does the same arithmetic, operation for operation, so its answer is
bit-identical.

>>> import numpy as np
>>> pts = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]])
>>> split_index(pts, 0, 2, 0.0, 1.0, 0.0, 0.3, 0.2, 0.05, 1)
1
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def split_index(pts, i, j, ca, sa, d, sigma, sigma_max, split_distance,
                min_points):  # pragma: no cover - compiled
    """Where to split the run ``pts[i..j]`` fitted by the line ``(alpha, d, sigma)`` (``ca,
    sa``: the cosine and sine of ``alpha``): the interior point farthest from the line, or -1
    when the run is a line (``sigma`` at most ``sigma_max`` and no point farther than
    ``split_distance``). When a piece would keep fewer than ``min_points`` points, the point
    farthest from the chord ``i``-``j``."""
    k = -1
    far = -1.0
    for q in range(i + 1, j):
        e = abs(pts[q, 0] * ca + pts[q, 1] * sa - d)
        if e > far:
            far = e
            k = q
    if sigma <= sigma_max and far <= split_distance:
        return -1
    if k - i >= min_points and j - k >= min_points:
        return k
    x0, y0 = pts[i, 0], pts[i, 1]
    ex, ey = pts[j, 0] - x0, pts[j, 1] - y0
    k = -1
    far = -1.0
    for q in range(i + 1, j):
        e = abs((pts[q, 0] - x0) * ey - (pts[q, 1] - y0) * ex)
        if e > far:
            far = e
            k = q
    return k
