"""Vectorised ray casting against line segments and circles: the simulator's hot path.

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
    dx = np.asarray(dx, dtype=float)
    dy = np.asarray(dy, dtype=float)
    ox = np.broadcast_to(np.asarray(ox, dtype=float), dx.shape)
    oy = np.broadcast_to(np.asarray(oy, dtype=float), dx.shape)
    best = np.full(dx.shape, np.inf)
    if segments is not None and len(segments):
        s = np.asarray(segments, dtype=float)
        px, py = s[:, 0], s[:, 1]
        ex, ey = s[:, 2] - px, s[:, 3] - py
        # o + t d = p + u e  ->  t = (w x e) / (d x e),  u = (w x d) / (d x e),  w = p - o
        den = np.multiply.outer(dx, ey) - np.multiply.outer(dy, ex)
        if ox.ndim == 0 or np.all(ox == ox.flat[0]) and np.all(oy == oy.flat[0]):
            x0, y0 = float(ox.flat[0]) if ox.size else 0.0, float(oy.flat[0]) if oy.size else 0.0
            wx, wy = px - x0, py - y0            # one origin: w depends on the segment only
            tn = (wx * ey - wy * ex)[None, :]
            un = np.multiply.outer(dy, wx) - np.multiply.outer(dx, wy)
        else:
            wx = px[None, :] - ox[:, None]
            wy = py[None, :] - oy[:, None]
            tn = wx * ey[None, :] - wy * ex[None, :]
            un = wx * dy[:, None] - wy * dx[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / den                      # parallel: inf -> t, u inf or nan -> no hit
            t = tn * inv
            u = un * inv
            ok = (t >= 0.0) & (u >= -1e-9) & (u <= 1.0 + 1e-9)  # no leaks at joints
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    if circles is not None and len(circles):
        c = np.asarray(circles, dtype=float)
        cx = c[None, :, 0] - ox[:, None]
        cy = c[None, :, 1] - oy[:, None]
        b = cx * dx[:, None] + cy * dy[:, None]
        cc = cx * cx + cy * cy - c[None, :, 2] ** 2
        disc = b * b - cc
        with np.errstate(invalid="ignore"):
            root = np.sqrt(np.where(disc >= 0.0, disc, 0.0))
        t = b - root
        t = np.where(cc <= 0.0, 0.0, t)  # origin inside: immediate hit
        t = np.where((disc >= 0.0) & (t >= 0.0), t, np.inf)
        best = np.minimum(best, t.min(axis=1))
    best[best > max_range] = np.inf
    return best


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
