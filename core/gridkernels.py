"""Compiled kernels of the local grid (:mod:`core.localgrid`): laser insertion and window cut.

A scan marks and clears a few thousand cells, a window is three 100 x 100 cuts: in NumPy
these were some thirty small array operations a cycle, whose per-call overhead was most of
their cost. The loops below (numba, ``cache=True``) do the same arithmetic, operation for
operation (the trigonometry stays NumPy's, handed in), so their results are bit-identical.

Cells are those of the grid's world lattice: point ``(x, y)`` is in cell
``(floor(x / res + 0.5) + pad, floor(y / res + 0.5) + pad)``; points outside the arrays are
dropped.

>>> seen = np.full((4, 4), -np.inf)
>>> mark_points(np.array([0.1, 9.0]), np.array([0.0, 0.0]), 0.1, 1, seen, 2.5)
>>> float(seen[2, 1]), int(np.isfinite(seen).sum())
(2.5, 1)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def mark_points(px, py, res, pad, seen, time):  # pragma: no cover - compiled
    """``seen[cell] = max(seen[cell], time)`` for the cell of every point ``(px[k], py[k])``."""
    n, m = seen.shape
    for k in range(px.shape[0]):
        i = math.floor(px[k] / res + 0.5) + pad
        j = math.floor(py[k] / res + 0.5) + pad
        if 0 <= i < n and 0 <= j < m and not seen[i, j] >= time:
            seen[i, j] = time


@njit(cache=True, nogil=True)
def beam_reach(r, max_range, clear_margin, clear_range):  # pragma: no cover - compiled
    """How far (m) a beam of range ``r`` clears: ``clear_margin`` short of its return, the
    whole ``clear_range`` without one (``inf``, ``>= max_range``), nothing for a reading that
    says nothing (``nan``, ``<= 0``); within ``[0, clear_range]``."""
    if math.isfinite(r) and r < max_range:
        reach = r - clear_margin
    else:
        reach = clear_range
    if math.isnan(r) or r <= 0:
        reach = 0.0
    return min(max(reach, 0.0), clear_range)


@njit(cache=True, nogil=True)
def mark_along(grid, value, ox, oy, c, s, reach, steps, res, pad):  # pragma: no cover
    """``grid[cell] = value`` for the cell of every point ``steps[t]`` (m) from ``(ox, oy)``
    along ``(c, s)``, up to ``reach``; cells outside ``grid`` are dropped."""
    n, m = grid.shape
    for t in range(steps.shape[0]):
        d = steps[t]
        if not d <= reach:
            break
        i = math.floor((ox + c * d) / res + 0.5) + pad
        j = math.floor((oy + s * d) / res + 0.5) + pad
        if 0 <= i < n and 0 <= j < m:
            grid[i, j] = value


@njit(cache=True, nogil=True)
def _first_step_to_test(live, ci, cj, steps, res):  # pragma: no cover - compiled
    """The first of ``steps`` (m, increasing) whose points may fall on a live cell, for
    points that far from a point of cell ``(ci, cj)``: the square of ``w`` cells either side
    of it holds none (every cell outside the array counts as live), and a point ``d`` from
    it lies at most ``d / res + 1`` cells off along each axis (one more is spared)."""
    n, m = live.shape
    w = 0
    while w < 64:
        r = w + 1       # is the ring r cells out free?
        if ci - r < 0 or ci + r >= n or cj - r < 0 or cj + r >= m:
            break
        free = True
        for i in range(ci - r, ci + r + 1):
            if live[i, cj - r] or live[i, cj + r]:
                free = False
                break
        if free:
            for j in range(cj - r + 1, cj + r):
                if live[ci - r, j] or live[ci + r, j]:
                    free = False
                    break
        if not free:
            break
        w = r
    if w == 0 or live[ci, cj]:
        return 0
    t = 0
    while t < steps.shape[0] and steps[t] / res + 2.0 <= w:   # a cell to spare
        t += 1
    return t


@njit(cache=True, nogil=True)
def laser_scan(ranges, rx, ry, bc, bs, x, y, c0, s0, offset, clear_margin, clear_range,
               max_range, steps, res, pad, seen, time, live):  # pragma: no cover - compiled
    """Insert one scan into ``seen``, as :meth:`core.localgrid.LocalGrid.add_laser` does.

    The returns are the finite ranges ``0 < r < max_range``; ``rx, ry`` are the cosines and
    sines of every beam's angle (robot frame), ``bc, bs`` those of every other beam's world
    angle.
    The robot is at ``(x, y)`` heading ``(c0, s0)``. First the cells every other beam passes
    (``steps`` along it, up to its reach) forget their returns, then the returns are marked.
    ``live`` (uint8, the shape of ``seen``) is 0 only where ``seen`` is ``-inf``: the cells
    to forget are those of the passed cells that are live (the others hold ``-inf``
    already), and it is kept so. The cells of a beam's points are computed first, in a loop
    of their own (vectorised)."""
    n, m = seen.shape
    ox = x + offset * c0
    oy = y + offset * s0
    nt = steps.shape[0]
    fi = np.empty(nt)
    fj = np.empty(nt)
    # the points of a beam within the square of cells around the laser's that holds no
    # live cell have nothing to forget: each beam starts past them
    t0 = _first_step_to_test(live, math.floor(ox / res + 0.5) + pad,
                             math.floor(oy / res + 0.5) + pad, steps, res)
    for b in range(bc.shape[0]):
        reach = beam_reach(ranges[2 * b], max_range, clear_margin, clear_range)
        k = 0
        while k < nt and steps[k] <= reach:
            k += 1
        c, s = bc[b], bs[b]
        for t in range(t0, k):  # as mark_along: floor((o + c * d) / res + 0.5), as a float
            d = steps[t]
            fi[t] = np.floor((ox + c * d) / res + 0.5)
            fj[t] = np.floor((oy + s * d) / res + 0.5)
        for t in range(t0, k):
            i = int(fi[t]) + pad
            j = int(fj[t]) + pad
            if 0 <= i < n and 0 <= j < m and live[i, j]:
                seen[i, j] = -np.inf
                live[i, j] = 0
    for b in range(ranges.shape[0]):
        r = ranges[b]
        if not (math.isfinite(r) and r < max_range and r > 0):
            continue
        px = offset + r * rx[b]
        py = r * ry[b]
        wx = x + c0 * px - s0 * py
        wy = y + s0 * px + c0 * py
        i = math.floor(wx / res + 0.5) + pad
        j = math.floor(wy / res + 0.5) + pad
        if 0 <= i < n and 0 <= j < m and not seen[i, j] >= time:
            seen[i, j] = time
            live[i, j] = 1


@njit(cache=True, nogil=True)
def cut_window_sonar(grid_map, hit, seen, until, i0, j0, time, memory, laser_memory, live,
                     map_occ, sensor, occ, use_hit=True, use_until=True
                     ):  # pragma: no cover - compiled
    """The ``(n, n)`` window at ``(i0, j0)`` of the grid: ``map_occ``, ``sensor`` (a hit
    younger than ``memory``, a laser return younger than ``laser_memory`` or a sonar mark
    whose ``until`` is later than ``live``, the time plus a tolerance) and their union
    ``occ``. Outside the grid nothing is sensed and everything is map. The inner loops run
    over contiguous rows without branches (vectorised). ``use_hit`` False: no hit is young
    (none is read), ``use_until`` False: no mark is live (none is read)."""
    n = occ.shape[0]
    gn, gm = grid_map.shape
    b0 = min(max(-j0, 0), n)
    b1 = max(min(gm - j0, n), b0)
    for a in range(n):
        i = i0 + a
        mo_row, so_row, oc_row = map_occ[a], sensor[a], occ[a]
        if i < 0 or i >= gn:
            lo, hi = n, n
        else:
            lo, hi = b0, b1
        for b in range(lo):
            mo_row[b] = True
            so_row[b] = False
            oc_row[b] = True
        for b in range(max(hi, lo), n):
            mo_row[b] = True
            so_row[b] = False
            oc_row[b] = True
        if lo >= hi:
            continue
        k = hi - lo
        m_in = grid_map[i, j0 + lo:j0 + hi]
        s_in = seen[i, j0 + lo:j0 + hi]
        mo_out, so_out, oc_out = mo_row[lo:hi], so_row[lo:hi], oc_row[lo:hi]
        for b in range(k):
            so_out[b] = (time - s_in[b]) < laser_memory
        if use_hit:
            h_in = hit[i, j0 + lo:j0 + hi]
            for b in range(k):
                so_out[b] = so_out[b] | ((time - h_in[b]) < memory)
        if use_until:
            u_in = until[i, j0 + lo:j0 + hi]
            for b in range(k):
                so_out[b] = so_out[b] | (u_in[b] > live)
        for b in range(k):
            mo = m_in[b]
            mo_out[b] = mo
            oc_out[b] = mo | so_out[b]


@njit(cache=True, nogil=True)
def square_d2(cx, cy, h, x, y):  # pragma: no cover - compiled
    """The squared distance (m^2) from ``(x, y)`` to the square of half side ``h`` centred at
    ``(cx, cy)`` (0 inside it)."""
    dx = max(abs(cx - x) - h, 0.0)
    dy = max(abs(cy - y) - h, 0.0)
    return dx * dx + dy * dy


@njit(cache=True, nogil=True)
def near_square_d2(grid_map, hit, seen, until, i0, j0, n, time, memory, laser_memory, live,
                   which, cx0, cy0, res, x, y):  # pragma: no cover - compiled
    """:func:`nearest_square_d2` of a layer of the ``(n, n)`` window at ``(i0, j0)`` that
    :func:`cut_window_sonar` would cut, without cutting it: ``which`` 0 all, 1 map, 2
    sensor; the window's cell ``(0, 0)`` is world lattice cell ``(cx0, cy0)``."""
    gn, gm = grid_map.shape
    h = 0.5 * res
    best = np.inf
    for a in range(n):
        i = i0 + a
        for b in range(n):
            j = j0 + b
            if 0 <= i < gn and 0 <= j < gm:
                mo = grid_map[i, j]
                so = (time - hit[i, j]) < memory or (time - seen[i, j]) < laser_memory or \
                    until[i, j] > live
            else:
                mo = True
                so = False
            if which == 0:
                on = mo or so
            elif which == 1:
                on = mo
            else:
                on = so
            if on:
                best = min(best, square_d2((cx0 + a) * res, (cy0 + b) * res, h, x, y))
    return best


