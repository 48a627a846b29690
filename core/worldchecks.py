"""The checks of a waypoint file against its world (points in the walls, edges through them,
doors, corridors, walls and corners that the world does not have). Called by
:func:`core.checks.check_waypoints` with the world of the same map folder.

====  ===========================================================================
E401  a point lies outside the world
E402  a point is inside an obstacle or closer to it than the robot's radius (0.27 m)
W403  a point has less than 0.4 m clearance
E404  an edge crosses a wall (without a DOOR, or away from its door)
E405  a DOOR centre is not in a gap of a wall of that orientation
E406  an edge with a DOOR does not pass through that door
W407  a DOOR centre is not in the middle of its gap
E408  a CORRIDOR point is not centred between the corridor walls
E409  a CORRIDOR width disagrees with the walls (or there is no corridor)
E410  no wall at a WALL coordinate within laser range of the point
E411  a declared CORNER has no such corner in the world
W412  a CORNER point sees no declared corner (line of sight, laser range)
W413  point 1 differs from the world's start ``position``
E414  a point is enclosed: inside furniture or a closed room, no free way from point 1
W415  an edge passes through a declared door's gap without writing DOOR
====  ===========================================================================
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from core.diagnostics import Collector, Severity, mm
from core.frames import LASER_MAX_RANGE
from core.freespace import FreeSpace, free_space
from core.geometry import closest_on_segments, wrap_angle
from core.robot import ROBOT_RADIUS

if TYPE_CHECKING:
    from core.interpoints import Point, Waypoints
    from core.world import World

CLEARANCE_WARN = 0.40
"""Clearance (m) below which a point gets a warning."""

_E = Severity.ERROR
_W = Severity.WARNING


# ------------------------------------------------------------------ geometry helpers

def _intersect(a: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Parameters of the intersections of segments ``a`` (M, 4) with segments ``s`` (N, 4).

    Returns ``(t, u, ok)``, each (M, N): the crossing is at ``a0 + t (a1 - a0)`` and
    ``s0 + u (s1 - s0)``; ``ok`` is False for parallel pairs.
    """
    rx = (a[:, 2] - a[:, 0])[:, None]
    ry = (a[:, 3] - a[:, 1])[:, None]
    sx = (s[:, 2] - s[:, 0])[None, :]
    sy = (s[:, 3] - s[:, 1])[None, :]
    qx = s[None, :, 0] - a[:, 0, None]
    qy = s[None, :, 1] - a[:, 1, None]
    den = rx * sy - ry * sx
    ok = np.abs(den) > 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ok, (qx * sy - qy * sx) / np.where(ok, den, 1.0), np.nan)
        u = np.where(ok, (qx * ry - qy * rx) / np.where(ok, den, 1.0), np.nan)
    return t, u, ok


