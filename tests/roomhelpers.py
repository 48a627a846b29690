"""A room on a door for the displacement tests (:mod:`core.displacement`): a 4 x 8 m window
of 0.1 m cells, the wall y = 5.0 m with a 1 m opening at x = 1.5 .. 2.5 m, its door, the
door's point on the room side, and boxes placed at will."""

from __future__ import annotations

import numpy as np

from core.interpoints import Door, Orientation
from core.localgrid import Window

RES = 0.1
DOOR = Door(2.0, 5.0, Orientation.HORIZONTAL)   # in the wall y = 5.0 of the windows below
POINT = (2.0, 3.5)                              # its point on the room side, 1.5 m off


def room(*boxes: tuple[float, float, float, float]) -> np.ndarray:
    """The room's occupancy with boxes (x1, y1, x2, y2) in m; cell (i, j) is centred at
    (i, j) * 0.1."""
    occ = np.zeros((40, 80), dtype=bool)
    occ[:, 50] = True
    occ[15:26, 50] = False
    x = np.arange(40)[:, None] * RES
    y = np.arange(80)[None, :] * RES
    for x1, y1, x2, y2 in boxes:
        occ |= (x >= x1 - 1e-9) & (x <= x2 + 1e-9) & (y >= y1 - 1e-9) & (y <= y2 + 1e-9)
    return occ


def window(occ: np.ndarray) -> Window:
    """``occ`` as the local grid's window (all of it sensed)."""
    return Window(occ, np.zeros_like(occ), occ, (-0.05, -0.05), RES, (0, 0), 0.0)
