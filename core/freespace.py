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
    wall = np.zeros((h, w), dtype=bool)
    segs = clip_to_rect(world.segments, 0.0, 0.0, w * cell, h * cell)
    segs = segs[np.isfinite(segs).all(axis=1)]
    if len(segs):
        length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
        n = np.maximum(np.ceil(length / (cell * 0.25)).astype(int), 1) + 1
        seg_id = np.repeat(np.arange(len(segs)), n)
        start = np.cumsum(n) - n
        t = (np.arange(n.sum()) - start[seg_id]) / (n[seg_id] - 1)
        xs = segs[seg_id, 0] + t * (segs[seg_id, 2] - segs[seg_id, 0])
        ys = segs[seg_id, 1] + t * (segs[seg_id, 3] - segs[seg_id, 1])
        ix = np.clip(np.floor(xs / cell).astype(int), 0, w - 1)
        iy = np.clip(np.floor(ys / cell).astype(int), 0, h - 1)
        wall[iy, ix] = True
    labels, _ = ndimage.label(~wall)
    labels.setflags(write=False)
    fs = FreeSpace(labels, cell)
    _FREE_CACHE.setdefault(world, {})[key] = fs
    return fs
