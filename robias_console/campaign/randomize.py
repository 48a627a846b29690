"""Seeded randomizers: one family and one seed give one plain scenario file.

What is drawn, in this order, from ``numpy.random.default_rng([seed, crc32(family name)])``:
the start offset, the odometry error, doors that close, boxes, chairs, people. Everything is
placed clear of the walls (and of the doors' gaps for boxes), off the robot's true start, off
every station and clear of the obstacles already there; a box leaves at least its family's
``free`` width beside it; people walk laps that stay clear of walls, obstacles and the start.
Only what the scenario format holds (DESIGN 4.4) is written; a person who does not give way
(``yields``) gets ``yields = false`` (a fraction draws one number per person, after its lap).

Examples
--------
>>> from robias_console.campaign.spec import parse_spec
>>> from robias_console.mapfiles import load_map
>>> from robias_console.paths import default_map_dir
>>> files = load_map(default_map_dir())
>>> spec = parse_spec('name = "x"\\nseeds = [4]\\ngoto = 9\\n[[family]]\\nname = "c"\\n'
...                   'scenario = "nominal"\\n[family.chairs]\\ncount = 1', files,
...                   default_map_dir())
>>> text = scenario_text(spec.families[0], 4, files)
>>> "[[obstacles]]" in text and "seed = 4" in text
True
"""

from __future__ import annotations

import math
import tomllib
import zlib
from dataclasses import dataclass

import numpy as np

from core.geometry import Pose, wrap_angle
from core.planner import PlanError, plan_waypoints
from core.robot import ROBOT_RADIUS
from robias_console.campaign import geometry as geo
from robias_console.campaign.spec import Family
from robias_console.campaign.tomlout import to_toml
from robias_console.mapfiles import MapFiles
from sim.scenario import parse_scenario
from sim.simulator import start_pose

MM = 0.001
TRIES = 400
"""Draws per placed item before the randomizer gives up (:class:`RandomizeError`)."""
WALL_MARGIN = 0.03
"""Clearance (m) between anything placed and a wall."""
START_MARGIN = 0.3
"""Clearance (m) between the robot's footprint at its true start and anything placed."""
STATION_MARGIN = 0.1
"""Clearance (m) between a robot's footprint on a station and an obstacle."""
DOOR_KEEPOUT = 0.8
"""No box closer than this (m) to a door centre: a box is no door blocker."""


class RandomizeError(ValueError):
    """The family's content cannot be placed (too much of it for the space it is given)."""


@dataclass(frozen=True)
class _Placed:
    kind: str
    geom: tuple[float, ...]


def rng_for(family: Family, seed: int) -> np.random.Generator:
    """The generator of one run's randomized content (independent of the run order)."""
    return np.random.default_rng([int(seed), zlib.crc32(family.name.encode())])


def _draw(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(r[0]) if r[0] == r[1] else float(rng.uniform(r[0], r[1]))


def _count(rng: np.random.Generator, r: tuple[int, int]) -> int:
    return int(r[0]) if r[0] == r[1] else int(rng.integers(r[0], r[1] + 1))


def _edges(files: MapFiles, where: tuple[int, int] | None) -> list[tuple[tuple[float, float],
                                                                         tuple[float, float]]]:
    pts = files.waypoints.points
    if where is None:
        pairs = [(e.a, e.b) for e in files.waypoints.edges if e.a in pts and e.b in pts]
    else:
        try:
            pairs = plan_waypoints(files.waypoints, *where).edges
        except PlanError as exc:
            raise RandomizeError(f"`where = [{where[0]}, {where[1]}]`: {exc}") from None
    out = [(pts[a].xy, pts[b].xy) for a, b in pairs]
    return [(a, b) for a, b in out if math.hypot(b[0] - a[0], b[1] - a[1]) > 0.2]


def _on_edge(rng, edges, lo: float = 0.0, hi: float = 1.0):
    """A random point on the edges (chosen by length), its unit direction and normal."""
    lengths = np.array([math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in edges])
    a, b = edges[int(rng.choice(len(edges), p=lengths / lengths.sum()))]
    t = float(rng.uniform(lo, hi))
    L = math.hypot(b[0] - a[0], b[1] - a[1])
    u = ((b[0] - a[0]) / L, (b[1] - a[1]) / L)
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), u, (-u[1], u[0]), (a, b)


