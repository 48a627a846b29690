"""The compiled kernel of one gradient-planner step once its wavefront is settled
(:meth:`core.gradient.GradientPlanner.update`): the clearance around the robot, the descent
path, the commitment to last cycle's way, where to head, and the velocity command.

These were some forty small Python and NumPy operations a cycle around the kernels of
:mod:`core.pathkernels` and :mod:`core.fieldkernels`, whose overhead was most of a planner
step. :func:`step` does them in one call (numba, ``cache=True``: compiled once per machine),
operation for operation, so its answers are bit-identical to the Python code it replaces:
``math.hypot`` is CPython's (:func:`py_hypot`: its compensated algorithm, not the C library's
``hypot``), a sum of steps is NumPy's pairwise summation (:func:`np_sum`), an angle is wrapped
with Python's float modulo.

Cells are indexed ``[i, j]`` like :class:`core.localgrid.Window`; units are metres, radians,
seconds.

>>> py_hypot(3.0, 4.0), np_sum(np.arange(10.0), 0, 10)
(5.0, 45.0)
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from core import fieldkernels as fk
from core import pathkernels as pk
from core.gradientconfig import GradientConfig

DRIVE, NO_PATH, AT_GOAL, DESCEND, TIED = 0, 1, 2, 3, 4
"""What :func:`step` found: a command; no way to the goal (stop); at the goal point (stop);
no string pulled (the caller heads down ``-grad N`` on the completed field); a descent
crossed a tied cell (the caller resolves the predecessors and calls again)."""

_SPLIT = 134217729.0                       # 2 ** 27 + 1: Veltkamp's split of a double


@functools.lru_cache(maxsize=16)
def params(cfg: GradientConfig) -> np.ndarray:
    """The configuration as :func:`step` reads it (read-only float array, one per config).

    >>> params(GradientConfig())[:3].tolist()
    [0.27, 1.0, 0.7]
    """
    out = np.array([cfg.robot_radius, cfg.slow_distance, cfg.safe_distance,
                    cfg.distance_margin, cfg.v_min, cfg.v_max, cfg.w_min, cfg.w_max,
                    cfg.k_heading, cfg.turn_in_place, cfg.lookahead, cfg.commitment,
                    float(cfg.line_of_sight), float(cfg.steering == "path")])
    out.setflags(write=False)
    return out


@njit(cache=True, nogil=True)
def _two_product(a, b):  # pragma: no cover - compiled
    """``a * b`` exactly, as ``(hi, lo)`` (Dekker; what CPython's fma gives)."""
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@njit(cache=True, nogil=True)
def py_hypot(x, y):  # pragma: no cover - compiled
    """CPython's ``math.hypot(x, y)`` (``vector_norm`` of Modules/mathmodule.c), bit for bit."""
    ax, ay = abs(x), abs(y)
    big = ax if ax > ay else ay
    if math.isinf(ax) or math.isinf(ay):
        return math.inf
    if math.isnan(ax) or math.isnan(ay):
        return math.nan
    if big == 0.0:
        return big
    e = math.frexp(big)[1]
    tiny = 1.0
    if e < -1023:                                     # subnormal: scaled up first
        tiny = 2.2250738585072014e-308
        ax, ay = ax / tiny, ay / tiny
        e = math.frexp(big / tiny)[1]
    scale = math.ldexp(1.0, -e)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for v in (ax, ay):
        v *= scale
        hi, lo = _two_product(v, v)
        s = csum + hi
        frac2 += (csum - s) + hi
        csum = s
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi, lo = _two_product(-h, h)
    s = csum + hi
    frac2 += (csum - s) + hi
    csum = s
    frac1 += lo
    v = csum - 1.0 + (frac1 + frac2)
    h += v / (2.0 * h)
    return tiny * (h / scale)


@njit(cache=True, nogil=True)
def _block_sum(a, lo, n):  # pragma: no cover - compiled
    """NumPy's pairwise sum of ``a[lo:lo + n]`` for ``n <= 128``: 8 running sums."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        p = lo + i
        r0 += a[p]
        r1 += a[p + 1]
        r2 += a[p + 2]
        r3 += a[p + 3]
        r4 += a[p + 4]
        r5 += a[p + 5]
        r6 += a[p + 6]
        r7 += a[p + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True, nogil=True)
def np_sum(a, lo, hi):  # pragma: no cover - compiled
    """``float(a[lo:hi].sum())`` of a float array, as NumPy sums: pairwise (halves rounded
    down to a multiple of 8) down to blocks of at most 128, each summed in 8 running sums.
    The recursion is unrolled on a stack (numba's cache and recursion do not mix)."""
    if hi - lo <= 128:
        return _block_sum(a, lo, hi - lo)
    # post-order walk: a node's sum is its left half's plus its right half's
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    seen = np.zeros(64, dtype=np.bool_)
    vals = np.empty(64)
    top = 0
    los[0], ns[0] = lo, hi - lo
    nv = 0
    while top >= 0:
        n = ns[top]
        if n <= 128:
            vals[nv] = _block_sum(a, los[top], n)
            nv += 1
            top -= 1
            continue
        if seen[top]:
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            top -= 1
            continue
        seen[top] = True
        n2 = n // 2
        n2 -= n2 % 8
        first = los[top]
        los[top + 1], ns[top + 1], seen[top + 1] = first + n2, n - n2, False   # right
        los[top + 2], ns[top + 2], seen[top + 2] = first, n2, False            # left
        top += 2
    return vals[0]


@njit(cache=True, nogil=True)
def wrap_angle(a):  # pragma: no cover - compiled
    """:func:`core.geometry.wrap_angle`: ``(a + pi) % (2 pi) - pi`` with Python's modulo."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def heading(direction, theta, speed, par):  # pragma: no cover - compiled
    """:func:`core.steering.heading_command` as ``(v, w)``."""
    w_min, w_max, k, turn = par[6], par[7], par[8], par[9]
    e = wrap_angle(direction - theta)
    if abs(e) > turn:
        return 0.0, math.copysign(min(w_max, max(w_min, k * abs(e))), e)
    return speed * (1.0 - abs(e) / turn), max(-w_max, min(w_max, k * e))


@njit(cache=True, nogil=True)
def clearance_speed(clearance, par):  # pragma: no cover - compiled
    """:func:`core.steering.clearance_speed`."""
    r, slow, v_min, v_max = par[0], par[1], par[4], par[5]
    if not clearance >= r:
        return 0.0
    f = min(max((clearance - r) / (slow - r), 0.0), 1.0)
    return v_min + (v_max - v_min) * f


@njit(cache=True, nogil=True)
def clearance_at(occ, ri, rj, u, v, res, reach):  # pragma: no cover - compiled
    """Distance (m) from cell coordinates ``(u, v)`` (nearest cell ``(ri, rj)``) to the
    nearest occupied cell centre of ``occ`` within ``reach`` (m), looked for in a square
    patch; ``inf`` when there is none that close."""
    n, m = occ.shape
    k = int(math.ceil(reach / res))
    i0, j0 = max(ri - k, 0), max(rj - k, 0)
    i1, j1 = min(max(ri + k + 1, 0), n), min(max(rj + k + 1, 0), m)
    d2 = pk.nearest_occupied_d2(occ, i0, i1, j0, j1, u, v)
    if d2 == math.inf:
        return math.inf
    d = math.sqrt(d2) * res
    return d if d <= reach else math.inf


@njit(cache=True, nogil=True)
def line_of_sight(cost, a0, a1, b0, b1, zero):  # pragma: no cover - compiled
    """Whether the cells on the line ``a``-``b`` (cell coordinates) are all finite (``zero``:
    all of cost 0), sampled every half cell (:func:`core.pathkernels.line_free`)."""
    k = int(math.ceil(2.0 * py_hypot(b0 - a0, b1 - a1))) + 1
    return pk.line_free(cost, a0, a1, b0, b1, k, zero)


@njit(cache=True, nogil=True)
def _descend(pred, tie, m, i, j, max_steps, out, at):  # pragma: no cover - compiled
    """The descent path's flat cells from ``(i, j)`` into ``out[at:]``; its length, negated
    when it left a tied cell: :func:`core.fieldkernels.descend` on the flat views of the
    (C-contiguous) 2-D ``pred`` and ``tie``."""
    return fk.descend(pred.reshape(-1), tie.reshape(-1), i * m + j, max_steps, out[at:])


@njit(cache=True, nogil=True)
def step(cost, occ, fld, pred, tie, kept, use_kept, c0, c1, res, x, y, theta, ri, rj,
         gi, gj, gx, gy, par):  # pragma: no cover - compiled
    """One planner step on a settled wavefront: ``(status, v, w, direction, clearance,
    kept, path)``.

    ``fld``, ``pred`` and ``tie`` are the wavefront's (:class:`core.wavefront.Wavefront`,
    scanned at least to the robot's cell ``(ri, rj)`` and to the end of ``kept``); ``cost``
    and ``occ`` the window's (lattice cell ``(c0, c1)`` at index 0, cells of ``res`` m);
    the robot is at ``(x, y, theta)``, the goal used at ``(gx, gy)`` in cell ``(gi, gj)``.
    ``kept`` is last cycle's way in world lattice cells, weighed when ``use_kept``: it is
    kept from its point nearest the robot while it is free and at most ``commitment``
    costlier than the cheapest way (two nearly equal ways, left or right around someone, must
    not make the robot turn to and fro as the readings flicker), continued by the descent
    path where it no longer ends at the goal cell (a clipped goal moves with the robot).
    ``par`` is :func:`params`.
    ``status`` is one of :data:`DRIVE` ... :data:`TIED`; ``kept`` the way chosen (world
    lattice cells, empty without a way) and ``path`` its points (m).
    """
    n, m = cost.shape
    ru = x / res - c0
    rv = y / res - c1
    # the clearance: the nearest occupied cell centre within reach
    clearance = clearance_at(occ, ri, rj, ru, rv, res, max(par[1], par[2]) + 0.5)
    clearance = max(clearance - par[3], 0.0)
    none = np.zeros((0, 2), dtype=np.int64)
    if not (math.isfinite(fld[ri, rj]) and math.isfinite(cost[gi, gj])):
        return NO_PATH, 0.0, 0.0, math.nan, clearance, none, np.zeros((0, 2))
    # the descent path, and last cycle's way while it is free and not much costlier
    max_steps = 4 * (n + m)
    flat = np.empty(2 * max_steps + 2, dtype=np.int64)
    count = _descend(pred, tie, m, ri, rj, max_steps, flat, 0)
    if count < 0:
        return TIED, 0.0, 0.0, math.nan, clearance, none, np.zeros((0, 2))
    first, total = 0, count
    if use_kept:
        kk = kept.shape[0]
        terms = np.empty(kk)
        k0, d2, free = pk.old_way(kept, c0, c1, ru, rv, cost, fld, terms)
        if free:
            ei, ej = kept[kk - 1, 0] - c0, kept[kk - 1, 1] - c1
            end = fld[ei, ej]
            along = np_sum(terms, 0, kk - k0 - 1)
            along += math.sqrt(d2) * (1.0 + cost[kept[k0, 0] - c0, kept[k0, 1] - c1])
            best = fld[ri, rj]
            if along * res + end <= best * (1.0 + par[11]) + 0.1:
                at = count
                for q in range(k0, kk):
                    flat[at] = (kept[q, 0] - c0) * m + (kept[q, 1] - c1)
                    at += 1
                if end > 0.0:
                    more = _descend(pred, tie, m, ei, ej, max_steps, flat, at - 1)
                    if more < 0:
                        return TIED, 0.0, 0.0, math.nan, clearance, none, np.zeros((0, 2))
                    at += more - 1
                first, total = count, at - count
    cells = np.empty((total, 2), dtype=np.int64)
    for q in range(total):
        p = flat[first + q]
        cells[q, 0] = p // m
        cells[q, 1] = p - (p // m) * m
    way = np.empty((total, 2), dtype=np.int64)
    path = np.empty((total, 2))
    for q in range(total):
        way[q, 0] = cells[q, 0] + c0
        way[q, 1] = cells[q, 1] + c1
        path[q, 0] = way[q, 0] * res
        path[q, 1] = way[q, 1] * res
    # where to head: the goal in sight, else the farthest point of the way in a straight line
    speed = max(clearance_speed(clearance, par), par[4])
    gu = gx / res - c0
    gv = gy / res - c1
    if py_hypot(gu - ru, gv - rv) <= 1.5 or (par[12] != 0.0 and line_of_sight(
            cost, ru, rv, gu, gv, True)):
        ex, ey = gx - x, gy - y
        if py_hypot(ex, ey) < 1e-9:
            return AT_GOAL, 0.0, 0.0, math.nan, clearance, way, path
        direction = math.atan2(ey, ex)
    else:
        if par[13] == 0.0:
            return DESCEND, 0.0, 0.0, math.nan, clearance, way, path
        ahead = cells[:int(math.ceil(par[10] / res)) + 1]
        hit = pk.pull_string(cost, ru, rv, ahead) if ahead.shape[0] >= 2 else 0
        if hit <= 0:
            return DESCEND, 0.0, 0.0, math.nan, clearance, way, path
        if hit == total - 1:
            direction = math.atan2(gv - rv, gu - ru)
        else:
            direction = math.atan2(ahead[hit, 1] - rv, ahead[hit, 0] - ru)
    v, w = heading(direction, theta, speed, par)
    return DRIVE, v, w, direction, clearance, way, path
