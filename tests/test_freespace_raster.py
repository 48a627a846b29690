"""The free-space raster (core.freespace): the cells every wall touches, sampled every quarter
cell along it; walls along x or y are filled as runs of cells, with the same cells."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core.freespace import _wall_raster, clip_to_rect, free_space
from core.world import parse_world


def sampled(segs: np.ndarray, cell: float, w: int, h: int) -> np.ndarray:
    """The definition: samples every quarter cell (at most) along each segment, end points
    included, each marking the cell it falls in."""
    wall = np.zeros((h, w), dtype=bool)
    for x1, y1, x2, y2 in segs:
        n = max(math.ceil(math.hypot(x2 - x1, y2 - y1) / (cell * 0.25)), 1) + 1
        t = np.arange(n) / (n - 1)
        xs, ys = x1 + t * (x2 - x1), y1 + t * (y2 - y1)
        ix = np.clip(np.floor(xs / cell).astype(int), 0, w - 1)
        iy = np.clip(np.floor(ys / cell).astype(int), 0, h - 1)
        wall[iy, ix] = True
    return wall


COORD = st.integers(-500, 5500).map(lambda v: v / 1000)  # m, some outside 0..5 m


@st.composite
def walls(draw) -> np.ndarray:
    rows = []
    for _ in range(draw(st.integers(0, 12))):
        x1, y1, x2, y2 = (draw(COORD) for _ in range(4))
        kind = draw(st.sampled_from(["along x", "along y", "any", "point"]))
        if kind == "along x":
            y2 = y1
        elif kind == "along y":
            x2 = x1
        elif kind == "point":
            x2, y2 = x1, y1
        rows.append((x1, y1, x2, y2))
    return np.array(rows, dtype=float).reshape(-1, 4)


@settings(max_examples=200, deadline=None)
@given(walls(), st.sampled_from([0.1, 0.037, 0.25]))
def test_the_raster_holds_exactly_the_cells_of_the_quarter_cell_samples(segs, cell):
    w, h = math.ceil(5.0 / cell), math.ceil(4.0 / cell)
    clipped = clip_to_rect(segs, 0.0, 0.0, w * cell, h * cell)
    clipped = clipped[np.isfinite(clipped).all(axis=1)]
    assert np.array_equal(_wall_raster(clipped, cell, w, h), sampled(clipped, cell, w, h))


def test_a_wall_along_x_marks_every_cell_from_one_end_to_the_other():
    fs = free_space(parse_world("width 2000\nheight 1000\n250 500 1750 500"))
    row = fs.labels[5]
    assert (row[2:18] == 0).all() and row[1] != 0 and row[18] != 0