def _obstacle_segments(placed: list[_Placed]) -> np.ndarray:
    """The outlines of obstacles as segments (circles as circumscribed 16-gons)."""
    segs: list[list[float]] = []
    for p in placed:
        if p.kind == "box":
            x1, y1, x2, y2 = p.geom
            c = [(x1, y1), (x2, y1), (x2, y2), (x1, y2)]
            segs += [[*c[i], *c[(i + 1) % 4]] for i in range(4)]
        else:
            x, y, r = p.geom
            R = r / math.cos(math.pi / 16)
            ang = [2 * math.pi * k / 16 for k in range(17)]
            q = [(x + R * math.cos(a), y + R * math.sin(a)) for a in ang]
            segs += [[*q[i], *q[i + 1]] for i in range(16)]
    return np.array(segs, dtype=float).reshape(-1, 4)


def _free_beside(box: tuple[float, float, float, float], u: tuple[float, float],
                 nrm: tuple[float, float], walls: np.ndarray, placed: list[_Placed]) -> float:
    """The width (m) left free on the freer side of ``box`` across its edge (unit direction
    ``u``, normal ``nrm``), to the walls and the obstacles ``placed`` before it: the least of
    the widths at the box's two ends and its middle, on the side where that is larger."""
    solid = np.vstack([walls, _obstacle_segments(placed)]) if placed else walls
    cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
    sx, sy = box[2] - box[0], box[3] - box[1]
    half_u = max((abs(u[0]) * sx + abs(u[1]) * sy) / 2 - 0.01, 0.0)
    half_n = (abs(nrm[0]) * sx + abs(nrm[1]) * sy) / 2
    sides = []
    for sign in (1.0, -1.0):
        d = (sign * nrm[0], sign * nrm[1])
        sides.append(min(geo.ray_distance(solid, (cx + t * u[0] + half_n * d[0],
                                                  cy + t * u[1] + half_n * d[1]), d)
                         for t in (-half_u, 0.0, half_u)))
    return max(sides)


def _inside_any(placed: list[_Placed], p: tuple[float, float]) -> bool:
    return any(geo.footprint_distance(o.kind, o.geom, p) == 0.0 for o in placed)


def _fmt_mm(v: float) -> float | int:
    """A length (m) as whole millimetres in the file."""
    return int(round(v / MM))


