"""Semantic checks of a waypoint file: the graph itself, and the graph against the world.

:func:`check_waypoints` is called by :func:`core.interpoints.parse_interpoints`; it returns
diagnostics and never raises. Errors stop a file from loading into the navigator, warnings
do not.

Graph codes (no world needed):

====  ===========================================================================
E301  reserved point number (0 and negative numbers belong to the program)
E302  a point number is declared twice
E303  there is no start point 1
E304  an edge names a point that is not declared
E305  an edge joins a point to itself
E306  two edges join the same points with different cost or door
W307  an edge is written twice
W308  a relative cost outside the thesis' advice 1.0..1.5
W309  a station cannot be reached from the start point 1
W310  a point is on no edge
W311  an edge is longer than 5 m (the thesis: "more than 4 or 5 metres is not a good idea")
W312  an edge is shorter than 1 m
W313  two points are closer than 1 m
W314  a CORNER is declared twice
W315  a point uses CORNER localization but no corner is declared within laser range
W316  an end point of a DOOR edge is not centred on its door
W317  an intermediate point has no localization info
====  ===========================================================================

World codes (``E4xx``/``W4xx``, with the world of the same map folder) are documented and
checked in :mod:`core.worldchecks`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

from core.diagnostics import Collector, Diagnostic, Severity, metres, mm
from core.frames import LASER_MAX_RANGE
from core.worldchecks import check_against_world

if TYPE_CHECKING:
    from core.interpoints import Edge, Point, Waypoints
    from core.world import World

COST_ADVICE = (1.0, 1.5)
EDGE_MAX = 5.0
EDGE_MIN = 1.0
POINT_MIN = 1.0

_E = Severity.ERROR
_W = Severity.WARNING


def check_waypoints(wp: Waypoints, world: World | None = None, *,
                    declared: Sequence[Point] | None = None) -> list[Diagnostic]:
    """All semantic checks of ``wp`` (and against ``world`` when given).

    Parameters
    ----------
    wp : Waypoints
        Parsed waypoints (their own ``diagnostics`` are ignored).
    world : World, optional
        The world of the same map folder.
    declared : sequence of Point, optional
        Every point declaration in file order, duplicates and reserved numbers included
        (the parser passes them; by default ``wp.points.values()``).

    Returns
    -------
    list of Diagnostic
    """
    out = Collector(wp)
    pts = list(declared) if declared is not None else list(wp.points.values())
    _check_numbers(out, wp, pts)
    _check_edges(out, wp)
    _check_corner_decls(out, wp, world is None)
    _check_spacing(out, wp)
    _check_door_alignment(out, wp)
    _check_localization_present(out, wp)
    if world is not None:
        # absurd coordinates (1e300 mm) may overflow: they are reported, not computed
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            check_against_world(out, wp, world)
    return out.items


def _check_numbers(out: Collector, wp: Waypoints, pts: list[Point]) -> None:
    seen: dict[int, int] = {}
    for p in pts:
        if p.number <= 0:
            out.add(_E, p.line, "number", "E301", f"point number {p.number} is reserved",
                    "0 and negative numbers belong to the program: use 1 (start), "
                    "2..31 (stations) or 32 and above (intermediate points)")
        elif p.number in seen:
            out.add(_E, p.line, "number", "E302",
                    f"point {p.number} is already declared on line {seen[p.number]}",
                    "give this point a new number, or remove one of the declarations")
        else:
            seen[p.number] = p.line
    if 1 not in wp.points:
        out.add(_E, 1, "line", "E303", "there is no start point 1",
                "declare the start position: `1 X Y ANGLE` (the robot's pose at the start)")


def _check_edges(out: Collector, wp: Waypoints) -> None:
    first: dict[frozenset[int], Edge] = {}
    for e in wp.edges:
        for role, n in (("a", e.a), ("b", e.b)):
            if n not in wp.points:
                out.add(_E, e.line, role, "E304", f"point {n} is not declared",
                        f"declare point {n} (`{n} X Y ...`) or correct the number")
        if e.a == e.b:
            out.add(_E, e.line, "b", "E305", f"edge joins point {e.a} to itself",
                    "an edge joins two different points")
            continue
        prev = first.get(e.key)
        if prev is None:
            first[e.key] = e
        elif (prev.cost, prev.door) != (e.cost, e.door):
            out.add(_E, e.line, "line", "E306",
                    f"edge {e.a}-{e.b} is already written on line {prev.line} "
                    "with another cost or door",
                    "keep one edge between two points (edges are undirected)")
        else:
            out.add(_W, e.line, "line", "W307",
                    f"edge {e.a}-{e.b} is already written on line {prev.line}",
                    "remove the repeated edge (edges are undirected)")
        lo, hi = COST_ADVICE
        if not lo <= e.cost <= hi:
            out.add(_W, e.line, "cost", "W308",
                    f"relative cost {e.cost:g} is outside the advised {lo:g}..{hi:g}",
                    "the thesis advises 1.0 in corridors, 1.1..1.2 in rooms, 1.5 at most: "
                    "high costs make the robot travel very long ways")
    # connectivity
    adj: dict[int, set[int]] = {n: set() for n in wp.points}
    for e in wp.edges:
        if e.a in adj and e.b in adj and e.a != e.b:
            adj[e.a].add(e.b)
            adj[e.b].add(e.a)
    if 1 in adj:
        seen = {1}
        stack = [1]
        while stack:
            for v in adj[stack.pop()]:
                if v not in seen:
                    seen.add(v)
                    stack.append(v)
        for n in wp.stations:
            if n not in seen:
                out.add(_W, wp.points[n].line, "number", "W309",
                        f"station {n} cannot be reached from the start point 1",
                        "connect it with EDGE lines to the rest of the graph")
    for n, p in wp.points.items():
        if not adj[n]:
            out.add(_W, p.line, "number", "W310", f"point {n} is on no edge",
                    f"connect it: `EDGE {n} M`, or remove it")


DOOR_ALIGN_TOL = 0.10
"""How far (m) the end points of a DOOR edge may be from the door's centre across its wall."""


