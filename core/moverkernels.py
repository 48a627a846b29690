"""Compiled kernels of the motion map (:mod:`core.movers`): a scan's returns and free cells,
the mover cells alive, what stands near the robot, the nearest cell ahead.

A scan of the motion map tests a few hundred returns and frees some five thousand cells; in
NumPy that was some forty small array operations a scan (and a dozen per query), whose
per-call overhead was most of their cost. The loops below (numba, ``cache=True``: compiled
once per machine, loaded in milliseconds afterwards) do the same arithmetic, operation for
operation, and the trigonometry stays NumPy's, handed in (as in :mod:`core.gridkernels`), so
their results are bit-identical to the NumPy code they replace (``tests/test_moverkernels.py``
keeps that code as the specification).

Cells are those of the motion map's world lattice: point ``(x, y)`` is in cell
``(floor(x / res + 0.5) + pad, floor(y / res + 0.5) + pad)``; flat index ``i * m + j`` of an
``(n, m)`` array; points outside the arrays are dropped.

>>> free = np.full((4, 4), -np.inf)
>>> moved = np.full((4, 4), -np.inf); moved[1, 2] = 5.0
>>> recent = np.array([6, 9])                          # cells (1, 2) and (2, 1)
>>> alive_count(recent, moved.reshape(-1), free.reshape(-1), 6.0, 30.0)
1
>>> recent[:1].tolist()
[6]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from core.gridkernels import beam_reach, mark_along


@njit(cache=True, nogil=True)
def scan_update(ranges, ca, sa, ox, oy, max_range, every, steps, clear_margin, pass_range,
                res, pad, wall_near, free, hit, moved, time, free_since, hit_before,
                came):  # pragma: no cover - compiled
    """Take one scan into the motion map, as :meth:`core.movers.MotionMap.update` does.

    ``ca, sa`` are the cosines and sines of every beam's world angle, ``(ox, oy)`` the laser's
    position. First the returns (finite, ``0 < r < max_range``) off the walls (outside the
    cells of ``wall_near``, those within the map gate of a wall): a return *came* into its
    cell when a beam passed the cell after ``free_since`` and no return fell into it after
    ``hit_before``; such cells are marked
    ``moved`` and their flat indices written to ``came``. Then every ``every``-th beam frees
    the cells it passes (``steps`` along it, up to ``clear_margin`` short of its return or
    ``pass_range`` without one). Returns how many indices were written to ``came``.
    """
    n, m = free.shape
    count = 0
    for b in range(ranges.shape[0]):
        r = ranges[b]
        if not (math.isfinite(r) and r > 0 and r < max_range):
            continue
        i = math.floor((ox + r * ca[b]) / res + 0.5) + pad
        j = math.floor((oy + r * sa[b]) / res + 0.5) + pad
        if not (0 <= i < n and 0 <= j < m) or wall_near[i, j]:
            continue
        # the first return into a cell decides (the later ones see this scan's hit)
        if free[i, j] > free_since and hit[i, j] < hit_before:
            moved[i, j] = time
            came[count] = i * m + j
            count += 1
        hit[i, j] = time
    for b in range(0, ranges.shape[0], every):
        reach = beam_reach(ranges[b], max_range, clear_margin, pass_range)
        mark_along(free, time, ox, oy, ca[b], sa[b], reach, steps, res, pad)
    return count


@njit(cache=True, nogil=True)
def alive_count(recent, moved, free, time, memory_s):  # pragma: no cover - compiled
    """Keep, in order at the front of ``recent`` (flat indices), the mover cells alive at
    ``time``: something came within ``memory_s`` and no beam passed since. Returns how many."""
    since = time - memory_s
    k = 0
    for q in range(recent.shape[0]):
        f = recent[q]
        at = moved[f]
        if at > since and free[f] < at:
            recent[k] = f
            k += 1
    return k


@njit(cache=True, nogil=True)
def alive_cells(recent, moved, free, time, memory_s, within, pad, res, m, xy,
                at):  # pragma: no cover - compiled
    """The mover cells of ``recent`` alive at ``time`` (see :func:`alive_count`) that
    something came into after ``within``: their world coordinates into ``xy`` and the times
    into ``at``, in the order of ``recent``. Returns how many."""
    since = time - memory_s
    k = 0
    for q in range(recent.shape[0]):
        f = recent[q]
        t = moved[f]
        if t > since and free[f] < t and t > within:
            xy[k, 0] = (f // m - pad) * res
            xy[k, 1] = (f % m - pad) * res
            at[k] = t
            k += 1
    return k


@njit(cache=True, nogil=True)
def any_within(recent, moved, free, time, memory_s, pad, res, m, x, y,
               radius):  # pragma: no cover - compiled
    """Whether a mover cell of ``recent`` alive at ``time`` lies within ``radius`` of
    ``(x, y)`` (cell centres, as :meth:`core.movers.MotionMap.near` measures)."""
    since = time - memory_s
    for q in range(recent.shape[0]):
        f = recent[q]
        t = moved[f]
        if t > since and free[f] < t:
            if math.hypot((f // m - pad) * res - x, (f % m - pad) * res - y) <= radius:
                return True
    return False


@njit(cache=True, nogil=True)
def standing_cells(hit, i0, i1, j0, j1, after, pad, res, x, y, radius,
                   xy):  # pragma: no cover - compiled
    """The cells of ``hit[i0:i1, j0:j1]`` a return fell into after ``after`` whose centres
    lie within ``radius`` of ``(x, y)``: their world coordinates into ``xy``, row by row.
    Returns how many."""
    k = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            if hit[i, j] > after:
                px = (i - pad) * res
                py = (j - pad) * res
                if math.hypot(px - x, py - y) <= radius:
                    xy[k, 0] = px
                    xy[k, 1] = py
                    k += 1
    return k


@njit(cache=True, nogil=True)
def nearest_ahead(cells, x, y, c, s, front, lane):  # pragma: no cover - compiled
    """The least distance (m) from ``(x, y)`` to the cells ``(K, 2)`` ahead of a robot there
    heading ``(c, s)``: more than ``front`` forward and less than ``lane`` aside, as
    :func:`core.movers.passerby_speed` takes them; ``inf`` when none is."""
    best = np.inf
    for k in range(cells.shape[0]):
        dx = cells[k, 0] - x
        dy = cells[k, 1] - y
        fx = c * dx + s * dy
        fy = -s * dx + c * dy
        if fx > front and abs(fy) < lane:
            d = math.hypot(fx, fy)
            if d < best:
                best = d
    return best


@njit(cache=True, nogil=True)
def nearest_in_front(cells, x, y, c, s):  # pragma: no cover - compiled
    """The least distance (m) from ``(x, y)`` to the cells ``(K, 2)`` in front of a robot
    there heading ``(c, s)`` (forward coordinate above 0), as
    :func:`core.movers.standing_speed` takes them; ``inf`` when none is."""
    best = np.inf
    for k in range(cells.shape[0]):
        dx = cells[k, 0] - x
        dy = cells[k, 1] - y
        if c * dx + s * dy > 0.0:
            d = math.hypot(dx, dy)
            if d < best:
                best = d
    return best
