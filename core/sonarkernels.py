"""Compiled kernels of the sonar marks (:mod:`core.sonarmodel`): the cones that erase and the
cones the map or the laser explain.

Every cycle the 16 sonar readings are tested against the map and the laser returns (a few
hundred cells and their neighbours) and, while a mark may be live, the cones erase what they
see through; in NumPy that was some forty small array operations a cycle, whose per-call
overhead was most of their cost. The loops below (numba, ``cache=True``: compiled once per
machine, loaded in milliseconds afterwards) do the same arithmetic, operation for operation;
the trigonometry stays NumPy's, in tables of the fixed transducer and arc angles (and the
pose's cosine and sine, handed in), as in :mod:`core.gridkernels`, so their results are
bit-identical to the NumPy code they replace (``tests/test_sonarkernels.py`` keeps that code
as the specification).

Cells are those of the local grid's world lattice: point ``(x, y)`` is in cell
``(floor(x / res + 0.5) + pad, floor(y / res + 0.5) + pad)``, clipped into the arrays (as
:func:`core.sonarmodel.lattice_index` does).

>>> until = np.zeros((6, 6))
>>> r = np.array([1.0]); px = np.array([[[0.1, 0.2, 0.3]]]); py = np.zeros((1, 1, 3))
>>> erase_cones(r, np.array([0]), np.empty(1), px, py, np.array([0.1, 0.2, 0.3]), 1.5, 0.75,
...             0.0, 0.0, 1.0, 0.0, 0.1, 1, until)   # the points up to 1.0 - 0.75 m: cells 2, 3
>>> np.isinf(until[:, 1]).tolist()
[False, False, True, True, False, False]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _cell(v, res, pad, n):  # pragma: no cover - compiled
    """The lattice index of coordinate ``v`` (m), clipped into ``0 .. n - 1``."""
    i = math.floor(v / res + 0.5) + pad
    return min(max(i, 0), n - 1)


@njit(cache=True, nogil=True)
def erase_cones(ranges, axis_of, reach, px, py, d, box_m, margin, x, y, c, s, res, pad,
                until):  # pragma: no cover - compiled
    """Erase the marks inside the cones, short of their echoes, as
    :func:`core.sonarmodel.cone_interior` finds them: ``px, py`` ``(A, S, D)`` are the
    robot-frame points of every axis' rays, ``d`` ``(D,)`` their distances from the
    transducer, ``axis_of`` the axis of each reading; ``reach`` ``(A,)`` is work space. The
    robot is at ``(x, y)`` heading ``(c, s)``."""
    na = reach.shape[0]
    for a in range(na):
        reach[a] = np.inf
    for k in range(ranges.shape[0]):
        r = ranges[k]
        if math.isnan(r) or r <= 0:
            r = 0.0
        a = axis_of[k]
        if r < reach[a]:
            reach[a] = r
    n, m = until.shape
    for a in range(na):
        far = min(reach[a], box_m) - margin
        for q in range(px.shape[1]):
            for t in range(d.shape[0]):
                if not d[t] <= far:
                    break
                ex, ey = px[a, q, t], py[a, q, t]
                i = _cell(x + c * ex - s * ey, res, pad, n)
                j = _cell(y + s * ex + c * ey, res, pad, m)
                until[i, j] = -np.inf


@njit(cache=True, nogil=True)
def unexplained(ranges, box_m, ring_c, ring_s, arc_c, arc_s, ncone, x, y, c, s, res, pad,
                near_map, laser_seen, time, laser_memory, wx, wy,
                explained):  # pragma: no cover - compiled
    """The sonar readings inside the box (``0 < r < box_m``) and whether the map or the laser
    explains each, as :meth:`core.sonarmodel.SonarLayer.add` tests them.

    Reading ``k`` is on a transducer at ``(ring_c[k], ring_s[k])`` (robot frame, m); its arc's
    points are at ``ring + r * (arc_c[k, q], arc_s[k, q])``, the first ``ncone`` of them the
    cone's whole arc, the rest the marked part. The world points of the readings inside the
    box go, in order, into the rows of ``wx, wy``; a reading is *explained* when a point of
    its cone's arc is in a cell within the map gate of a wall (``near_map``), or in or
    next to a cell with a laser return younger than ``laser_memory`` (``laser_seen``).
    Returns the number of readings inside the box and of those not explained.
    """
    n, m = near_map.shape
    nq = arc_c.shape[1]
    row = 0
    left = 0
    for k in range(ranges.shape[0]):
        r = ranges[k]
        if not (r > 0 and r < box_m):
            continue
        for q in range(nq):
            px = ring_c[k] + r * arc_c[k, q]
            py = ring_s[k] + r * arc_s[k, q]
            wx[row, q] = x + c * px - s * py
            wy[row, q] = y + s * px + c * py
        why = False
        for q in range(ncone):
            i = _cell(wx[row, q], res, pad, n)
            j = _cell(wy[row, q], res, pad, m)
            if near_map[i, j]:
                why = True
                break
            for di in range(-1, 2):
                ni = min(max(i + di, 0), n - 1)
                for dj in range(-1, 2):
                    nj = min(max(j + dj, 0), m - 1)
                    if (time - laser_seen[ni, nj]) < laser_memory:
                        why = True
                        break
                if why:
                    break
            if why:
                break
        explained[row] = why
        if not why:
            left += 1
        row += 1
    return row, left