@njit(cache=True, nogil=True)
def nearest_square_d2(layer, cx0, cy0, res, x, y):  # pragma: no cover - compiled
    """The least squared distance (m^2) from ``(x, y)`` to the square of a ``True`` cell of
    ``layer``, a window whose cell ``(0, 0)`` is world lattice cell ``(cx0, cy0)``, as
    :meth:`core.localgrid.Window.nearest_obstacle` measures it; ``inf`` when none is."""
    n, m = layer.shape
    h = 0.5 * res
    best = np.inf
    for a in range(n):
        for b in range(m):
            if layer[a, b]:
                best = min(best, square_d2((cx0 + a) * res, (cy0 + b) * res, h, x, y))
    return best


@njit(cache=True, nogil=True)
def mark_segments(ax, ay, bx, by, k, res, pad, occ):  # pragma: no cover - compiled
    """``occ[cell] = True`` for the cells of ``k[s]`` points evenly spaced along each segment
    ``s`` from ``(ax, ay)`` to ``(bx, by)``, end points included, as
    :func:`core.localgrid.rasterize_segments` samples them (point ``q`` at
    ``a + q / max(k - 1, 1) * (b - a)``); cells outside ``occ`` are dropped."""
    n, m = occ.shape
    for s in range(k.shape[0]):
        ks = k[s]
        den = max(ks - 1, 1)
        dx = bx[s] - ax[s]
        dy = by[s] - ay[s]
        for q in range(ks):
            t = q / den
            i = math.floor((ax[s] + t * dx) / res + 0.5) + pad
            j = math.floor((ay[s] + t * dy) / res + 0.5) + pad
            if 0 <= i < n and 0 <= j < m:
                occ[i, j] = True