def scenario_dict(family: Family, seed: int, files: MapFiles) -> dict:
    """The scenario of ``family``'s run ``seed``, as the dictionary of its TOML file.

    Raises
    ------
    RandomizeError
        When the content cannot be placed within :data:`TRIES` draws per item.
    """
    base_text = family.scenario.read_text(encoding="utf-8")
    base = tomllib.loads(base_text)
    sc = parse_scenario(base_text, files.waypoints, str(family.scenario))
    world, walls = files.world, files.world.segments
    rng = rng_for(family, seed)
    out = dict(base)
    out["name"] = f"{family.name}, seed {seed} (from {sc.name})"
    out["seed"] = int(seed)

    # --- start offset: the true start is the nominal start plus the offset ----------------
    nominal = start_pose(sc, files.waypoints, world)
    dx, dy, dth = sc.start_offset
    so = family.start_offset
    if so is not None:
        for _ in range(TRIES):
            ox, oy, oth = _draw(rng, so.x), _draw(rng, so.y), _draw(rng, so.theta)
            if geo.point_clearance(walls, (nominal.x + dx + ox, nominal.y + dy + oy)) >= \
                    ROBOT_RADIUS + WALL_MARGIN:
                break
        else:
            raise RandomizeError(f"family {family.name!r}, seed {seed}: no start offset within "
                                 "the ranges leaves the robot clear of the walls")
        dx, dy, dth = dx + ox, dy + oy, dth + oth
        out["start_offset"] = [_fmt_mm(dx), _fmt_mm(dy), round(math.degrees(dth), 3)]
    true_start = Pose(nominal.x + dx, nominal.y + dy, wrap_angle(nominal.theta + dth))
    start_xy = (true_start.x, true_start.y)

    # --- odometry --------------------------------------------------------------------------
    if family.odometry is not None and family.odometry.values:
        odo = dict(base.get("odometry", {}))
        for key, r in family.odometry.values:
            odo[key] = round(_draw(rng, r), 6)
        out["odometry"] = odo

    # --- doors that close (and open again) -------------------------------------------------
    if family.doors is not None:
        d = family.doors
        centres = list(d.at) or _door_list(files)
        n = _count(rng, d.count)
        doors = list(base.get("doors", []))
        for i in sorted(rng.choice(len(centres), size=n, replace=False).tolist()):
            cx, cy = centres[i]
            t_close = round(_draw(rng, d.close_at), 1)
            doors.append({"at": [_fmt_mm(cx), _fmt_mm(cy)], "state": "closed",
                          "at_time": t_close})
            if d.reopen_after is not None:
                doors.append({"at": [_fmt_mm(cx), _fmt_mm(cy)], "state": "open",
                              "at_time": round(t_close + max(_draw(rng, d.reopen_after), 0.1),
                                               1)})
        out["doors"] = doors

    placed = [_Placed(o.kind, o.geometry) for o in sc.obstacles]
    obstacles = list(base.get("obstacles", []))
    stations = [p.xy for p in files.waypoints.points.values() if p.is_station]
    door_xy = _door_list(files)

    def clear_of_robots(kind: str, geom: tuple[float, ...]) -> bool:
        if geo.footprint_distance(kind, geom, start_xy) < ROBOT_RADIUS + START_MARGIN:
            return False
        return all(geo.footprint_distance(kind, geom, s) >= ROBOT_RADIUS + STATION_MARGIN
                   for s in stations)

    def clear_of_obstacles(kind: str, geom: tuple[float, ...]) -> bool:
        if not placed:
            return True
        segs = _obstacle_segments(placed)
        centre = ((geom[0] + geom[2]) / 2, (geom[1] + geom[3]) / 2) if kind == "box" else \
            (geom[0], geom[1])
        if _inside_any(placed, centre):
            return False
        if kind == "box":
            return geo.box_clearance(segs, geom) >= 0.1  # type: ignore[arg-type]
        return geo.point_clearance(segs, centre) >= geom[2] + 0.1

    # --- boxes beside the edges, leaving `free` beside them ----------------------------------
    if family.boxes is not None:
        b = family.boxes
        edges = _edges(files, b.where)
        for k in range(_count(rng, b.count)):
            for _ in range(TRIES):
                p, u, nrm, _e = _on_edge(rng, edges)
                sx, sy = _draw(rng, b.size), _draw(rng, b.size)
                A = geo.ray_distance(walls, p, nrm)
                B = geo.ray_distance(walls, p, (-nrm[0], -nrm[1]))
                half_n = (abs(nrm[0]) * sx + abs(nrm[1]) * sy) / 2
                lo, hi = -B + half_n + WALL_MARGIN, A - half_n - WALL_MARGIN
                if hi <= lo:
                    continue
                o = float(rng.uniform(lo, hi))
                if max(A - (o + half_n), B + (o - half_n)) < b.free:
                    continue
                c = (p[0] + o * nrm[0], p[1] + o * nrm[1])
                box = (c[0] - sx / 2, c[1] - sy / 2, c[0] + sx / 2, c[1] + sy / 2)
                if geo.box_clearance(walls, box) < WALL_MARGIN or \
                        not clear_of_robots("box", box) or not clear_of_obstacles("box", box):
                    continue
                if _free_beside(box, u, nrm, walls, placed) < b.free:
                    continue   # the boxes placed before leave less than `free` with this one
                if any(geo.box_circle_distance(box, dc) < DOOR_KEEPOUT for dc in door_xy):
                    continue
                box_mm = [_fmt_mm(v) for v in box]
                placed.append(_Placed("box", tuple(v * MM for v in box_mm)))
                obstacles.append({"name": f"box {k + 1}", "box": box_mm})
                break
            else:
                raise RandomizeError(_gave_up(family, seed, f"box {k + 1}"))

    # --- chairs near points, in sight of them ----------------------------------------------
    if family.chairs is not None:
        ch = family.chairs
        pts = files.waypoints.points
        near = [pts[n].xy for n in (ch.near or family.stations)]
        for k in range(_count(rng, ch.count)):
            for _ in range(TRIES):
                q = near[int(rng.integers(len(near)))]
                r, dist = _draw(rng, ch.radius), _draw(rng, ch.distance)
                ang = float(rng.uniform(0.0, 2 * math.pi))
                c = (q[0] + dist * math.cos(ang), q[1] + dist * math.sin(ang))
                geom = (_fmt_mm(c[0]) * MM, _fmt_mm(c[1]) * MM, _fmt_mm(r) * MM)
                if not world.contains(*c) or \
                        geo.point_clearance(walls, c) < geom[2] + WALL_MARGIN or \
                        geo.segment_clearance(walls, q, c) == 0.0 or \
                        not clear_of_robots("circle", geom) or \
                        not clear_of_obstacles("circle", geom):
                    continue
                placed.append(_Placed("circle", geom))
                obstacles.append({"name": f"chair {k + 1}",
                                  "circle": [_fmt_mm(v) for v in geom]})
                break
            else:
                raise RandomizeError(_gave_up(family, seed, f"chair {k + 1}"))
    if obstacles:
        out["obstacles"] = obstacles

    # --- people walking laps across or along the edges -------------------------------------
    if family.people is not None:
        pp = family.people
        edges = _edges(files, pp.where)
        people = list(base.get("people", []))
        solid = np.vstack([walls, _obstacle_segments(placed)])
        for k in range(_count(rng, pp.count)):
            for _ in range(TRIES):
                kind = pp.paths[int(rng.integers(len(pp.paths)))]
                r = _fmt_mm(_draw(rng, pp.radius)) * MM
                p, u, nrm, (a, b) = _on_edge(rng, edges, 0.1, 0.9)
                A = geo.ray_distance(walls, p, nrm)
                B = geo.ray_distance(walls, p, (-nrm[0], -nrm[1]))
                keep = r + 0.1
                if A + B < 2 * keep + 0.3:
                    continue
                if kind == "across":
                    c1 = (p[0] + nrm[0] * (A - keep), p[1] + nrm[1] * (A - keep))
                    c2 = (p[0] - nrm[0] * (B - keep), p[1] - nrm[1] * (B - keep))
                    s = float(rng.uniform(1.5, 3.0)) * (1 if rng.random() < 0.5 else -1)
                    path = [c1, c2, (c2[0] + s * u[0], c2[1] + s * u[1]),
                            (c1[0] + s * u[0], c1[1] + s * u[1])]
                else:
                    o = float(rng.uniform(-B + keep, A - keep))
                    path = [(a[0] + o * nrm[0], a[1] + o * nrm[1]),
                            (b[0] + o * nrm[0], b[1] + o * nrm[1])]
                path = [(_fmt_mm(x) * MM, _fmt_mm(y) * MM) for x, y in path]
                ring = path + [path[0]]
                if any(not world.contains(*q) for q in path) or any(
                        geo.segment_clearance(solid, ring[i], ring[i + 1]) < r + WALL_MARGIN
                        for i in range(len(ring) - 1)):
                    continue
                if geo.path_distance(ring, start_xy) < r + ROBOT_RADIUS + START_MARGIN:
                    continue
                person = {"path": [[_fmt_mm(x), _fmt_mm(y)] for x, y in path],
                          "speed": round(_draw(rng, pp.speed), 2), "loop": True,
                          "start_time": round(_draw(rng, pp.start_time), 1),
                          "radius": _fmt_mm(r)}
                # all or none: no draw, so that a family's other content stays as it was
                if pp.yields < 1.0 and (pp.yields <= 0.0 or rng.random() >= pp.yields):
                    person["yields"] = False
                people.append(person)
                break
            else:
                raise RandomizeError(_gave_up(family, seed, f"person {k + 1}"))
        out["people"] = people
    return out


def _door_list(files: MapFiles) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for e in files.waypoints.edges:
        if e.door is not None and (e.door.x, e.door.y) not in out:
            out.append((e.door.x, e.door.y))
    return out


def _gave_up(family: Family, seed: int, what: str) -> str:
    return (f"family {family.name!r}, seed {seed}: cannot place {what} within {TRIES} draws; "
            "ask for less, or give it more room (`where`, `near`, sizes)")


def scenario_text(family: Family, seed: int, files: MapFiles, header: str = "") -> str:
    """The scenario file of ``family``'s run ``seed`` (TOML text, see :func:`scenario_dict`)."""
    return to_toml(scenario_dict(family, seed, files), header)
