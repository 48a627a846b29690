"""Compiled kernels of the gradient planner's per-cycle checks (:mod:`core.gradient`,
:mod:`core.steering`): cells along a straight line, the clearance around the robot, the
string pulled along the descent path, and the test of last cycle's way.

Each was a dozen small NumPy operations on a few dozen cells, whose per-call overhead was
their whole cost. The loops below (numba, ``cache=True``) do the same arithmetic, operation
for operation, so that their answers are bit-identical: samples along a line are taken at
NumPy's ``linspace`` fractions (:func:`fraction`), rounded half to even like ``np.rint``;
``math.hypot`` here is the C library's, as ``np.hypot`` (Python's own ``math.hypot`` is not).

Arrays are indexed ``[i, j]`` in cells, like :class:`core.localgrid.Window`.

>>> cost = np.zeros((5, 5)); cost[2, 2] = np.inf
>>> bool(line_free(cost, 0.0, 0.0, 4.0, 4.0, 13, False))
False
>>> [fraction(i, 4) for i in range(4)] == np.linspace(0.0, 1.0, 4).tolist()
True
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def fraction(i, num):  # pragma: no cover - compiled
    """``np.linspace(0.0, 1.0, num)[i]``, computed as NumPy does."""
    if i == num - 1 and num > 1:
        return 1.0
    if num <= 1:
        return float(i) * 1.0 + 0.0
    return float(i) * (1.0 / (num - 1)) + 0.0


@njit(cache=True, nogil=True)
def line_free(cost, a0, a1, b0, b1, samples, zero):  # pragma: no cover - compiled
    """Whether the cells at ``rint(a + t * (b - a))`` for ``t = linspace(0, 1, samples)`` all
    lie in ``cost`` and are finite (``zero``: all of cost 0)."""
    n, m = cost.shape
    d0 = b0 - a0
    d1 = b1 - a1
    for k in range(samples):
        t = fraction(k, samples)
        i = int(np.rint(a0 + t * d0))
        j = int(np.rint(a1 + t * d1))
        if i < 0 or j < 0 or i >= n or j >= m:
            return False
        c = cost[i, j]
        if zero:
            if c != 0.0:
                return False
        elif not math.isfinite(c):
            return False
    return True


@njit(cache=True, nogil=True)
def nearest_occupied_d2(occ, i0, i1, j0, j1, u, v):  # pragma: no cover - compiled
    """The least ``(i - u)^2 + (j - v)^2`` over the occupied cells of ``occ[i0:i1, j0:j1]``
    (``inf`` when none is)."""
    best = np.inf
    for i in range(i0, i1):
        du = i - u
        du2 = du * du
        for j in range(j0, j1):
            if occ[i, j]:
                dv = j - v
                d2 = du2 + dv * dv
                if d2 < best:
                    best = d2
    return best


@njit(cache=True, nogil=True)
def pull_string(cost, s0, s1, path):  # pragma: no cover - compiled
    """:func:`core.steering.pull_string`: the index of the farthest point of ``path`` that a
    straight line from ``(s0, s1)`` reaches on cells no costlier than the way to it."""
    n, m = cost.shape
    k = path.shape[0] - 1
    if k < 1:
        return 0
    span = -np.inf
    for p in range(1, k + 1):
        span = max(span, math.hypot(float(path[p, 0]) - s0, float(path[p, 1]) - s1))
    samples = int(math.ceil(2.0 * span)) + 2
    way = cost[path[0, 0], path[0, 1]]
    hit = 0
    for p in range(1, k + 1):
        c = cost[path[p, 0], path[p, 1]]
        if c > way:
            way = c
        e0 = float(path[p, 0]) - s0
        e1 = float(path[p, 1]) - s1
        seg = -np.inf
        for q in range(samples):
            t = fraction(q, samples)
            i = min(max(int(np.rint(s0 + t * e0)), 0), n - 1)
            j = min(max(int(np.rint(s1 + t * e1)), 0), m - 1)
            c = cost[i, j]
            if c > seg:
                seg = c
        if math.isfinite(seg) and seg <= way + 1e-9:
            hit = p
    return hit


@njit(cache=True, nogil=True)
def old_way(old, c0, c1, r0, r1, cost, field, terms):  # pragma: no cover - compiled
    """Where last cycle's way (world lattice cells ``old``) stands now, for
    :func:`core.stepkernels.step` (the commitment to it).

    With the window at lattice cell ``(c0, c1)`` and the robot at cell coordinates
    ``(r0, r1)``: the index ``k0`` of the way's point nearest the robot and its squared
    distance; whether the tail from it lies in the window on finite cells with a finite
    ``field`` at its end; then ``terms[:K-1]`` hold the costs of its steps,
    ``hypot(step) * (1 + (cost[a] + cost[b]) / 2)``, for the caller to sum as NumPy does.
    Returns ``(k0, d2, ok)``.
    """
    n, m = cost.shape
    kk = old.shape[0]
    k0 = 0
    best = np.inf
    for k in range(kk):
        a = float(old[k, 0] - c0) - r0
        b = float(old[k, 1] - c1) - r1
        d2 = a * a + b * b
        if d2 < best:
            best = d2
            k0 = k
    if not best <= 2.0:
        return k0, best, False
    for k in range(k0, kk):
        i = old[k, 0] - c0
        j = old[k, 1] - c1
        if i < 0 or j < 0 or i >= n or j >= m or not math.isfinite(cost[i, j]):
            return k0, best, False
    if not math.isfinite(field[old[kk - 1, 0] - c0, old[kk - 1, 1] - c1]):
        return k0, best, False
    for k in range(k0, kk - 1):
        ia, ja = old[k, 0] - c0, old[k, 1] - c1
        ib, jb = old[k + 1, 0] - c0, old[k + 1, 1] - c1
        step = math.hypot(float(ib - ia), float(jb - ja))
        terms[k - k0] = step * (1.0 + 0.5 * (cost[ia, ja] + cost[ib, jb]))
    return k0, best, True