@njit(cache=True, nogil=True)
def within_gate(occ, k, res, gate, out):  # pragma: no cover - compiled
    """``out[i, j]``: whether cell ``(i, j)`` lies within ``gate`` (m) of a ``True`` of
    ``occ`` (cell centres, cells of side ``res``): ``sqrt(d2) * res <= gate`` for the exact
    squared distance ``d2`` (cells) to the nearest -- SciPy's
    ``distance_transform_edt(~occ) * res <= gate``, bit for bit -- where ``k`` cells is more
    than ``gate``.

    The nearest occupied cell of a free cell has a free 4-neighbour (the neighbour towards
    the free cell is nearer to it), so only those border cells reach out, over the offsets
    within the gate (the square root and the product grow with ``d2``: the nearest is within
    the gate when any is)."""
    n, m = occ.shape
    near0 = 0.0 <= gate
    offs = np.empty(((2 * k + 1) * (2 * k + 1), 2), dtype=np.int64)
    no = 0
    for di in range(-k, k + 1):
        for dj in range(-k, k + 1):
            if (di != 0 or dj != 0) and math.sqrt(di * di + dj * dj) * res <= gate:
                offs[no, 0] = di
                offs[no, 1] = dj
                no += 1
    for i in range(n):
        for j in range(m):
            out[i, j] = occ[i, j] and near0
    for i in range(n):
        for j in range(m):
            if not occ[i, j]:
                continue
            if not ((i > 0 and not occ[i - 1, j]) or (i + 1 < n and not occ[i + 1, j]) or
                    (j > 0 and not occ[i, j - 1]) or (j + 1 < m and not occ[i, j + 1])):
                continue
            for q in range(no):
                a = i + offs[q, 0]
                b = j + offs[q, 1]
                if 0 <= a < n and 0 <= b < m:
                    out[a, b] = True