def _crosses(a: np.ndarray, s: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    """(M, N) booleans: segment ``a[i]`` crosses or touches segment ``s[j]``."""
    t, u, ok = _intersect(a, s)
    with np.errstate(invalid="ignore"):
        return ok & (t >= -eps) & (t <= 1 + eps) & (u >= -eps) & (u <= 1 + eps)


def _blocked(a: np.ndarray, s: np.ndarray, margin: float = 0.02) -> np.ndarray:
    """(M,) booleans: the sight line ``a[i]`` is cut by a segment of ``s`` strictly before
    its end (``margin`` metres short of the end point, which usually lies on a wall)."""
    length = np.maximum(np.hypot(a[:, 2] - a[:, 0], a[:, 3] - a[:, 1]), 1e-12)
    t, u, ok = _intersect(a, s)
    tmax = (1.0 - margin / length)[:, None]
    with np.errstate(invalid="ignore"):
        hit = ok & (t > 1e-9) & (t < tmax) & (u >= -1e-9) & (u <= 1 + 1e-9)
    return hit.any(axis=1)


def _ray_distances(ox: np.ndarray, oy: np.ndarray, dx: float, dy: float,
                   s: np.ndarray, reach: float) -> np.ndarray:
    """Distance along each ray from ``(ox, oy)`` in direction ``(dx, dy)`` to the first
    segment of ``s`` (``inf`` when nothing within ``reach`` metres)."""
    return _first_hits(np.column_stack([ox, oy, ox + dx * reach, oy + dy * reach]), s, reach)


def _first_hits(rays: np.ndarray, s: np.ndarray, reach: float) -> np.ndarray:
    """Distance along each ray ``rays[i]`` (x1 y1 x2 y2, ``reach`` metres long) to the first
    segment of ``s`` (``inf`` when none)."""
    t, u, ok = _intersect(rays, s)
    with np.errstate(invalid="ignore"):
        hit = ok & (t > 1e-9) & (t <= 1.0) & (u >= -1e-9) & (u <= 1 + 1e-9)
    return np.where(hit, t, np.inf).min(axis=1, initial=np.inf) * reach


def _wall_line(world: World, j: int) -> str:
    x1, y1, x2, y2 = world.segments[j]
    return (f"the wall `{mm(x1)} {mm(y1)} {mm(x2)} {mm(y2)}` "
            f"(world line {int(world.lines[j])})")


# -------------------------------------------------------------------- world checks

CORRIDOR_CENTRE_TOL = 0.05
"""How far (m) a CORRIDOR point may be from the corridor's centre line."""
CORRIDOR_WIDTH_TOL = 0.10
"""How far (m) a CORRIDOR width may be from the measured distance between the walls."""
WALL_TOL = 0.03
"""How far (m) a WALL coordinate may be from a wall of that orientation."""
CORNER_POS_TOL = 0.03
CORNER_ANGLE_TOL = math.radians(15.0)
CORNER_ORIENT_TOL = math.radians(20.0)
DOOR_CENTRE_TOL = 0.05


def check_against_world(out: Collector, wp: Waypoints, world: World) -> None:
    segs = world.segments
    nums = sorted(wp.points)
    pts = [wp.points[n] for n in nums]
    if pts:
        px = np.array([p.x for p in pts])
        py = np.array([p.y for p in pts])
    else:
        px = py = np.zeros(0)
    inside = np.array([world.contains(p.x, p.y) for p in pts], dtype=bool)
    for p, ok in zip(pts, inside, strict=True):
        if not ok:
            out.add(_E, p.line, "x", "E401",
                    f"point {p.number} ({mm(p.x)}, {mm(p.y)}) lies outside the world "
                    f"({mm(world.width)} x {mm(world.height)} mm)",
                    "correct the coordinates (mm, origin at the lower left corner)")
    _check_start_pose(out, wp, world)
    if len(segs) == 0:
        return
    if pts:
        dist, _, _ = closest_on_segments(px, py, segs)
        nearest = dist.argmin(axis=1)
        for i, p in enumerate(pts):
            d = float(dist[i, nearest[i]])
            if not inside[i]:
                continue
            if d < ROBOT_RADIUS:
                out.add(_E, p.line, "x", "E402",
                        f"point {p.number} is {d:.2f} m from {_wall_line(world, nearest[i])}: "
                        f"the robot (radius {ROBOT_RADIUS:g} m) does not fit there",
                        f"move the point at least {CLEARANCE_WARN:g} m away from walls "
                        "and furniture")
            elif d < CLEARANCE_WARN:
                out.add(_W, p.line, "x", "W403",
                        f"point {p.number} has only {d:.2f} m clearance to "
                        f"{_wall_line(world, nearest[i])}",
                        f"give the robot (radius {ROBOT_RADIUS:g} m) at least "
                        f"{CLEARANCE_WARN:g} m clearance")
    fs = free_space(world)
    p1 = wp.points.get(1)
    home = fs.label_at(p1.x, p1.y) if p1 is not None else -1
    if home > 0:
        for i, p in enumerate(pts):
            lab = fs.label_at(p.x, p.y)
            if inside[i] and lab > 0 and lab != home:
                out.add(_E, p.line, "x", "E414",
                        f"point {p.number} is enclosed by walls: inside furniture or a closed "
                        "room, with no free way from the start point 1",
                        "move the point into the free space the robot can reach")
    _check_edges_world(out, wp, world)
    _check_localization(out, wp, world)
    _check_corners_world(out, wp, world, fs, {fs.label_at(p.x, p.y) for p in pts} - {0, -1})


def _check_start_pose(out: Collector, wp: Waypoints, world: World) -> None:
    p, s = wp.points.get(1), world.start
    if p is None or s is None:
        return
    dth = abs(wrap_angle(p.final_angle - s.theta))
    if math.hypot(p.x - s.x, p.y - s.y) > 0.01 or dth > math.radians(1.0):
        out.add(_W, p.line, "x", "W413",
                f"start point 1 ({mm(p.x)} {mm(p.y)} {math.degrees(p.final_angle):.0f}) "
                f"differs from the world's position ({mm(s.x)} {mm(s.y)} "
                f"{math.degrees(s.theta) % 360:.0f})",
                "make point 1 and the world file's `position` line agree")


def _check_edges_world(out: Collector, wp: Waypoints, world: World) -> None:
    from core.doors import find_gap

    segs = world.segments
    edges = [e for e in wp.edges if e.a in wp.points and e.b in wp.points and e.a != e.b]
    if not edges:
        return
    ea = np.array([(wp.points[e.a].x, wp.points[e.a].y, wp.points[e.b].x, wp.points[e.b].y)
                   for e in edges])
    cross = _crosses(ea, segs)
    gap_of = {k: find_gap(world, e.door) for k, e in enumerate(edges) if e.door is not None}
    gaps = {(g.door.orientation, round(g.a, 3), round(g.b, 3)): g
            for g in gap_of.values() if g is not None}
    for k, e in enumerate(edges):
        if e.door is None:
            for g in gaps.values():
                if _passes_gap(ea[k], g):
                    d = g.door
                    out.add(_W, e.line, "line", "W415",
                            f"edge {e.a}-{e.b} passes through the door at ({mm(d.x)}, "
                            f"{mm(d.y)}) but does not say DOOR",
                            f"write `EDGE {e.a} {e.b} {e.cost:.1f} DOOR {mm(d.x)} {mm(d.y)} "
                            f"{d.orientation.value}` so that a closed door is recognised")
                    break
        hits = np.flatnonzero(cross[k])
        if hits.size:
            what = "crosses" if e.door is None else "crosses, besides its door,"
            more = f" and {hits.size - 1} more" if hits.size > 1 else ""
            hint = ("route the edge through a door gap and write `DOOR X Y H|V`, or add an "
                    "intermediate point so that every edge has direct visibility")
            out.add(_E, e.line, "line", "E404",
                    f"edge {e.a}-{e.b} {what} {_wall_line(world, hits[0])}{more}", hint)
        if e.door is None:
            continue
        d = e.door
        gap = gap_of[k]
        horiz = d.orientation == "HORIZONTAL"
        if gap is None:
            out.add(_E, e.line, "door", "E405",
                    f"door centre ({mm(d.x)}, {mm(d.y)}) is not in a gap of a "
                    f"{d.orientation.value.lower()} wall",
                    "write the centre of the opening between the door jambs, and HORIZONTAL "
                    "for a door in a wall along x, VERTICAL for one along y")
            continue
        mid = 0.5 * (gap.a + gap.b)
        along = d.x if horiz else d.y
        if abs(along - mid) > DOOR_CENTRE_TOL:
            out.add(_W, e.line, "door", "W407",
                    f"door centre is {abs(along - mid):.2f} m from the middle of its gap "
                    f"({mm(gap.a)}..{mm(gap.b)} mm)",
                    f"write {'x' if horiz else 'y'} = {mm(mid)}")
        across = d.y if horiz else d.x
        if not _passes_gap(ea[k], gap):
            out.add(_E, e.line, "door", "E406",
                    f"edge {e.a}-{e.b} does not pass through its door "
                    f"({mm(gap.a)}..{mm(gap.b)} mm at {'y' if horiz else 'x'} = "
                    f"{mm(across)})",
                    "put the edge's points on both sides of the door, centred on it")


def _passes_gap(edge: np.ndarray, gap) -> bool:
    """Whether the segment ``edge`` (x1 y1 x2 y2) meets the door's centre line inside
    the gap."""
    x1, y1, x2, y2 = edge
    horiz = gap.door.orientation == "HORIZONTAL"
    c0, c1 = (y1, y2) if horiz else (x1, x2)
    l0, l1 = (x1, x2) if horiz else (y1, y2)
    across = gap.door.y if horiz else gap.door.x
    if (c0 - across) * (c1 - across) > 0 or c0 == c1:
        return False
    at = l0 + (across - c0) / (c1 - c0) * (l1 - l0)
    return bool(gap.a <= at <= gap.b)


_CORRIDOR_OFFSETS = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
"""Where (m, along the corridor) the walls of a CORRIDOR point are measured."""


def _corridor_walls(pts: list[Point], segs: np.ndarray,
                    reach: float) -> dict[int, tuple[float, float]]:
    """For each CORRIDOR point (with an orientation) of ``pts``: the median distances (m)
    to the walls on both sides (up and down for a HORIZONTAL corridor, right and left for
    a VERTICAL one; ``inf`` when none within ``reach``), measured by five rays on each side
    at :data:`_CORRIDOR_OFFSETS`, all points' rays in one intersection."""
    numbers, blocks = [], []
    for p in pts:
        loc = p.localization
        if loc is None or loc.kind != "CORRIDOR" or loc.orientation is None:
            continue
        # walls along x (HORIZONTAL corridor): measure up and down, at a few offsets
        if loc.orientation == "HORIZONTAL":
            ox, oy, d1, d2 = p.x + _CORRIDOR_OFFSETS, np.full(5, p.y), (0.0, 1.0), (0.0, -1.0)
        else:
            ox, oy, d1, d2 = np.full(5, p.x), p.y + _CORRIDOR_OFFSETS, (1.0, 0.0), (-1.0, 0.0)
        for dx, dy in (d1, d2):
            blocks.append(np.column_stack([ox, oy, ox + dx * reach, oy + dy * reach]))
        numbers.append(p.number)
    if not numbers:
        return {}
    med = np.median(_first_hits(np.concatenate(blocks), segs, reach).reshape(-1, 2, 5), axis=2)
    return {n: (float(up), float(down)) for n, (up, down) in zip(numbers, med, strict=True)}


def _walls_seen(pts: list[Point], segs: np.ndarray, reach: float) -> dict[int, bool]:
    """For each WALL point (with an orientation) of ``pts``: whether the laser sees, within
    ``reach`` m, the closest point of a wall of that orientation at its coordinate
    (:data:`WALL_TOL`); one distance computation and one sight test for all points."""
    walls = [p for p in pts if p.localization is not None and p.localization.kind == "WALL"
             and p.localization.orientation is not None]
    if not walls:
        return {}
    d, qx, qy = closest_on_segments(np.array([p.x for p in walls]),
                                    np.array([p.y for p in walls]), segs)
    horiz = np.array([p.localization.orientation == "HORIZONTAL" for p in walls])[:, None]
    c = np.array([p.localization.coord for p in walls], dtype=float)[:, None]
    # a HORIZONTAL wall has both ends' y at the coordinate, a VERTICAL one both ends' x
    end1 = np.where(horiz, segs[None, :, 1], segs[None, :, 0])
    end2 = np.where(horiz, segs[None, :, 3], segs[None, :, 2])
    near = (np.abs(end1 - c) <= WALL_TOL) & (np.abs(end2 - c) <= WALL_TOL) & (d <= reach)
    i, j = np.nonzero(near)
    px = np.array([p.x for p in walls])
    py = np.array([p.y for p in walls])
    sight = np.column_stack([px[i], py[i], qx[i, j], qy[i, j]])
    visible = set(i[~_blocked(sight, segs)].tolist()) if len(i) else set()
    return {p.number: k in visible for k, p in enumerate(walls)}


def _check_localization(out: Collector, wp: Waypoints, world: World) -> None:
    segs = world.segments
    reach = LASER_MAX_RANGE
    pts = list(wp.points.values())
    corridor = _corridor_walls(pts, segs, reach)
    wall_seen = _walls_seen(pts, segs, reach)
    for p in pts:
        loc = p.localization
        if loc is None or loc.kind == "CORNER" or loc.orientation is None:
            continue
        horiz = loc.orientation == "HORIZONTAL"
        if loc.kind == "CORRIDOR":
            up, down = corridor[p.number]
            assert loc.width is not None
            if not (math.isfinite(up) and math.isfinite(down)):
                sides = "walls above and below" if horiz else "walls left and right"
                out.add(_E, p.line, "loc", "E409",
                        f"point {p.number} has no {sides} within {reach:g} m for its CORRIDOR",
                        "use CORRIDOR only between two parallel walls, or use WALL/CORNER")
                continue
            measured = up + down
            if abs(measured - loc.width) > CORRIDOR_WIDTH_TOL:
                out.add(_E, p.line, "width", "E409",
                        f"corridor width {mm(loc.width)} mm disagrees with the walls, "
                        f"{mm(measured)} mm apart here",
                        f"write CORRIDOR {mm(measured)}")
            off = 0.5 * (up - down)
            if abs(off) > CORRIDOR_CENTRE_TOL:
                axis, val = ("y", p.y + off) if horiz else ("x", p.x + off)
                out.add(_E, p.line, "y" if horiz else "x", "E408",
                        f"point {p.number} is {abs(off):.2f} m off the corridor's centre line",
                        f"a CORRIDOR point must be centred between both walls: {axis} = "
                        f"{mm(val)}")
        elif loc.kind == "WALL":
            assert loc.coord is not None
            c = loc.coord
            if not wall_seen[p.number]:
                axis = "y" if horiz else "x"
                hint = (f"write the {axis} of a {loc.orientation.value.lower()} wall the "
                        "laser can see from here (the face towards the point)")
                alt = _visible_wall_coord(p.x, p.y, horiz, c, segs, reach)
                if alt is not None:
                    hint += f": the nearest such coordinate is {mm(alt)}"
                out.add(_E, p.line, "coord", "E410",
                        f"point {p.number} sees no {loc.orientation.value.lower()} wall at "
                        f"{axis} = {mm(c)} within {reach:g} m", hint)


def _visible_wall_coord(x: float, y: float, horiz: bool, want: float, segs: np.ndarray,
                        reach: float) -> float | None:
    """The coordinate of a visible wall of that orientation nearest to ``want`` (m)."""
    a, b = (1, 3) if horiz else (0, 2)
    idx = np.flatnonzero(np.abs(segs[:, a] - segs[:, b]) < 1e-6)
    if idx.size == 0:
        return None
    d, qx, qy = closest_on_segments(np.array([x]), np.array([y]), segs[idx])
    near = d[0] <= reach
    if not near.any():
        return None
    idx, qx, qy = idx[near], qx[0][near], qy[0][near]
    sight = np.column_stack([np.full(idx.size, x), np.full(idx.size, y), qx, qy])
    vis = idx[~_blocked(sight, segs)]
    if vis.size == 0:
        return None
    coords = segs[vis, a]
    return float(coords[np.argmin(np.abs(coords - want))])


def _world_corners(world: World, xs: list[float], ys: list[float]) -> list[list[float]]:
    """Corners of the world at each point ``(xs[i], ys[i])``: for every pair of walls
    meeting there at about 90 degrees, the direction (rad) of the bisector of the wedge
    between them. One distance computation for all points."""
    if not xs:
        return []
    near = closest_on_segments(np.array(xs), np.array(ys), world.segments)[0] <= CORNER_POS_TOL
    walls: list[list[int]] = [[] for _ in xs]
    for i, j in zip(*(k.tolist() for k in np.nonzero(near)), strict=True):
        walls[i].append(j)
    segs = world.segments.tolist()  # Python floats: the same values, faster in math.*
    return [_corners_at(segs, x, y, at) for x, y, at in zip(xs, ys, walls, strict=True)]


def _corners_at(segs: list[list[float]], x: float, y: float, walls: list[int]) -> list[float]:
    """The corner bisectors (rad) at ``(x, y)`` formed by the segments ``segs[walls]``
    (those within :data:`CORNER_POS_TOL` of it)."""
    rays: list[float] = []
    for j in walls:
        x1, y1, x2, y2 = segs[j]
        for ex, ey in ((x1, y1), (x2, y2)):
            if math.hypot(ex - x, ey - y) > CORNER_POS_TOL:
                rays.append(math.atan2(ey - y, ex - x))
    out = []
    for i in range(len(rays)):
        for k in range(i + 1, len(rays)):
            diff = wrap_angle(rays[k] - rays[i])
            if abs(abs(diff) - math.pi / 2) <= CORNER_ANGLE_TOL:
                out.append(rays[i] + diff / 2)
    return out


def _free_side(fs: FreeSpace, free: set[int], x: float, y: float, direction: float,
               dist: float = 0.3) -> bool | None:
    """Whether the cell ``dist`` m from ``(x, y)`` towards ``direction`` is in the space the
    waypoints share (None when that cell is a wall cell or outside)."""
    lab = fs.label_at(x + dist * math.cos(direction), y + dist * math.sin(direction))
    if lab <= 0:
        return None
    return lab in free


def _corners_seen(wp: Waypoints, segs: np.ndarray) -> dict[int, bool]:
    """For each CORNER point: whether it sees a declared corner (within laser range, in
    front of the corner's solid, the sight line not cut by a wall).

    Most points see one of their first candidates: the sight lines are tested in rounds,
    the first candidate of every point still looking, then the next two, four, ..., each
    round one intersection for all points.
    """
    todo: dict[int, list[tuple[float, float, float, float]]] = {}
    corners = [(c.x, c.y, math.cos(c.orientation), math.sin(c.orientation))
               for c in wp.corners]
    for p in wp.points.values():
        loc = p.localization
        if loc is None or loc.kind != "CORNER":
            continue
        cand = todo.setdefault(p.number, [])
        for cx, cy, cos, sin in corners:
            vx, vy = p.x - cx, p.y - cy
            if math.hypot(vx, vy) > LASER_MAX_RANGE:
                continue
            if vx * cos + vy * sin >= 0:
                continue  # the point is behind the corner's solid
            cand.append((p.x, p.y, cx, cy))
    seen = dict.fromkeys(todo, False)
    start, size = 0, 1
    while todo := {n: c for n, c in todo.items() if not seen[n] and len(c) > start}:
        sights = [(n, line) for n, c in todo.items() for line in c[start:start + size]]
        blocked = _blocked(np.array([line for _, line in sights]), segs, CORNER_POS_TOL + 0.01)
        for (n, _), b in zip(sights, blocked.tolist(), strict=True):
            seen[n] = seen[n] or not b
        start, size = start + size, 2 * size
    return seen


def _check_corners_world(out: Collector, wp: Waypoints, world: World, fs: FreeSpace,
                         free: set[int]) -> None:
    found_at = _world_corners(world, [c.x for c in wp.corners], [c.y for c in wp.corners])
    for c, found in zip(wp.corners, found_at, strict=True):
        want = c.orientation if c.convex else c.orientation + math.pi
        match = [b for b in found
                 if abs(wrap_angle(b - want)) <= CORNER_ORIENT_TOL]
        kind = "convex" if c.convex else "concave"
        if match and free:
            # the solid must lie towards the orientation, the waypoints' space opposite it
            solid = _free_side(fs, free, c.x, c.y, c.orientation)
            open_ = _free_side(fs, free, c.x, c.y, c.orientation + math.pi)
            if solid is True or open_ is False:
                other = "CONCAVE" if c.convex else "CONVEX"
                out.add(_E, c.line, "type", "E411",
                        f"the walls at ({mm(c.x)}, {mm(c.y)}) form a corner, but the solid "
                        f"material is not at {math.degrees(c.orientation) % 360:.0f} degrees "
                        "(the robot's free space is there)",
                        f"write {other} with orientation "
                        f"{math.degrees(c.orientation + math.pi) % 360:.0f}: the orientation is "
                        "the bisector pointing into the solid material")
            continue
        if match:
            continue
        if not found:
            msg = f"no two walls meet at about 90 degrees at ({mm(c.x)}, {mm(c.y)})"
            hint = "write the point where the two walls of the corner meet"
        else:
            sides = ", ".join(sorted({f"{math.degrees(b if c.convex else b + math.pi) % 360:.0f}"
                                      for b in found}))
            msg = (f"the {kind} corner at ({mm(c.x)}, {mm(c.y)}) does not have its solid "
                   f"side at {math.degrees(c.orientation) % 360:.0f} degrees")
            hint = (f"the walls there give {sides} for a {kind} corner; the orientation is the "
                    "bisector pointing into the solid material (45 = solid up and right)")
        out.add(_E, c.line, "line", "E411", msg, hint)
    if not wp.points:
        return
    seen = _corners_seen(wp, world.segments)
    for p in wp.points.values():
        loc = p.localization
        if loc is None or loc.kind != "CORNER":
            continue
        if not seen[p.number]:
            out.add(_W, p.line, "loc", "W412",
                    f"point {p.number} uses CORNER but sees no declared corner within "
                    f"{LASER_MAX_RANGE:g} m",
                    "declare a corner visible from here (`CORNER X Y ORIENTATION "
                    "CONCAVE|CONVEX`), or use WALL or CORRIDOR")
