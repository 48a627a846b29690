"""The world as a ROS occupancy map: a PGM image and the YAML that ``map_server`` and
``nav2_map_server`` read.

The rules (ROS ``map_server`` documentation):

- ``origin`` is the pose ``[x, y, yaw]`` of the image's lower-left pixel's lower-left
  corner in the map frame: ``[0, 0, 0]`` here, our world's origin (DESIGN 4.1);
- the image's first row is the top of the map (largest y): the loader flips the rows;
- with ``negate: 0`` a pixel of value ``v`` has occupancy ``p = (255 - v) / 255``; in
  ``trinary`` mode ``p > occupied_thresh`` is occupied (100), ``p < free_thresh`` free (0),
  anything else unknown (-1). We write 0 (occupied), 254 (free) and 205 (unknown), the
  values ``map_saver`` writes.

A cell is occupied when its centre lies within half a cell of a world segment: walls come
out one cell thick, and a wall on a cell boundary marks the cells on both sides. Every
segment counts, also those no sensor sees (table tops): the map is what keeps the robot
from them. Cells whose centre is outside the world rectangle (the last column and row
when the resolution does not divide the world) are unknown, unless a wall marks them.

Examples
--------
>>> from core.world import parse_world
>>> w = parse_world("width 400\\nheight 200\\n0 0 400 0\\n400 0 400 200\\n"
...                 "400 200 0 200\\n0 200 0 0\\n200 0 200 100")
>>> grid = occupancy(w, 0.1)
>>> grid.shape, int(grid[0, 0]), int(grid[0, 1]), int(grid[-1, 2])   # row 0 is the top
((2, 4), 100, 100, 100)
"""

from __future__ import annotations

import math

import numpy as np

from core.world import World

FREE, OCCUPIED, UNKNOWN = 0, 100, -1
"""Cell values as in ROS' ``nav_msgs/OccupancyGrid``."""
PIXEL = {FREE: 254, OCCUPIED: 0, UNKNOWN: 205}
"""The PGM value written for each cell value (what ``map_saver`` writes)."""
OCCUPIED_THRESH, FREE_THRESH = 0.65, 0.196
_TOL = 1e-9


def grid_shape(world: World, resolution: float) -> tuple[int, int]:
    """``(rows, cols)`` of the image covering the world at ``resolution`` (m per cell)."""
    cols = max(1, math.ceil(world.width / resolution - _TOL))
    rows = max(1, math.ceil(world.height / resolution - _TOL))
    return rows, cols


def occupancy(world: World, resolution: float = 0.05) -> np.ndarray:
    """The world as a ``(rows, cols)`` int8 grid of FREE/OCCUPIED/UNKNOWN, row 0 the top.

    Cell ``(r, c)`` has its centre at ``x = (c + 0.5) * res``,
    ``y = (rows - r - 0.5) * res`` (m).
    """
    if not resolution > 0:
        raise ValueError("the resolution must be positive")
    rows, cols = grid_shape(world, resolution)
    grid = np.full((rows, cols), FREE, dtype=np.int8)
    half = resolution / 2
    for x1, y1, x2, y2 in world.segments:
        c0 = max(int(math.floor(min(x1, x2) / resolution)) - 1, 0)
        c1 = min(int(math.ceil(max(x1, x2) / resolution)) + 1, cols)
        b0 = max(int(math.floor(min(y1, y2) / resolution)) - 1, 0)  # cell rows from the bottom
        b1 = min(int(math.ceil(max(y1, y2) / resolution)) + 1, rows)
        if c0 >= c1 or b0 >= b1:
            continue
        cx = (np.arange(c0, c1) + 0.5) * resolution
        cy = (np.arange(b0, b1) + 0.5) * resolution
        X, Y = np.meshgrid(cx, cy)
        vx, vy = x2 - x1, y2 - y1
        t = np.clip(((X - x1) * vx + (Y - y1) * vy) / (vx * vx + vy * vy), 0.0, 1.0)
        d = np.hypot(X - (x1 + t * vx), Y - (y1 + t * vy))
        hit = d <= half * (1 + 1e-6)
        bottom_rows = np.arange(b0, b1)
        grid[(rows - 1 - bottom_rows)[:, None].repeat(c1 - c0, 1)[hit],
             np.arange(c0, c1)[None, :].repeat(b1 - b0, 0)[hit]] = OCCUPIED
    xs = (np.arange(cols) + 0.5) * resolution
    ys = (rows - np.arange(rows) - 0.5) * resolution
    outside = (ys[:, None] > world.height + _TOL) | (xs[None, :] > world.width + _TOL)
    grid[outside & (grid == FREE)] = UNKNOWN
    return grid


def pgm_bytes(grid: np.ndarray, comment: str = "") -> bytes:
    """The grid as a binary PGM (``P5``, maxval 255), first row first."""
    pixels = np.full(grid.shape, PIXEL[UNKNOWN], dtype=np.uint8)
    pixels[grid == FREE] = PIXEL[FREE]
    pixels[grid == OCCUPIED] = PIXEL[OCCUPIED]
    head = "P5\n" + (f"# {comment}\n" if comment else "") + \
        f"{grid.shape[1]} {grid.shape[0]}\n255\n"
    return head.encode("ascii") + pixels.tobytes()


def yaml_text(image_name: str, resolution: float) -> str:
    """The ``map_server`` YAML of an image at ``resolution`` with its origin at 0 0."""
    return (f"image: {image_name}\n"
            f"mode: trinary\n"
            f"resolution: {resolution!r}\n"
            f"origin: [0.0, 0.0, 0.0]\n"
            f"negate: 0\n"
            f"occupied_thresh: {OCCUPIED_THRESH}\n"
            f"free_thresh: {FREE_THRESH}\n")
