"""Clearances between the things a randomizer places and the walls of the map (metres).

Every function takes the wall segments as an ``(N, 4)`` array of ``x1 y1 x2 y2`` (m), as
:attr:`core.world.World.segments` holds them.

Examples
--------
>>> import numpy as np
>>> walls = np.array([[0.0, 0.0, 10.0, 0.0]])       # one wall along y = 0
>>> float(point_clearance(walls, (5.0, 2.0)))
2.0
>>> round(float(ray_distance(walls, (5.0, 2.0), (0.0, -1.0))), 6)
2.0
>>> box_clearance(walls, (1.0, -1.0, 2.0, 1.0))     # a box across the wall
0.0
"""

from __future__ import annotations

import math

import numpy as np


def point_clearance(segs: np.ndarray, p: tuple[float, float]) -> float:
    """Distance (m) from point ``p`` to the nearest segment (``inf`` without segments)."""
    if len(segs) == 0:
        return math.inf
    return float(_point_seg_dist(segs, np.array([p], dtype=float)).min())


def _point_seg_dist(segs: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """``(P, N)`` distances from each of the ``pts`` ``(P, 2)`` to each segment."""
    a, b = segs[:, :2], segs[:, 2:]
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    rel = pts[:, None, :] - a[None, :, :]
    t = np.where(dd > 0, np.einsum("pij,ij->pi", rel, d) / np.where(dd > 0, dd, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    q = a[None, :, :] + t[..., None] * d[None, :, :]
    return np.hypot(*(pts[:, None, :] - q).transpose(2, 0, 1))


def _crosses(segs: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Which segments the segment ``p``-``q`` intersects (touching counts)."""
    a, b = segs[:, :2], segs[:, 2:]

    def orient(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - \
            (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])

    o1, o2 = orient(p, q, a), orient(p, q, b)
    o3, o4 = orient(a, b, p), orient(a, b, q)
    eps = 1e-12
    proper = (o1 * o2 <= eps) & (o3 * o4 <= eps)
    # collinear segments only intersect when their bounding boxes overlap
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    plo, phi = np.minimum(p, q), np.maximum(p, q)
    overlap = np.all((lo <= phi + eps) & (plo <= hi + eps), axis=1)
    return proper & overlap


def segment_clearance(segs: np.ndarray, p: tuple[float, float], q: tuple[float, float]) -> float:
    """Distance (m) between the segment ``p``-``q`` and the nearest wall segment (0 when they
    cross)."""
    if len(segs) == 0:
        return math.inf
    pp, qq = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    if _crosses(segs, pp, qq).any():
        return 0.0
    ends = _point_seg_dist(segs, np.array([pp, qq])).min()
    me = np.array([[pp[0], pp[1], qq[0], qq[1]]])
    back = _point_seg_dist(me, np.vstack([segs[:, :2], segs[:, 2:]])).min()
    return float(min(ends, back))


def box_clearance(segs: np.ndarray, box: tuple[float, float, float, float]) -> float:
    """Distance (m) between the axis-aligned ``box`` ``(x1, y1, x2, y2)`` and the nearest
    wall segment (0 when a segment crosses or lies inside the box)."""
    if len(segs) == 0:
        return math.inf
    x1, y1, x2, y2 = box
    inside = ((segs[:, 0] >= x1) & (segs[:, 0] <= x2) & (segs[:, 1] >= y1) & (segs[:, 1] <= y2))
    if inside.any():
        return 0.0
    corners = [(x1, y1), (x2, y1), (x2, y2), (x1, y2)]
    return min(segment_clearance(segs, corners[i], corners[(i + 1) % 4]) for i in range(4))


def ray_distance(segs: np.ndarray, p: tuple[float, float], direction: tuple[float, float],
                 max_range: float = 100.0) -> float:
    """Distance (m) from ``p`` along the unit vector ``direction`` to the first segment hit
    (``max_range`` when nothing is hit)."""
    if len(segs) == 0:
        return max_range
    px, py = p
    dx, dy = direction
    a, b = segs[:, :2], segs[:, 2:]
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    den = dx * ey - dy * ex
    ok = np.abs(den) > 1e-12
    den = np.where(ok, den, 1.0)
    wx, wy = a[:, 0] - px, a[:, 1] - py
    t = (wx * ey - wy * ex) / den  # along the ray
    u = (wx * dy - wy * dx) / den  # along the segment
    hit = ok & (t >= 0.0) & (u >= -1e-9) & (u <= 1.0 + 1e-9)
    return float(min(t[hit].min(), max_range)) if hit.any() else max_range


def circles_overlap(a: tuple[float, float, float], b: tuple[float, float, float],
                    margin: float = 0.0) -> bool:
    """Whether two circles ``(x, y, r)`` come closer than ``margin`` (m)."""
    return math.hypot(a[0] - b[0], a[1] - b[1]) < a[2] + b[2] + margin


def box_circle_distance(box: tuple[float, float, float, float],
                        c: tuple[float, float]) -> float:
    """Distance (m) from the point ``c`` to the box ``(x1, y1, x2, y2)`` (0 inside)."""
    x1, y1, x2, y2 = box
    dx = max(x1 - c[0], 0.0, c[0] - x2)
    dy = max(y1 - c[1], 0.0, c[1] - y2)
    return math.hypot(dx, dy)


def footprint_distance(kind: str, geom: tuple[float, ...], p: tuple[float, float]) -> float:
    """Distance (m) from point ``p`` to an obstacle's outline (``"box"`` or ``"circle"``)."""
    if kind == "box":
        return box_circle_distance(geom, p)  # type: ignore[arg-type]
    return max(math.hypot(p[0] - geom[0], p[1] - geom[1]) - geom[2], 0.0)


def path_distance(path: list[tuple[float, float]], p: tuple[float, float]) -> float:
    """Distance (m) from point ``p`` to the polyline ``path``."""
    segs = np.array([[*a, *b] for a, b in zip(path[:-1], path[1:], strict=True)], dtype=float)
    return float(_point_seg_dist(segs, np.array([p], dtype=float)).min())
