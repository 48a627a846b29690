"""Ray casting against line segments and circles: the simulator's hot path, compiled.

The cast is a small loop compiled by numba (``_cast_kernel``): NumPy's per-call overhead
and its (rays x segments) temporaries cost more than the arithmetic (see
``benchmarks/bench_sim.py``).

Static world geometry is bucketed once per world in a :class:`SegmentGrid` (square cells,
1 m by default). For every cell and every casting range the grid keeps the segments that may
lie within that range of any point of the cell (found the first time a cast starts in the
cell), so a cast only looks at nearby geometry. Moving geometry (doors, boxes, people) is
few and handed in per cast.

All coordinates are metres, angles radians.

Examples
--------
>>> import numpy as np
>>> segs = np.array([[2.0, -1.0, 2.0, 1.0]])           # a wall 2 m ahead
>>> cast_rays(np.zeros(1), np.zeros(1), np.ones(1), np.zeros(1), segs, None, 8.0).tolist()
[2.0]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_EMPTY_SEGS = np.zeros((0, 4))
_EMPTY_CIRCLES = np.zeros((0, 3))
_HI = 1.0 + 1e-9  # u tolerance past a segment's ends: no leaks at joints
_LO = -1e-9


_TWO_PI = 2.0 * math.pi
_NEAR = 1e-3  # m: a segment this close to an origin is tested against every ray
_BEHIND = 0.05  # m: a sonar transducer skips segments this far behind it
_NONE = np.zeros(0)


@njit(cache=True, nogil=True, error_model="numpy")
def _cast_kernel(ox, oy, per, dx, dy, ang, cull, seg_a, seg_b, circles, max_range, front_c,
                 front_s, front_margin, front, each_c, each_s,
                 wedge):  # pragma: no cover - compiled
    """The cast: ray ``i`` starts at origin ``i // per``; ``best[i]`` is its first hit.

    ``seg_a`` and ``seg_b`` are two segment sets (static candidates and moving ones), looked
    at as one. With ``front``, segments with both ends more than ``front_margin`` behind the
    direction ``(front_c, front_s)`` from origin 0 are skipped; with ``each_c, each_s`` not
    empty, the same test is made for every origin ``g`` with the direction
    ``(each_c[g], each_s[g])`` (for rays within 90 deg of it: such a segment cannot be hit by
    them, so skipping it changes no result); with ``wedge`` too, where each origin's rays
    ascend in angle over less than 180 deg, so are segments with both ends more than
    ``front_margin`` beyond the line of its leftmost ray, or both beyond its rightmost's:
    they lie outside the wedge its rays sweep. With ``cull``, ``ang`` holds
    the rays' angles (rad, ``dx = cos(ang)``): where a group's angles ascend, each segment is
    tested only against the rays within the angle it subtends from the group's origin (plus
    a margin far wider than the ``u`` tolerance and the rounding); the others cannot hit it.
    The hit test is the arithmetic of the former NumPy version, operation for operation,
    so results are bit-identical to it.
    """
    n = dx.shape[0]
    best = np.full(n, np.inf)
    na = seg_a.shape[0]
    ns = na + seg_b.shape[0]
    keep = np.ones(ns, dtype=np.bool_)
    if front:
        x0, y0 = ox[0], oy[0]
        for j in range(ns):
            s = seg_a[j] if j < na else seg_b[j - na]
            f1 = (s[0] - x0) * front_c + (s[1] - y0) * front_s
            f2 = (s[2] - x0) * front_c + (s[3] - y0) * front_s
            keep[j] = (f1 > -front_margin) or (f2 > -front_margin)
    each = each_c.shape[0] > 0
    for g in range(ox.shape[0]):
        x0 = ox[g]
        y0 = oy[g]
        r0 = g * per
        r1 = min(r0 + per, n)
        if r1 <= r0:
            continue
        if each:
            ec = each_c[g]
            es = each_s[g]
            # the group's outermost rays (first: rightmost, last: leftmost)
            rcx, rcy, lcx, lcy = dx[r0], dy[r0], dx[r1 - 1], dy[r1 - 1]
            for j in range(ns):
                s = seg_a[j] if j < na else seg_b[j - na]
                ax = s[0] - x0
                ay = s[1] - y0
                bx = s[2] - x0
                by = s[3] - y0
                k = (ax * ec + ay * es > -front_margin) or (bx * ec + by * es > -front_margin)
                if k and wedge:
                    # both ends beyond the leftmost ray's line, or both beyond the rightmost's
                    m = front_margin
                    if lcx * ay - lcy * ax > m and lcx * by - lcy * bx > m:
                        k = False
                    elif rcx * ay - rcy * ax < -m and rcx * by - rcy * bx < -m:
                        k = False
                keep[j] = k
        ordered = cull
        if cull:
            for i in range(r0 + 1, r1):
                if not ang[i] >= ang[i - 1]:
                    ordered = False
                    break
        ga = ang[r0:r1]
        for j in range(ns):
            if not keep[j]:
                continue
            s = seg_a[j] if j < na else seg_b[j - na]
            px = s[0]
            py = s[1]
            ex = s[2] - px
            ey = s[3] - py
            wx = px - x0
            wy = py - y0
            tn = wx * ey - wy * ex
            lo_i = r0
            hi_i = r1
            ranges = 1
            l2 = ex * ex + ey * ey
            k_lo = 0
            k_hi = 0
            lo = 0.0
            hi = 0.0
            if ordered and l2 > 0.0:
                q = -(wx * ex + wy * ey) / l2
                q = min(max(q, 0.0), 1.0)
                dist = math.hypot(wx + q * ex, wy + q * ey)
                if dist > _NEAR:
                    a1 = math.atan2(wy, wx)
                    d = math.atan2(s[3] - y0, s[2] - x0) - a1
                    if d > math.pi:
                        d -= _TWO_PI
                    elif d < -math.pi:
                        d += _TWO_PI
                    m = 2e-9 * math.sqrt(l2) / dist + 1e-7
                    lo = min(a1, a1 + d) - m
                    hi = lo + abs(d) + 2.0 * m
                    k_lo = -2
                    k_hi = 2
                    ranges = 0
            for k in range(k_lo, k_hi + 1):
                if ranges == 0:
                    lk = lo + k * _TWO_PI
                    hk = hi + k * _TWO_PI
                    if hk < ga[0] or lk > ga[-1]:
                        continue
                    lo_i = r0 + np.searchsorted(ga, lk, side="left")
                    hi_i = r0 + np.searchsorted(ga, hk, side="right")
                for i in range(lo_i, hi_i):
                    rdx = dx[i]
                    rdy = dy[i]
                    # o + t d = p + u e -> t = (w x e) / (d x e), u = (w x d) / (d x e), w = p - o
                    den = rdx * ey - rdy * ex
                    inv = 1.0 / den  # parallel: inf -> t, u inf or nan -> no hit (numpy errors)
                    t = tn * inv
                    u = (rdy * wx - rdx * wy) * inv
                    if t >= 0.0 and u >= _LO and u <= _HI and t < best[i]:
                        best[i] = t
    for i in range(n):
        o = i // per
        x0 = ox[o]
        y0 = oy[o]
        rdx = dx[i]
        rdy = dy[i]
        b_i = best[i]
        for k in range(circles.shape[0]):
            cx = circles[k, 0] - x0
            cy = circles[k, 1] - y0
            r = circles[k, 2]
            b = cx * rdx + cy * rdy
            cc = cx * cx + cy * cy - r * r
            disc = b * b - cc
            t = b - np.sqrt(disc if disc >= 0.0 else 0.0)
            if cc <= 0.0:
                t = 0.0  # origin inside: immediate hit
            if disc >= 0.0 and t >= 0.0 and t < b_i:
                b_i = t
        best[i] = np.inf if b_i > max_range else b_i
    return best


@njit(cache=True, nogil=True)
def finish_ranges(r, noise, sigma, rel, scaled, lo, hi):  # pragma: no cover - compiled
    """Noisy readings in whole millimetres, in place; ``inf`` stays ``inf``.

    With ``scaled``, ``noise`` (m) is added as it is: ``round(clip(r + noise, lo, hi), 3)``
    (the laser); otherwise it is standard normal and scaled by the range:
    ``round(clip(r + (sigma + rel * r) * noise, lo, hi), 3)`` (the sonar). The arithmetic is
    NumPy's, operation for operation (``clip`` selects, ``round(v, 3)`` is
    ``rint(v * 1000) / 1000``), so results are bit-identical to the NumPy expressions.

    Examples
    --------
    >>> finish_ranges(np.array([1.00049, np.inf]), np.zeros(2), 0.0, 0.0, True, 0.0, 8.0).tolist()
    [1.0, inf]
    """
    for i in range(r.shape[0]):
        v = r[i]
        if not np.isfinite(v):
            continue
        if scaled:
            v = v + noise[i]
        else:
            v = v + (sigma + rel * v) * noise[i]
        v = min(max(v, lo), hi)
        r[i] = np.rint(v * 1000.0) / 1000.0
    return r


@njit(cache=True, nogil=True, error_model="numpy")
def sonar_kernel(x, y, th, ring, sonar_ang, cone, base, segs_lo, circ_lo, segs_hi, circ_hi,
                 split, noise, sigma, rel, lo, hi, max_range):  # pragma: no cover - compiled
    """The whole sonar reading from the pose ``(x, y, th)`` (see ``sim.sensors``).

    Transducer ``k`` points at ``th + sonar_ang[k]`` and sits at ``ring`` (m) from the centre
    that way; its cone is the rays at ``th + sonar_ang[k] + cone[j]``; its range is the
    shortest of them, made a noisy reading by :func:`finish_ranges` with the standard normal
    ``noise[k]``. With ``split``, the first half of the transducers (the low row) sees
    ``segs_lo, circ_lo`` and the second half ``segs_hi, circ_hi``; otherwise all see the low
    row's geometry. The angles, cosines and sines are NumPy's arithmetic element for element
    (``ang = th + sonar_ang``, ``rays = ang[:, None] + cone[None, :]``, libm's ``cos`` and
    ``sin``), so the reading is bit-identical to computing them with NumPy.
    """
    n = sonar_ang.shape[0]
    per = cone.shape[0]
    ox = np.empty(n)
    oy = np.empty(n)
    ac = np.empty(n)
    as_ = np.empty(n)
    cr = np.empty(n * per)
    sr = np.empty(n * per)
    for k in range(n):
        a = th + sonar_ang[k]
        ac[k] = math.cos(a)
        as_[k] = math.sin(a)
        ox[k] = x + ring * ac[k]
        oy[k] = y + ring * as_[k]
        for j in range(per):
            r = a + cone[j]
            cr[k * per + j] = math.cos(r)
            sr[k * per + j] = math.sin(r)
    out = np.empty(n)
    half = n // 2 if split else n
    dummy = cr[:0]
    narrow = True  # cones narrower than 80 deg each side: segments behind cannot echo
    ordered = True  # and ascending: those outside the wedge of a cone cannot either
    for j in range(per):
        if not abs(cone[j]) < 1.4:
            narrow = False
        if j > 0 and not cone[j] > cone[j - 1]:
            ordered = False
    for g in range(2 if split else 1):
        k0 = 0 if g == 0 else half
        k1 = half if g == 0 else n
        segs = segs_lo if g == 0 else segs_hi
        circ = circ_lo if g == 0 else circ_hi
        r = _cast_kernel(ox[k0:k1], oy[k0:k1], per, cr[k0 * per:k1 * per],
                         sr[k0 * per:k1 * per], dummy, False, base, segs, circ, max_range,
                         1.0, 0.0, _BEHIND, False, ac[k0:k1] if narrow else dummy,
                         as_[k0:k1] if narrow else dummy, narrow and ordered)
        for k in range(k0, k1):
            m = np.inf
            for i in range((k - k0) * per, (k - k0 + 1) * per):
                if r[i] < m:
                    m = r[i]
            out[k] = m
    return finish_ranges(out, noise, sigma, rel, False, lo, hi)


@njit(cache=True, nogil=True, error_model="numpy")
def laser_kernel(x, y, th, beams, draws, angle_sigma, range_sigma, margin, segs, extra, circles,
                 max_range):  # pragma: no cover - compiled
    """The whole laser scan from the pose ``(x, y, th)`` (see ``sim.sensors``).

    Beam ``i`` points at ``th + beams[i] + angle_sigma * draws[i]`` (``beams`` ascending);
    its range gets the noise ``range_sigma * draws[n + i]`` (m, ``n`` beams; ``draws`` holds
    ``2 n`` standard normal numbers). Segments more than ``margin`` behind the heading are
    skipped, the rays culled by angle, the ranges rounded by :func:`finish_ranges`. The
    angles, cosines and sines are NumPy's arithmetic element for element (libm's ``cos``
    and ``sin``), so the scan is bit-identical to computing them with NumPy.
    """
    n = beams.shape[0]
    ang = np.empty(n)
    ca = np.empty(n)
    sa = np.empty(n)
    noise = np.empty(n)
    for i in range(n):
        a = (th + beams[i]) + angle_sigma * draws[i]
        ang[i] = a
        ca[i] = math.cos(a)
        sa[i] = math.sin(a)
        noise[i] = range_sigma * draws[n + i]
    ox = np.empty(1)
    oy = np.empty(1)
    ox[0] = x
    oy[0] = y
    r = _cast_kernel(ox, oy, n, ca, sa, ang, True, segs, extra, circles, max_range,
                     math.cos(th), math.sin(th), margin, True, ox[:0], ox[:0], False)
    return finish_ranges(r, noise, 0.0, 0.0, True, 0.0, max_range)


@njit(cache=True, nogil=True, error_model="numpy")
def sense_kernel(x, y, th, beams, laser_draws, angle_sigma, range_sigma, margin, laser_segs,
                 laser_extra, laser_circles, laser_range, sonar_ang, cone, ring, sonar_segs,
                 segs_lo, circ_lo, segs_hi, circ_hi, split, sonar_draws, sonar_sigma, sonar_min,
                 sonar_range):  # pragma: no cover - compiled
    """One cycle's laser scan and sonar reading from ``(x, y, th)``, in one call.

    :func:`laser_kernel` when ``laser_draws`` is not empty (else an empty scan), then
    :func:`sonar_kernel` when ``sonar_draws`` is not empty (else an empty reading); the
    arguments are theirs. One compiled call a cycle instead of two saves the dispatch.
    """
    if laser_draws.shape[0]:
        scan = laser_kernel(x, y, th, beams, laser_draws, angle_sigma, range_sigma, margin,
                            laser_segs, laser_extra, laser_circles, laser_range)
    else:
        scan = np.empty(0)
    if sonar_draws.shape[0]:
        sonar = sonar_kernel(x, y, th, ring, sonar_ang, cone, sonar_segs, segs_lo, circ_lo,
                             segs_hi, circ_hi, split, sonar_draws, sonar_sigma, 0.01, sonar_min,
                             sonar_range, sonar_range)
    else:
        sonar = np.empty(0)
    return scan, sonar


def as_rows(a, width: int) -> np.ndarray:
    """``a`` as a C-contiguous float64 ``(N, width)`` array (``None`` or empty: shared empty)."""
    if a is None or not len(a):
        return _EMPTY_SEGS if width == 4 else _EMPTY_CIRCLES
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1, width)


def cast_from(ox, oy, per: int, dx, dy, segments, extra, circles, max_range: float,
              front: tuple[float, float, float] | None = None, angles=None) -> np.ndarray:
    """The compiled cast for the sensor models: rays grouped by origin, two segment sets.

    Parameters
    ----------
    ox, oy : ndarray, shape (O,)
        Origins (m); ray ``i`` starts at origin ``i // per``.
    per : int
        Rays per origin.
    dx, dy : ndarray, shape (O * per,)
        Unit ray directions.
    segments, extra : ndarray, shape (S, 4) or None
        Two sets of ``x1 y1 x2 y2`` segments (m), cast against as one.
    circles : ndarray, shape (C, 3) or None
        ``x y r`` (m).
    max_range : float
        Farther hits read ``inf``.
    front : (cos, sin, margin) or None
        Skip segments with both ends more than ``margin`` (m) behind the unit direction
        ``(cos, sin)`` from origin 0 (only for one origin).
    angles : ndarray, shape (O * per,) or None
        The rays' angles (rad) if ``dx, dy`` are their cosines and sines: then each segment
        is tested only against the rays of each origin within the angle it subtends (rays of
        an origin in ascending angle; otherwise, or without ``angles``, against all rays).

    Returns
    -------
    ndarray, shape (O * per,)
        Distances (m), ``inf`` for no hit within ``max_range``; the same as
        :func:`cast_rays` on the same rays, bit for bit.

    Examples
    --------
    >>> segs = np.array([[2.0, -1.0, 2.0, 1.0]])
    >>> cast_from(np.zeros(1), np.zeros(1), 2, np.array([1.0, 0.0]), np.array([0.0, 1.0]),
    ...           segs, None, None, 8.0).tolist()
    [2.0, inf]
    """
    fc, fs, fm = front if front is not None else (1.0, 0.0, 0.0)
    dx = np.ascontiguousarray(dx, dtype=np.float64)
    cull = angles is not None
    ang = np.ascontiguousarray(angles, dtype=np.float64) if cull else dx
    return _cast_kernel(np.ascontiguousarray(ox, dtype=np.float64),
                        np.ascontiguousarray(oy, dtype=np.float64), int(per), dx,
                        np.ascontiguousarray(dy, dtype=np.float64), ang, cull,
                        as_rows(segments, 4), as_rows(extra, 4), as_rows(circles, 3),
                        float(max_range),
                        float(fc), float(fs), float(fm), front is not None, _NONE, _NONE,
                        False)


def cast_rays(ox, oy, dx, dy, segments, circles, max_range: float) -> np.ndarray:
    """Distance along each ray to the first segment or circle it hits.

    Parameters
    ----------
    ox, oy : array_like, shape (R,) or scalar
        Ray origins (m).
    dx, dy : ndarray, shape (R,)
        Unit ray directions.
    segments : ndarray, shape (S, 4)
        ``x1 y1 x2 y2`` (m); may be empty.
    circles : ndarray, shape (C, 3) or None
        ``x y r`` (m); a ray starting inside a circle hits it at distance 0.
    max_range : float
        Rays that hit nothing closer than this get ``inf``.

    Returns
    -------
    ndarray, shape (R,)
        Distances in metres, ``inf`` for no hit within ``max_range``.
    """
    dx = np.atleast_1d(np.asarray(dx, dtype=np.float64))
    dy = np.atleast_1d(np.asarray(dy, dtype=np.float64))
    ox = np.asarray(ox, dtype=np.float64)
    oy = np.asarray(oy, dtype=np.float64)
    if ox.ndim == 0 and oy.ndim == 0:
        return cast_from(ox.reshape(1), oy.reshape(1), max(1, dx.shape[0]), dx, dy, segments,
                         None, circles, max_range)
    ox = np.broadcast_to(ox, dx.shape)
    oy = np.broadcast_to(oy, dx.shape)
    return cast_from(ox, oy, 1, dx, dy, segments, None, circles, max_range)


def box_segments(x1: float, y1: float, x2: float, y2: float) -> np.ndarray:
    """The four sides of an axis-aligned box as an ``(4, 4)`` segment array (m)."""
    xa, xb = min(x1, x2), max(x1, x2)
    ya, yb = min(y1, y2), max(y1, y2)
    return np.array([[xa, ya, xb, ya], [xb, ya, xb, yb], [xb, yb, xa, yb], [xa, yb, xa, ya]])


class SegmentGrid:
    """Static segments bucketed in square cells, for range-limited casts.

    Parameters
    ----------
    segments : ndarray, shape (N, 4)
        Static segments (m).
    width, height : float
        Extent of the world (m); a cast from outside it gets every segment.
    cell : float
        Cell size (m), 1 m by default.

    Examples
    --------
    >>> g = SegmentGrid(np.array([[0.0, 0.0, 10.0, 0.0], [0.0, 9.0, 10.0, 9.0]]), 10.0, 10.0)
    >>> g.candidates(5.0, 1.0, 2.0).tolist()
    [[0.0, 0.0, 10.0, 0.0]]
    """

    def __init__(self, segments: np.ndarray, width: float, height: float, cell: float = 1.0):
        self.segments = np.ascontiguousarray(np.asarray(segments, dtype=float).reshape(-1, 4))
        self.cell = float(cell)
        self.nx = max(1, math.ceil(width / cell))
        self.ny = max(1, math.ceil(height / cell))
        s = self.segments
        self._lo = np.stack([np.minimum(s[:, 0], s[:, 2]), np.minimum(s[:, 1], s[:, 3])], axis=1)
        self._hi = np.stack([np.maximum(s[:, 0], s[:, 2]), np.maximum(s[:, 1], s[:, 3])], axis=1)
        self._tables: dict[float, list[np.ndarray | None]] = {}
        self._last_key: tuple[int, float] | None = None
        self._last = self.segments

    def _cell(self, k: int, reach: float) -> np.ndarray:
        """The candidates of cell ``k`` (``i * ny + j``) for ``reach``, found on first use."""
        table = self._tables.get(reach)
        if table is None:
            table = self._tables[reach] = [None] * (self.nx * self.ny)
        segs = table[k]
        if segs is None:
            c = self.cell
            i, j = divmod(k, self.ny)
            x0, y0 = i * c, j * c
            # gap between the cell and each segment's bounding box, per axis
            gx = np.maximum(np.maximum(self._lo[:, 0] - (x0 + c), x0 - self._hi[:, 0]), 0.0)
            gy = np.maximum(np.maximum(self._lo[:, 1] - (y0 + c), y0 - self._hi[:, 1]), 0.0)
            segs = table[k] = self.segments[gx * gx + gy * gy <= reach * reach]
        return segs

    def candidates(self, x: float, y: float, reach: float) -> np.ndarray:
        """Segments (rows of ``segments``) that may lie within ``reach`` metres of ``(x, y)``.

        Conservative: every segment truly within reach is returned, some farther ones too.
        """
        if not (0.0 <= x <= self.nx * self.cell and 0.0 <= y <= self.ny * self.cell):
            return self.segments  # outside the grid: no culling guarantee, check everything
        i = min(int(x // self.cell), self.nx - 1)
        j = min(int(y // self.cell), self.ny - 1)
        key = (i * self.ny + j, reach)
        if key == self._last_key:  # the robot mostly stays in its cell from cycle to cycle
            return self._last
        self._last_key = key
        self._last = self._cell(key[0], float(reach))
        return self._last


def _warm_up() -> None:
    """Load (or compile, the first time) the kernels now, with the argument types the
    sensors use, so that no cast in a run pays numba's loading (about 0.5 s)."""
    one = np.zeros(1)
    seg = np.array([[1.0, -1.0, 1.0, 1.0]])
    cast_from(one, one, 1, np.ones(1), one, seg, None, None, 8.0, front=(1.0, 0.0, 0.05),
              angles=one)
    draws = np.zeros(2)
    draws.setflags(write=False)  # the sensors pass read-only views of their draws
    laser_kernel(0.0, 0.0, 0.0, one, draws, 0.0, 0.0, 0.05, seg, _EMPTY_SEGS, _EMPTY_CIRCLES,
                 8.0)
    sonar_kernel(0.0, 0.0, 0.0, 0.2, np.zeros(2), np.zeros(1), seg, _EMPTY_SEGS,
                 _EMPTY_CIRCLES, _EMPTY_SEGS, _EMPTY_CIRCLES, True, draws, 0.02, 0.01, 0.15,
                 5.0, 5.0)
    sense_kernel(0.0, 0.0, 0.0, one, draws, 0.0, 0.0, 0.05, seg, _EMPTY_SEGS, _EMPTY_CIRCLES,
                 8.0, np.zeros(2), np.zeros(1), 0.2, seg, _EMPTY_SEGS, _EMPTY_CIRCLES,
                 _EMPTY_SEGS, _EMPTY_CIRCLES, True, draws, 0.02, 0.15, 5.0)


_warm_up()
