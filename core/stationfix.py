"""The fixes that verify a station: the coordinate its own WALL or CORRIDOR leaves open, and
the scan matched to the map's walls.

A station's localization info (``WALL``, ``CORRIDOR``) fixes one coordinate and the heading;
along that wall the estimate is only as good as the odometry since the last corner or door,
which is not good enough to say "OK" at 5 cm. When the navigator verifies a station
(:class:`core.events.NavState` ``VERIFYING``) it looks in the same scan for what fixes the
other coordinate: a declared corner in view (all three), else a map wall across the
station's (the nearest such walls first, the best supported line wins). Only that one
coordinate is taken from it, and only when it moves the estimate by at most ``gate`` (m): a
line that far off is not the wall it was matched with.

Last, :func:`refine_by_map` matches the same scan to every laser-visible wall of the map
(:func:`core.scanmatch.match_scan`) and takes that pose when the match determines all three
components well: a station's own corner can be hidden (a chair before it) and the corner
left in view far off, with short arms -- its heading a degree off moves the pose by
centimetres, and the robot would correct back and forth about a station it stands on.

Units: metres, radians.

Examples
--------
A station 2 m from a wall across at x = 5 (the station's own wall, y = 0, fixes y): the
robot believes x = 3.0, the scan puts it at x = 2.94.

>>> import numpy as np
>>> from core.frames import LASER_ANGLES
>>> from core.interpoints import Localization, LocalizationKind, Orientation, Point
>>> from core.world import parse_world
>>> world = parse_world("width 8000\\nheight 4000\\n0 0 8000 0\\n5000 0 5000 4000")
>>> c = np.cos(LASER_ANGLES)
>>> with np.errstate(divide="ignore"):
...     r = np.where(c > 0.2, 2.06 / c, np.inf)        # the wall x = 5 seen ahead
>>> info = Localization(LocalizationKind.WALL, Orientation.HORIZONTAL, coord=0.0)
>>> axis = open_axis(Point(2, 3.0, 1.0, 0.0, info))
>>> fix = completing_fix(r, Pose(3.0, 1.0, 0.0), axis, world, [])
>>> axis, fix.method, round(fix.pose.x, 3), fix.pose.y
('x', 'wall across', 2.94, 1.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from core.estimate import Estimate
from core.features import DEFAULT_PARAMS
from core.frames import LaserScan
from core.geometry import Pose
from core.interpoints import Corner, Localization, LocalizationKind, Orientation, Point
from core.localization import localize, localize_any
from core.scanmatch import match_scan
from core.uncertainty import AXES
from core.world import World

GATE_M = 0.25
"""Largest move (m) of the open coordinate a completing fix may make."""
WALL_RANGE_M = 7.0
"""Walls across farther than this (m) from the estimate are not tried."""
MAX_WALLS = 6
"""At most this many walls across are tried, the nearest first."""
MAP_METHOD = "map match"
"""The method named in the fix event of :func:`refine_by_map`."""


@dataclass(frozen=True, slots=True)
class CompletingFix:
    """A fix of the coordinate a station's own feature leaves open.

    ``pose`` is the estimate with only that coordinate corrected (x for a HORIZONTAL station
    wall or corridor, y for a VERTICAL one); ``method`` names what gave it (``corner`` or
    ``wall across``).
    """

    pose: Pose
    method: str


def open_axis(point: Point) -> str | None:
    """The coordinate (``"x"`` or ``"y"``) the point's own localization leaves open, or None
    (a CORNER fixes all; no info fixes nothing this module can complete)."""
    info = point.localization
    if info is None or info.kind is LocalizationKind.CORNER or info.orientation is None:
        return None
    return "x" if info.orientation is Orientation.HORIZONTAL else "y"


def left_open(fixed: Sequence[str]) -> str | None:
    """The coordinate a fix that determines ``fixed`` (e.g. ``("y", "theta")``) leaves open,
    or None when it fixes both.

    >>> left_open(("y", "theta")), left_open(("x", "y", "theta"))
    ('x', None)
    """
    missing = [a for a in ("x", "y") if a not in fixed]
    return missing[0] if len(missing) == 1 else None


def _walls_across(world: World, estimate: Pose, axis: str) -> list[float]:
    """Coordinates of the laser-visible map walls that fix ``axis``, lie ahead of the laser
    (it sees forwards) and are long enough to be seen as a wall, nearest first."""
    s = world.segments[world.laser_visible]
    if axis == "x":   # vertical segments: x1 == x2
        sel = np.abs(s[:, 0] - s[:, 2]) < 1e-9
        coord, lo, hi, here, there = s[:, 0], np.minimum(s[:, 1], s[:, 3]), \
            np.maximum(s[:, 1], s[:, 3]), estimate.x, estimate.y
    else:
        sel = np.abs(s[:, 1] - s[:, 3]) < 1e-9
        coord, lo, hi, here, there = s[:, 1], np.minimum(s[:, 0], s[:, 2]), \
            np.maximum(s[:, 0], s[:, 2]), estimate.y, estimate.x
    gap = np.maximum(np.maximum(lo - there, there - hi), 0.0)
    dist = np.hypot(coord - here, gap)
    facing = math.cos(estimate.theta) if axis == "x" else math.sin(estimate.theta)
    sel &= (dist <= WALL_RANGE_M) & ((coord - here) * facing > 0.3) & \
        (hi - lo >= DEFAULT_PARAMS.wall_min_length)
    order = np.argsort(dist[sel], kind="stable")
    out: list[float] = []
    for c in coord[sel][order].tolist():
        if all(abs(c - o) > 0.05 for o in out):
            out.append(c)
    return out[:MAX_WALLS]


def completing_fix(ranges: np.ndarray, estimate: Pose, axis: str | None, world: World,
                   corners: Sequence[Corner], gate: float = GATE_M) -> CompletingFix | None:
    """The coordinate ``axis`` (``"x"`` or ``"y"``) a fix left open, measured in the scan
    ``ranges`` taken at ``estimate`` (already corrected by that fix), or None when nothing in
    view fixes it within ``gate`` (m) -- or ``axis`` is None."""
    if axis is None:
        return None
    value = None
    found = localize_any(ranges, estimate, corners, None)   # corners only
    if found is not None and found.accepted:
        value, method = getattr(found.pose, axis), "corner"
    else:
        best = None
        orientation = Orientation.VERTICAL if axis == "x" else Orientation.HORIZONTAL
        for coord in _walls_across(world, estimate, axis):
            across = Point(0, estimate.x, estimate.y, estimate.theta,
                           Localization(LocalizationKind.WALL, orientation, coord=coord))
            res = localize(ranges, estimate, across, corners)
            if res is not None and res.accepted and (best is None or res.support > best.support):
                best = res
        if best is not None:
            value, method = getattr(best.pose, axis), "wall across"
    if value is None or abs(value - getattr(estimate, axis)) > gate:
        return None
    pose = Pose(value, estimate.y, estimate.theta) if axis == "x" else \
        Pose(estimate.x, value, estimate.theta)
    return CompletingFix(pose, method)


def refine_by_map(est: Estimate, scan: LaserScan, point: Point, world: World) -> bool:
    """Correct ``est`` by the scan matched to the map's walls (:func:`core.scanmatch.match_scan`,
    at the estimate of the scan's time), when the match determines x, y and heading well and
    the estimate's uncertainty allows the move (else a ``badfix`` event); the fix is named
    after ``point``, with the method ``MAP_METHOD``. True when taken.

    Examples
    --------
    >>> from core.frames import LASER_ANGLES, LaserScan
    >>> from core.localgrid import LocalGrid
    >>> from core.navconfig import NavConfig
    >>> from core.world import parse_world
    >>> world = parse_world("width 4000\\nheight 3000\\n0 2000 3000 2000\\n3000 0 3000 2000")
    >>> est = Estimate(world, NavConfig(), LocalGrid(world), lambda kind, text, **data: None)
    >>> est.correction = Pose(-0.1, 0.1, 0.0)   # believed at (1.0, 1.0), truly at (1.1, 0.9)
    >>> a = LASER_ANGLES
    >>> with np.errstate(divide="ignore"):
    ...     r = np.minimum(np.where(np.cos(a) > 0, 1.9 / np.cos(a), np.inf),
    ...                    np.where(np.sin(a) > 0, 1.1 / np.sin(a), np.inf))
    >>> scan = LaserScan(r, 1.0, Pose(1.1, 0.9, 0.0))   # the odometry read (1.1, 0.9)
    >>> refine_by_map(est, scan, Point(2, 1.0, 1.0, 0.0, None), world)
    True
    >>> round(est.at(scan.pose).x, 3), round(est.at(scan.pose).y, 3)
    (1.1, 0.9)
    """
    at = est.at(scan.pose)
    found = match_scan(scan.ranges, at, world)
    if found is None or not est.consistent(at, found.pose, AXES, point, MAP_METHOD):
        return False
    est.apply(found.pose, scan.pose, point, MAP_METHOD, AXES)
    return True
