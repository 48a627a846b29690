"""The world's free space as connected components of a raster (for enclosure checks).

>>> from core.world import parse_world
>>> w = parse_world("width 2000\\nheight 1000\\n1000 0 1000 1000")
>>> fs = free_space(w)
>>> fs.label_at(0.5, 0.5) != fs.label_at(1.5, 0.5), fs.label_at(9.0, 0.5)
(True, -1)
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

if TYPE_CHECKING:
    from core.world import World


def clip_to_rect(c: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Segments (N, 4) clipped to a rectangle (Liang-Barsky); NaN rows for those outside."""
    c = np.asarray(c, dtype=float).reshape(-1, 4)
    px, py = c[:, 0], c[:, 1]
    with np.errstate(over="ignore", invalid="ignore"):
        dx, dy = c[:, 2] - px, c[:, 3] - py
        t0, t1 = np.zeros(len(c)), np.ones(len(c))
        alive = np.isfinite(c).all(axis=1) & np.isfinite(dx) & np.isfinite(dy)
        for p, q in ((-dx, px - x0), (dx, x1 - px), (-dy, py - y0), (dy, y1 - py)):
            flat = p == 0
            alive &= ~(flat & (q < 0))
            r = np.where(flat, 0.0, q / np.where(flat, 1.0, p))
            t0 = np.where(~flat & (p < 0), np.maximum(t0, r), t0)
            t1 = np.where(~flat & (p > 0), np.minimum(t1, r), t1)
        alive &= t0 <= t1
        out = np.column_stack([px + t0 * dx, py + t0 * dy, px + t1 * dx, py + t1 * dy])
    out[~alive] = np.nan
    return out


def _runs(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every integer of the ranges ``lo[k]..hi[k]`` (both included, ``lo <= hi``), and the
    range ``k`` each one belongs to.

    >>> _runs(np.array([2, 7]), np.array([4, 7]))
    (array([2, 3, 4, 7]), array([0, 0, 0, 1]))
    """
    count = hi - lo + 1
    which = np.repeat(np.arange(len(lo)), count)
    first = np.cumsum(count) - count
    return lo[which] + (np.arange(count.sum()) - first[which]), which


def _wall_raster(segs: np.ndarray, cell: float, w: int, h: int) -> np.ndarray:
    """``(h, w)`` booleans: the cells of ``cell`` metres that the (clipped, finite) segments
    ``segs`` touch, as sampled every quarter cell along each segment.

    A segment along x or y marks every cell between the cells of its two end points (the
    samples, a quarter cell apart, miss none of them and reach no other), without sampling;
    the others are sampled.
    """
    wall = np.zeros((h, w), dtype=bool)
    if not len(segs):
        return wall
    x1, y1, x2, y2 = segs[:, 0], segs[:, 1], segs[:, 2], segs[:, 3]
    dx, dy = x2 - x1, y2 - y1
    length = np.hypot(dx, dy)
    n = np.maximum(np.ceil(length / (cell * 0.25)).astype(int), 1) + 1

    def cells(v: np.ndarray, size: int) -> np.ndarray:
        return np.clip(np.floor(v / cell).astype(int), 0, size - 1)

    horiz = dy == 0
    vert = (dx == 0) & ~horiz
    if horiz.any():  # the samples run from x1 to x1 + 1.0 * dx, at y1
        a = cells(x1[horiz], w)
        b = cells(x1[horiz] + dx[horiz], w)
        ix, k = _runs(np.minimum(a, b), np.maximum(a, b))
        wall[cells(y1[horiz], h)[k], ix] = True
    if vert.any():
        a = cells(y1[vert], h)
        b = cells(y1[vert] + dy[vert], h)
        iy, k = _runs(np.minimum(a, b), np.maximum(a, b))
        wall[iy, cells(x1[vert], w)[k]] = True
    other = ~(horiz | vert)
    if other.any():
        s, n = segs[other], n[other]
        seg_id = np.repeat(np.arange(len(s)), n)
        start = np.cumsum(n) - n
        t = (np.arange(n.sum()) - start[seg_id]) / (n[seg_id] - 1)
        xs = s[seg_id, 0] + t * (s[seg_id, 2] - s[seg_id, 0])
        ys = s[seg_id, 1] + t * (s[seg_id, 3] - s[seg_id, 1])
        wall[cells(ys, h), cells(xs, w)] = True
    return wall


FREE_CELL = 0.1
"""Cell size (m) of the free-space raster used for enclosure tests."""


@dataclass(frozen=True, eq=False)
class FreeSpace:
    """The world's free space as 4-connected components of a raster.

    ``labels[iy, ix]`` is 0 on a wall cell, else the component number of the cell whose lower
    left corner is ``(ix * cell, iy * cell)`` metres.
    """

    labels: np.ndarray
    cell: float

    def label_at(self, x: float, y: float) -> int:
        """Component at ``(x, y)`` metres (0 on a wall, -1 outside the raster)."""
        ix, iy = int(math.floor(x / self.cell)), int(math.floor(y / self.cell))
        h, w = self.labels.shape
        if not (0 <= ix < w and 0 <= iy < h):
            return -1
        return int(self.labels[iy, ix])


_FREE_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def free_space(world: World, cell: float = FREE_CELL) -> FreeSpace:
    """Rasterise the world's segments (all of them: table tops are solid) and label the
    free cells; cached per world.

    Examples
    --------
    >>> from core.world import parse_world
    >>> w = parse_world("width 2000\\nheight 1000\\n1000 0 1000 1000")
    >>> fs = free_space(w)
    >>> fs.label_at(0.5, 0.5) != fs.label_at(1.5, 0.5)
    True
    """
    key = (cell,)
    cached = _FREE_CACHE.get(world)
    if cached is not None and key in cached:
        return cached[key]
    # a huge world gets coarser cells: at most about 4 million, at most 4000 a side
    cell = max(cell, math.sqrt(world.width * world.height / 4e6), world.width / 4000,
               world.height / 4000)
    w = max(int(math.ceil(world.width / cell)), 1)
    h = max(int(math.ceil(world.height / cell)), 1)
    segs = clip_to_rect(world.segments, 0.0, 0.0, w * cell, h * cell)
    segs = segs[np.isfinite(segs).all(axis=1)]
    wall = _wall_raster(segs, cell, w, h)
    labels, _ = ndimage.label(~wall)
    labels.setflags(write=False)
    fs = FreeSpace(labels, cell)
    _FREE_CACHE.setdefault(world, {})[key] = fs
    return fs
