"""Ray casting against line segments and circles: the simulator's hot path, compiled.

The cast is a small loop compiled by numba (``_cast_kernel``): NumPy's per-call overhead
and its (rays x segments) temporaries cost more than the arithmetic (see
``benchmarks/bench_sim.py``).

Static world geometry is bucketed once per world in a :class:`SegmentGrid` (square cells,
1 m by default). For every cell and every casting range the grid keeps the indices of the
segments that may lie within that range of any point of the cell, so a cast only looks at
nearby geometry. Moving geometry (doors, boxes, people) is few and handed in per cast.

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


@njit(cache=True, nogil=True, error_model="numpy")
def _cast_kernel(ox, oy, per, dx, dy, seg_a, seg_b, circles, max_range, front_c, front_s,
                 front_margin, front):  # pragma: no cover - compiled
    """The cast, one ray at a time: ray ``i`` starts at origin ``i // per``.

    ``seg_a`` and ``seg_b`` are two segment sets (static candidates and moving ones), looked
    at as one. With ``front``, segments with both ends more than ``front_margin`` behind the
    direction ``(front_c, front_s)`` from origin 0 are skipped. The arithmetic is the one
    of the former NumPy version, operation for operation, so results are bit-identical.
    """
    n = dx.shape[0]
    best = np.empty(n)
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
    for i in range(n):
        o = i // per
        x0 = ox[o]
        y0 = oy[o]
        rdx = dx[i]
        rdy = dy[i]
        b_i = np.inf
        for j in range(ns):
            if not keep[j]:
                continue
            s = seg_a[j] if j < na else seg_b[j - na]
            px = s[0]
            py = s[1]
            ex = s[2] - px
            ey = s[3] - py
            # o + t d = p + u e  ->  t = (w x e) / (d x e),  u = (w x d) / (d x e),  w = p - o
            den = rdx * ey - rdy * ex
            wx = px - x0
            wy = py - y0
            inv = 1.0 / den  # parallel: inf -> t, u inf or nan -> no hit (numpy errors)
            t = (wx * ey - wy * ex) * inv
            u = (rdy * wx - rdx * wy) * inv
            if t >= 0.0 and u >= _LO and u <= _HI and t < b_i:
                b_i = t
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


def _f64(a, width: int) -> np.ndarray:
    if a is None or not len(a):
        return _EMPTY_SEGS if width == 4 else _EMPTY_CIRCLES
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1, width)


def cast_from(ox, oy, per: int, dx, dy, segments, extra, circles, max_range: float,
              front: tuple[float, float, float] | None = None) -> np.ndarray:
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
    return _cast_kernel(np.ascontiguousarray(ox, dtype=np.float64),
                        np.ascontiguousarray(oy, dtype=np.float64), int(per),
                        np.ascontiguousarray(dx, dtype=np.float64),
                        np.ascontiguousarray(dy, dtype=np.float64),
                        _f64(segments, 4), _f64(extra, 4), _f64(circles, 3), float(max_range),
                        float(fc), float(fs), float(fm), front is not None)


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
        self._tables: dict[float, list[np.ndarray]] = {}

    def _table(self, reach: float) -> list[np.ndarray]:
        table = self._tables.get(reach)
        if table is None:
            c = self.cell
            ix, iy = np.meshgrid(np.arange(self.nx), np.arange(self.ny), indexing="ij")
            x0 = (ix.ravel() * c)[:, None]
            y0 = (iy.ravel() * c)[:, None]
            # gap between each cell and each segment's bounding box, per axis
            gx = np.maximum(np.maximum(self._lo[None, :, 0] - (x0 + c), x0 - self._hi[None, :, 0]),
                            0.0)
            gy = np.maximum(np.maximum(self._lo[None, :, 1] - (y0 + c), y0 - self._hi[None, :, 1]),
                            0.0)
            near = gx * gx + gy * gy <= reach * reach
            table = [self.segments[row] for row in near]
            self._tables[reach] = table
        return table

    def candidates(self, x: float, y: float, reach: float) -> np.ndarray:
        """Segments (rows of ``segments``) that may lie within ``reach`` metres of ``(x, y)``.

        Conservative: every segment truly within reach is returned, some farther ones too.
        """
        if not (0.0 <= x <= self.nx * self.cell and 0.0 <= y <= self.ny * self.cell):
            return self.segments  # outside the grid: no culling guarantee, check everything
        i = min(int(x // self.cell), self.nx - 1)
        j = min(int(y // self.cell), self.ny - 1)
        return self._table(float(reach))[i * self.ny + j]
