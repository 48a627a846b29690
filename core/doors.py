"""Door geometry: the gap in the world a DOOR centre names, and the box checked for it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.interpoints import Door, Orientation
from core.world import World

DOOR_BAND = 0.2
"""How far (m) from the door centre, across its wall, wall faces belong to the door's wall."""
THIN_DOOR = 0.05
"""Half thickness (m) of a door in a wall drawn as a single line."""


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


def find_door_gap(world: World, centre: tuple[float, float],
                  orientation: Orientation | str) -> tuple[float, float, float, float]:
    """The box ``(x1, y1, x2, y2)`` (m) of the wall gap a door at ``centre`` closes.

    Along the wall the gap is :func:`find_gap`'s (so the simulator closes exactly the gap the
    navigator checks, and the console draws it); across it, it spans the faces of the walls
    that end at the jambs (the IAS corridor wall: y 8.3..8.4 m), or ``THIN_DOOR`` either side
    of a wall drawn as a single line.

    Raises
    ------
    ValueError
        When no such gap exists (a wall covers the centre, or nothing bounds it).

    Examples
    --------
    >>> from core.world import parse_world
    >>> w = parse_world("width 5000\\nheight 5000\\n0 2000 2000 2000\\n3000 2000 5000 2000")
    >>> [round(v, 3) for v in find_door_gap(w, (2.5, 2.0), "HORIZONTAL")]
    [2.0, 1.95, 3.0, 2.05]
    """
    orient = Orientation(str(orientation).upper())
    gap = find_gap(world, Door(centre[0], centre[1], orient))
    where = f"door at [{centre[0] * 1000:.0f}, {centre[1] * 1000:.0f}]"
    if gap is None:
        raise ValueError(f"{where}: no gap in a {orient.value.lower()} wall of the world "
                         "around the door centre; expected the centre between two wall ends "
                         "(check the DOOR edge and the world file)")
    s = world.segments
    if orient is Orientation.HORIZONTAL:
        a1, c1, a2, c2 = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
        cc = centre[1]
    else:
        a1, c1, a2, c2 = s[:, 1], s[:, 0], s[:, 3], s[:, 2]
        cc = centre[0]
    near = (np.abs(c1 - c2) < 1e-6) & (np.abs(c1 - cc) <= DOOR_BAND)
    lo, hi = np.minimum(a1, a2), np.maximum(a1, a2)
    bounding = near & ((np.abs(hi - gap.a) < 1e-6) | (np.abs(lo - gap.b) < 1e-6))
    faces = c1[bounding] if np.any(bounding) else np.array([cc])
    c_lo, c_hi = float(faces.min()), float(faces.max())
    if c_hi - c_lo < 1e-6:
        c_lo, c_hi = c_lo - THIN_DOOR, c_hi + THIN_DOOR
    if orient is Orientation.HORIZONTAL:
        return (gap.a, c_lo, gap.b, c_hi)
    return (c_lo, gap.a, c_hi, gap.b)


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