def _check_door_alignment(out: Collector, wp: Waypoints) -> None:
    for e in wp.edges:
        d = e.door
        if d is None:
            continue
        horiz = d.orientation == "HORIZONTAL"
        for role, n in (("a", e.a), ("b", e.b)):
            p = wp.points.get(n)
            if p is None:
                continue
            off = (p.x - d.x) if horiz else (p.y - d.y)
            if abs(off) > DOOR_ALIGN_TOL:
                axis = "x" if horiz else "y"
                out.add(_W, e.line, role, "W316",
                        f"point {n} is {metres(abs(off))} m off the centre of the door it leads "
                        f"through ({axis} = {mm(d.x if horiz else d.y)})",
                        "the thesis: place a point on each side of a door, centred on it")


def _check_localization_present(out: Collector, wp: Waypoints) -> None:
    for p in wp.points.values():
        if p.is_intermediate and p.localization is None:
            out.add(_W, p.line, "number", "W317",
                    f"intermediate point {p.number} has no localization info",
                    "the thesis: give every intermediate point a localization method where "
                    "possible (`N X Y 0 CORNER`, `... CORRIDOR W H|V`, `... WALL C H|V`)")


def _check_corner_decls(out: Collector, wp: Waypoints, without_world: bool) -> None:
    seen: dict[tuple[float, float], int] = {}
    for c in wp.corners:
        k = (round(c.x, 3), round(c.y, 3))
        if k in seen:
            out.add(_W, c.line, "line", "W314",
                    f"corner {mm(c.x)} {mm(c.y)} is already declared on line {seen[k]}",
                    "remove the repeated CORNER line")
        else:
            seen[k] = c.line
    if not wp.points or not without_world:
        return  # with a world, W412 checks CORNER points with line of sight
    if wp.corners:
        cxy = np.array([(c.x, c.y) for c in wp.corners])
    else:
        cxy = np.zeros((0, 2))
    for p in wp.points.values():
        loc = p.localization
        if loc is None or loc.kind != "CORNER":
            continue
        d = np.hypot(cxy[:, 0] - p.x, cxy[:, 1] - p.y) if len(cxy) else np.zeros(0)
        if not np.any(d <= LASER_MAX_RANGE):
            out.add(_W, p.line, "loc", "W315",
                    f"point {p.number} uses CORNER but no corner is declared within "
                    f"{LASER_MAX_RANGE:g} m",
                    "declare a corner it can see: `CORNER X Y ORIENTATION CONCAVE|CONVEX`")


def _check_spacing(out: Collector, wp: Waypoints) -> None:
    for e in wp.edges:
        pa, pb = wp.points.get(e.a), wp.points.get(e.b)
        if pa is None or pb is None or e.a == e.b:
            continue
        d = math.hypot(pb.x - pa.x, pb.y - pa.y)
        if d > EDGE_MAX + 1e-9:
            out.add(_W, e.line, "line", "W311",
                    f"edge {e.a}-{e.b} is {metres(d)} m long (more than {EDGE_MAX:g} m)",
                    "the thesis advises points 1 to 5 m apart: add an intermediate point")
        elif d < EDGE_MIN - 1e-9:
            out.add(_W, e.line, "line", "W312",
                    f"edge {e.a}-{e.b} is only {d:.2f} m long (less than {EDGE_MIN:g} m)",
                    "the thesis advises points at least 1 m apart, closer only where "
                    "localization is difficult")
    nums = sorted(wp.points)
    if len(nums) < 2:
        return
    xy = np.array([wp.points[n].xy for n in nums])
    ok = np.isfinite(xy).all(axis=1)
    idx = np.flatnonzero(ok)
    # Chebyshev distance first (no squares: safe with absurd coordinates), then Euclidean
    pairs = cKDTree(xy[ok]).query_pairs(POINT_MIN - 1e-9, p=np.inf, output_type="ndarray")
    edge_keys = {e.key for e in wp.edges}
    for i, j in sorted((int(idx[p]), int(idx[q])) for p, q in pairs):
        a, b = nums[i], nums[j]
        dist = math.hypot(xy[i, 0] - xy[j, 0], xy[i, 1] - xy[j, 1])
        if dist >= POINT_MIN - 1e-9:
            continue
        if frozenset((a, b)) in edge_keys:
            continue  # reported as W312
        p = wp.points[b] if wp.points[b].line >= wp.points[a].line else wp.points[a]
        other = a if p.number == b else b
        out.add(_W, p.line, "number", "W313",
                f"points {a} and {b} are only {dist:.2f} m apart",
                f"move point {p.number} or merge it with point {other}: the thesis advises "
                "points at least 1 m apart")
