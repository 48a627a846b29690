"""Door geometry: the gap in the world a DOOR centre names, and the box checked for it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.interpoints import Door, Orientation
from core.world import World


@dataclass(frozen=True, slots=True)
class DoorGap:
    """The opening of a door in metres.

    ``a`` and ``b`` are the two jamb positions along the wall (x for a HORIZONTAL
    wall, y for a VERTICAL one); ``door`` is the DOOR it belongs to (centre and orientation).
    """

    door: Door
    a: float
    b: float

    @property
    def width(self) -> float:
        return self.b - self.a

    @property
    def endpoints(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The two jamb points on the door's centre line, in world coordinates (m)."""
        if self.door.orientation is Orientation.HORIZONTAL:
            return (self.a, self.door.y), (self.b, self.door.y)
        return (self.door.x, self.a), (self.door.x, self.b)


def find_gap(world: World, door: Door, search: float = 3.0, tol: float = 0.12) -> DoorGap | None:
    """The gap of the wall of ``door.orientation`` that contains the door centre.

    Looks at the world segments parallel to the door's wall within ``tol`` metres of its centre
    line and returns the free interval around the centre, or ``None`` when the centre is not in
    a gap (it lies on a wall, or no wall of that orientation runs there within ``search`` m).

    Examples
    --------
    >>> from core.world import parse_world
    >>> w = parse_world("width 5000\\nheight 5000\\n0 2000 1300 2000\\n2300 2000 5000 2000")
    >>> g = find_gap(w, Door(1.8, 2.0, Orientation.HORIZONTAL))
    >>> round(g.a, 3), round(g.b, 3)
    (1.3, 2.3)
    """
    segs = world.segments
    if door.orientation is Orientation.HORIZONTAL:
        along0, along1, across0, across1 = segs[:, 0], segs[:, 2], segs[:, 1], segs[:, 3]
        c_along, c_across = door.x, door.y
    else:
        along0, along1, across0, across1 = segs[:, 1], segs[:, 3], segs[:, 0], segs[:, 2]
        c_along, c_across = door.y, door.x
    parallel = (np.abs(across0 - across1) < 1e-6) & (np.abs(across0 - c_across) <= tol)
    lo = np.minimum(along0, along1)[parallel]
    hi = np.maximum(along0, along1)[parallel]
    if np.any((lo < c_along - 1e-6) & (hi > c_along + 1e-6)):
        return None  # the centre is on a wall
    left = hi[hi <= c_along + 1e-6]
    right = lo[lo >= c_along - 1e-6]
    if left.size == 0 or right.size == 0:
        return None
    a, b = float(left.max()), float(right.min())
    if c_along - a > search or b - c_along > search:
        return None
    return DoorGap(door, a, b)


def door_gaps(world: World, edges) -> dict[tuple[int, int], DoorGap]:
    """The gap of every DOOR edge whose door the world has, keyed ``(a, b)`` and ``(b, a)``.

    >>> from core.interpoints import Edge
    >>> from core.world import parse_world
    >>> w = parse_world("width 5000\\nheight 5000\\n0 2000 1300 2000\\n2300 2000 5000 2000")
    >>> e = Edge(1, 2, 1.0, Door(1.8, 2.0, Orientation.HORIZONTAL))
    >>> sorted(door_gaps(w, [e]))
    [(1, 2), (2, 1)]
    """
    gaps: dict[tuple[int, int], DoorGap] = {}
    for e in edges:
        if e.door is not None:
            gap = find_gap(world, e.door)
            if gap is not None:
                gaps[(e.a, e.b)] = gaps[(e.b, e.a)] = gap
    return gaps
