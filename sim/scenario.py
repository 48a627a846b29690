"""Scenario files (TOML, DESIGN 4.4): what the simulated floor holds besides the map.

Millimetres, degrees and seconds in the file (speeds in m/s); metres, radians and seconds in
the model. Every key is checked: an unknown key, a wrong type or a door centre that matches
no DOOR edge of the waypoints raises :class:`ScenarioError` naming the file, the key and
what was expected.

Format (all tables and keys optional)::

    name = "east door of Prozesslabor 2 closed"
    seed = 7
    start = 1                         # a point number of interpoints.txt, or [x, y, theta_deg]
    start_offset = [30, -20, 2.0]     # true start = nominal start + this (mm, mm, deg);
                                      # the odometry starts at the nominal start
    [odometry]
    scale_error = 0.01                # systematic distance scale error (fraction)
    heading_drift_deg_per_m = 0.5     # systematic heading drift (deg per m driven)
    noise = 0.0075                    # random error per step (fraction of the step's motion)
    [sensors]
    laser_period = 0.2                # s, a multiple of the 0.1 s cycle
    laser_range_sigma = 5.0           # mm
    laser_angle_sigma = 0.04          # deg
    sonar_range_sigma = 20.0          # mm, plus 1 % of the range
    [[doors]]                         # named by its DOOR centre in interpoints.txt
    at = [12600, 8350]
    state = "closed"                  # "open" | "closed"
    at_time = 0.0                     # s
    [[obstacles]]
    box = [9000, 9200, 9600, 10000]   # x1 y1 x2 y2, or circle = [x, y, r]
    visible_to = ["laser", "sonar"]   # default both; [] = invisible, like a table top
    sonar_rows = ["low", "high"]      # which sonar rows see it (default both)
    name = "trolley"
    [[people]]
    path = [[5000, 9600], [15000, 9600]]
    speed = 0.8                       # m/s
    loop = true                       # walk back to the first point and around again
    start_time = 5.0                  # s; stands at the first point until then
    radius = 250                      # mm
    yields = true                     # gives way to the robot (default); false: walks on
                                      # into it (see sim.contents.Person)
    [faults]
    laser_off_at = 30.0               # s
    sonar_off_at = 45.0

Examples
--------
>>> from core.interpoints import Waypoints
>>> s = parse_scenario('name = "x"\\n[[obstacles]]\\ncircle = [1000, 2000, 300]', Waypoints())
>>> s.obstacles[0].geometry
(1.0, 2.0, 0.3)
"""

from __future__ import annotations

import math
import os
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from core.geometry import Pose
from core.interpoints import Waypoints
from core.world import World

MM = 0.001
MAX_MM = 1e7
"""The largest coordinate magnitude in a scenario (mm; 10 km): beyond it, it is not a floor."""
MAX_OFFSET_MM = 5000.0
"""The largest start offset (mm, and degrees for the heading)."""
MAX_DEG = 720.0
MAX_TIME_S = 1e7
"""The latest time of a scenario event (s, about four months of simulated time)."""
MAX_SEED = 2**63 - 1
MAX_SCENARIO_BYTES = 1_000_000
_TIME = f"a time >= 0 s (at most {MAX_TIME_S:g} s)"
SENSORS = ("laser", "sonar")
SONAR_ROWS = ("low", "high")


DOOR_MATCH = 1.5e-3
"""How close (m, in x and in y) a scenario's door centre must be to a DOOR centre."""


def same_door(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether two door centres (m) name the same door (within ``DOOR_MATCH``)."""
    return abs(a[0] - b[0]) < DOOR_MATCH and abs(a[1] - b[1]) < DOOR_MATCH


class ScenarioError(ValueError):
    """A scenario file is not valid; the message names file, key and what was expected."""


@dataclass(frozen=True, slots=True)
class OdometryParams:
    """Odometry error model (see :mod:`sim.odometry`).

    ``scale_error`` is a fraction of the distance, ``heading_drift`` rad per metre driven,
    ``noise`` the standard deviation of the random error per step as a fraction of the
    step's motion.
    """

    scale_error: float = 0.01
    heading_drift: float = math.radians(0.5)
    noise: float = 0.0075


@dataclass(frozen=True, slots=True)
class SensorParams:
    """Sensor model parameters (SI): laser period (s), noise standard deviations (m, rad)."""

    laser_period: float = 0.2
    laser_range_sigma: float = 0.005
    laser_angle_sigma: float = math.radians(0.04)
    sonar_range_sigma: float = 0.02


@dataclass(frozen=True, slots=True)
class DoorEvent:
    """Door ``at`` (its DOOR centre, m) takes state ``open`` at simulated time ``at_time`` (s)."""

    at: tuple[float, float]
    open: bool
    at_time: float = 0.0


@dataclass(frozen=True, slots=True)
class ObstacleSpec:
    """A box ``(x1, y1, x2, y2)`` or circle ``(x, y, r)`` (m) and who sees it.

    ``laser``/``sonar`` say whether each sensor sees it; ``sonar_rows`` which sonar rows
    (``"low"``, ``"high"``) do when the sonar sees it. Obstacles are always solid.
    """

    kind: str
    geometry: tuple[float, ...]
    laser: bool = True
    sonar: bool = True
    sonar_rows: frozenset[str] = frozenset(SONAR_ROWS)
    name: str = ""


@dataclass(frozen=True, slots=True)
class PersonSpec:
    """A person walking ``path`` (m) at ``speed`` (m/s) from ``start_time`` (s).

    ``yields``: the person gives way to the robot (keeps a personal distance, waits, turns
    back); ``False``: it walks on until it presses against the robot (see
    :meth:`sim.contents.Person.plan`).
    """

    path: tuple[tuple[float, float], ...]
    speed: float
    loop: bool = False
    start_time: float = 0.0
    radius: float = 0.25
    yields: bool = True


@dataclass(frozen=True, slots=True)
class Faults:
    """Times (s) at which a sensor stops answering, or ``None``."""

    laser_off_at: float | None = None
    sonar_off_at: float | None = None


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario (SI units). ``start`` is a point number or a :class:`Pose`."""

    name: str = "nominal"
    seed: int = 0
    start: int | Pose = 1
    start_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    odometry: OdometryParams = field(default_factory=OdometryParams)
    sensors: SensorParams = field(default_factory=SensorParams)
    doors: tuple[DoorEvent, ...] = ()
    obstacles: tuple[ObstacleSpec, ...] = ()
    people: tuple[PersonSpec, ...] = ()
    faults: Faults = field(default_factory=Faults)
    source: str = ""

    @classmethod
    def default(cls) -> Scenario:
        """The nominal scenario: nothing but the map, all doors open, default error models."""
        return cls()


# --------------------------------------------------------------------------- checking helpers

class _Ctx:
    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, expected: str, got: Any = None) -> ScenarioError:
        tail = "" if got is None else f", got {_show(got)}"
        where = f"`{key}`: " if key else ""
        return ScenarioError(f"{self.source}: {where}expected {expected}{tail}")

    def table(self, value: Any, key: str, allowed: tuple[str, ...]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(key, "a table", value)
        for k in value:
            if k not in allowed:
                raise ScenarioError(
                    f"{self.source}: unknown key `{_join(key, k)}`; expected one of "
                    + ", ".join(f"`{a}`" for a in allowed))
        return value

    def number(self, value: Any, key: str, what: str = "a number", lo: float | None = None,
               hi: float | None = None, lo_open: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
                value):
            raise self.fail(key, what, value)
        v = float(value)
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise self.fail(key, what, value)
        if hi is not None and v > hi:
            raise self.fail(key, what, value)
        return v

    def numbers(self, value: Any, key: str, n: int, what: str,
                limit: float | None = None) -> list[float]:
        """``n`` finite numbers, each within ``-limit .. limit`` when given."""
        if not isinstance(value, list) or len(value) != n:
            raise self.fail(key, what, value)
        if limit is not None:
            what = f"{what} (each -{limit:g} .. {limit:g})"
            return [self.number(v, f"{key}[{i}]", what, -limit, limit)
                    for i, v in enumerate(value)]
        return [self.number(v, f"{key}[{i}]", what) for i, v in enumerate(value)]

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(key, "true or false", value)
        return value

    def string(self, value: Any, key: str, what: str = "a string") -> str:
        if not isinstance(value, str):
            raise self.fail(key, what, value)
        return value

    def list_of(self, value: Any, key: str, what: str) -> list:
        if not isinstance(value, list):
            raise self.fail(key, what, value)
        return value


def _show(v: Any, limit: int = 60) -> str:
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int) and v.bit_length() > 64:
        return f"an integer of about {int(v.bit_length() * 0.30103) + 1} digits"
    text = repr(v)
    return text if len(text) <= limit else f"{text[:limit - 4]}... ({len(text)} characters)"


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


_TOP = ("name", "seed", "start", "start_offset", "odometry", "sensors", "doors", "obstacles",
        "people", "faults")
_ODOM = ("scale_error", "heading_drift_deg_per_m", "noise")
_SENS = ("laser_period", "laser_range_sigma", "laser_angle_sigma", "sonar_range_sigma")
_DOOR = ("at", "state", "at_time")
_OBST = ("box", "circle", "visible_to", "sonar_rows", "name")
_PERSON = ("path", "speed", "loop", "start_time", "radius", "yields")
_FAULTS = ("laser_off_at", "sonar_off_at")


def _deepest(text: str, limit: int = 50) -> tuple[int, str]:
    """Line number and key (the text before ``=`` on that line) where brackets first nest
    ``limit`` deep: where TOML too deep for the parser begins (strings not excluded)."""
    depth = 0
    for n, line in enumerate(text.splitlines(), start=1):
        for ch in line:
            depth += ch in "[{"
            depth -= ch in "]}"
            if depth >= limit:
                key = line.split("=", 1)[0].strip() if "=" in line else "?"
                return n, key[:40]
    return 1, "?"


def _door_centres(waypoints: Waypoints) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for e in waypoints.edges:
        if e.door is not None and (e.door.x, e.door.y) not in out:
            out.append((e.door.x, e.door.y))
    return out


def parse_scenario(text: str, waypoints: Waypoints, source: str = "<scenario>",
                   world: World | None = None) -> Scenario:
    """Parse scenario TOML ``text`` against ``waypoints`` (for door centres and start points)
    and, when given, ``world`` (see :func:`check_against_world`).

    Raises
    ------
    ScenarioError
        With ``source``, the offending key and what was expected.
    """
    ctx = _Ctx(source)
    if text.startswith("\ufeff"):  # a byte order mark (Windows editors): not part of TOML
        text = text[1:]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{source}: not valid TOML: {e}") from None
    except RecursionError:
        line, key = _deepest(text)
        raise ScenarioError(f"{source}: line {line}: `{key}`: expected a value, got arrays or "
                            "tables nested too deeply (a scenario nests a few levels)"
                            ) from None
    except ValueError as e:  # an integer of more than 4,300 digits
        raise ScenarioError(f"{source}: not a scenario: {e}") from None
    ctx.table(data, "", _TOP)

    name = ctx.string(data.get("name", Path(source).stem if source else "scenario"), "name")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise ctx.fail("seed", "a non-negative integer (0 .. 2**63-1)", seed)

    start: int | Pose = 1
    if "start" in data:
        st = data["start"]
        if isinstance(st, int) and not isinstance(st, bool):
            if st not in waypoints.points and not (st == 1 and world is not None
                                                   and world.start is not None):
                known = ", ".join(str(n) for n in sorted(waypoints.points)[:12])
                raise ctx.fail("start", f"a point number of the waypoints ({known})", st)
            start = st
        elif isinstance(st, list):
            x, y, th = ctx.numbers(st, "start", 3, "[x_mm, y_mm, theta_deg]", MAX_MM)
            if abs(th) > MAX_DEG:
                raise ctx.fail("start[2]", "a heading in degrees, -720 .. 720", th)
            start = Pose(x * MM, y * MM, math.radians(th))
        else:
            raise ctx.fail("start", "a point number or [x_mm, y_mm, theta_deg]", st)
    offset = (0.0, 0.0, 0.0)
    if "start_offset" in data:
        dx, dy, dth = ctx.numbers(data["start_offset"], "start_offset", 3,
                                  "[dx_mm, dy_mm, dtheta_deg], each -5000 .. 5000",
                                  MAX_OFFSET_MM)
        offset = (dx * MM, dy * MM, math.radians(dth))

    odo = OdometryParams()
    if "odometry" in data:
        t = ctx.table(data["odometry"], "odometry", _ODOM)
        odo = OdometryParams(
            scale_error=ctx.number(t.get("scale_error", odo.scale_error), "odometry.scale_error",
                                   "a fraction between -0.5 and 0.5", -0.5, 0.5),
            heading_drift=math.radians(ctx.number(
                t.get("heading_drift_deg_per_m", math.degrees(odo.heading_drift)),
                "odometry.heading_drift_deg_per_m", "degrees per metre between -45 and 45",
                -45.0, 45.0)),
            noise=ctx.number(t.get("noise", odo.noise), "odometry.noise",
                             "a fraction between 0 and 0.5", 0.0, 0.5),
        )

    sens = SensorParams()
    if "sensors" in data:
        t = ctx.table(data["sensors"], "sensors", _SENS)
        period = ctx.number(t.get("laser_period", sens.laser_period), "sensors.laser_period",
                            "a period in seconds, a multiple of 0.1 s, 0.1 .. 60", 0.1, 60.0)
        if abs(period / 0.1 - round(period / 0.1)) > 1e-6:
            raise ctx.fail("sensors.laser_period", "a multiple of the 0.1 s cycle", period)
        sens = SensorParams(
            laser_period=round(period / 0.1) * 0.1,
            laser_range_sigma=ctx.number(t.get("laser_range_sigma", 5.0),
                                         "sensors.laser_range_sigma", "mm, 0 .. 10000", 0.0,
                                         1e4) * MM,
            laser_angle_sigma=math.radians(ctx.number(
                t.get("laser_angle_sigma", 0.04), "sensors.laser_angle_sigma",
                "degrees, 0 .. 90", 0.0, 90.0)),
            sonar_range_sigma=ctx.number(t.get("sonar_range_sigma", 20.0),
                                         "sensors.sonar_range_sigma", "mm, 0 .. 10000", 0.0,
                                         1e4) * MM,
        )

    centres = _door_centres(waypoints)
    doors: list[DoorEvent] = []
    for i, d in enumerate(ctx.list_of(data.get("doors", []), "doors", "an array of tables")):
        key = f"doors[{i}]"
        ctx.table(d, key, _DOOR)
        if "at" not in d:
            raise ctx.fail(f"{key}.at", "the door centre [x_mm, y_mm] of a DOOR edge")
        x, y = ctx.numbers(d["at"], f"{key}.at", 2, "[x_mm, y_mm]", MAX_MM)
        match = [c for c in centres if same_door(c, (x * MM, y * MM))]
        if not match:
            known = ", ".join(f"[{c[0] / MM:.0f}, {c[1] / MM:.0f}]" for c in centres) or "none"
            raise ctx.fail(f"{key}.at", f"the centre of a DOOR edge in interpoints.txt ({known})",
                           d["at"])
        state = ctx.string(d.get("state", "closed"), f"{key}.state", '"open" or "closed"')
        if state not in ("open", "closed"):
            raise ctx.fail(f"{key}.state", '"open" or "closed"', state)
        at_time = ctx.number(d.get("at_time", 0.0), f"{key}.at_time", _TIME, 0.0, MAX_TIME_S)
        doors.append(DoorEvent(match[0], state == "open", at_time))

    obstacles: list[ObstacleSpec] = []
    for i, o in enumerate(ctx.list_of(data.get("obstacles", []), "obstacles",
                                      "an array of tables")):
        key = f"obstacles[{i}]"
        ctx.table(o, key, _OBST)
        if ("box" in o) == ("circle" in o):
            raise ctx.fail(key, "exactly one of `box = [x1, y1, x2, y2]` or `circle = [x, y, r]`")
        if "box" in o:
            x1, y1, x2, y2 = ctx.numbers(o["box"], f"{key}.box", 4,
                                         "[x1_mm, y1_mm, x2_mm, y2_mm]", MAX_MM)
            if x1 == x2 or y1 == y2:
                raise ctx.fail(f"{key}.box", "a box with non-zero width and height", o["box"])
            kind, geom = "box", (min(x1, x2) * MM, min(y1, y2) * MM, max(x1, x2) * MM,
                                 max(y1, y2) * MM)
        else:
            cx, cy, r = ctx.numbers(o["circle"], f"{key}.circle", 3, "[x_mm, y_mm, r_mm]",
                                    MAX_MM)
            if r <= 0:
                raise ctx.fail(f"{key}.circle", "a positive radius", o["circle"])
            kind, geom = "circle", (cx * MM, cy * MM, r * MM)
        vis = ctx.list_of(o.get("visible_to", list(SENSORS)), f"{key}.visible_to",
                          'a list of "laser", "sonar"')
        for j, v in enumerate(vis):
            if v not in SENSORS:
                raise ctx.fail(f"{key}.visible_to[{j}]", '"laser" or "sonar"', v)
        rows = ctx.list_of(o.get("sonar_rows", list(SONAR_ROWS)), f"{key}.sonar_rows",
                           'a list of "low", "high"')
        for j, v in enumerate(rows):
            if v not in SONAR_ROWS:
                raise ctx.fail(f"{key}.sonar_rows[{j}]", '"low" or "high"', v)
        obstacles.append(ObstacleSpec(kind, geom, "laser" in vis, "sonar" in vis,
                                      frozenset(rows), ctx.string(o.get("name", ""),
                                                                  f"{key}.name")))

    people: list[PersonSpec] = []
    for i, p in enumerate(ctx.list_of(data.get("people", []), "people", "an array of tables")):
        key = f"people[{i}]"
        ctx.table(p, key, _PERSON)
        if "path" not in p:
            raise ctx.fail(f"{key}.path", "a list of at least two points [[x_mm, y_mm], ...]")
        pts = ctx.list_of(p["path"], f"{key}.path", "a list of points [[x_mm, y_mm], ...]")
        if len(pts) < 2:
            raise ctx.fail(f"{key}.path", "at least two points", p["path"])
        path = tuple(tuple(v * MM for v in ctx.numbers(q, f"{key}.path[{j}]", 2, "[x_mm, y_mm]",
                                                       MAX_MM))
                     for j, q in enumerate(pts))
        if "speed" not in p:
            raise ctx.fail(f"{key}.speed", "a walking speed in m/s")
        people.append(PersonSpec(
            path=path,  # type: ignore[arg-type]
            speed=ctx.number(p["speed"], f"{key}.speed", "a speed in m/s, 0 < speed <= 3",
                             0.0, 3.0, lo_open=True),
            loop=ctx.boolean(p.get("loop", False), f"{key}.loop"),
            start_time=ctx.number(p.get("start_time", 0.0), f"{key}.start_time",
                                  _TIME, 0.0, MAX_TIME_S),
            radius=ctx.number(p.get("radius", 250.0), f"{key}.radius",
                              "a radius in mm, 50..1000", 50.0, 1000.0) * MM,
            yields=ctx.boolean(p.get("yields", True), f"{key}.yields"),
        ))

    faults = Faults()
    if "faults" in data:
        t = ctx.table(data["faults"], "faults", _FAULTS)
        faults = Faults(
            laser_off_at=None if "laser_off_at" not in t else ctx.number(
                t["laser_off_at"], "faults.laser_off_at", _TIME, 0.0, MAX_TIME_S),
            sonar_off_at=None if "sonar_off_at" not in t else ctx.number(
                t["sonar_off_at"], "faults.sonar_off_at", _TIME, 0.0, MAX_TIME_S),
        )

    scenario = Scenario(name=name, seed=seed, start=start, start_offset=offset, odometry=odo,
                        sensors=sens, doors=tuple(doors), obstacles=tuple(obstacles),
                        people=tuple(people), faults=faults, source=source)
    if world is not None:
        check_against_world(scenario, world, waypoints)
    return scenario


def _segment_distance(segs: np.ndarray, x: float, y: float) -> np.ndarray:
    """Distance (m) from ``(x, y)`` to each segment ``[x1, y1, x2, y2]`` of ``segs``."""
    a, b = segs[:, 0:2], segs[:, 2:4]
    d = b - a
    n2 = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", np.array([x, y]) - a, d) / np.where(n2 > 0, n2, 1.0),
                0.0, 1.0)
    q = a + t[:, None] * d
    return np.hypot(q[:, 0] - x, q[:, 1] - y)


def _overlaps(ob: ObstacleSpec, x: float, y: float, r: float) -> bool:
    """Whether obstacle ``ob`` overlaps the circle ``(x, y, r)`` (m)."""
    g = ob.geometry
    if ob.kind == "box":
        qx, qy = min(max(x, g[0]), g[2]), min(max(y, g[1]), g[3])
        return math.hypot(qx - x, qy - y) < r
    return math.hypot(g[0] - x, g[1] - y) < g[2] + r


def check_against_world(scenario: Scenario, world: World, waypoints: Waypoints) -> None:
    """Raise :class:`ScenarioError` for a scenario that cannot happen on ``world``: a start
    outside the world or with the robot (its contact circle) overlapping a wall, an obstacle
    or person over the start, an obstacle or person's path outside the world.

    Examples
    --------
    >>> from core.world import parse_world
    >>> w = parse_world("width 4000\\nheight 3000\\n0 0 4000 0\\n4000 0 4000 3000"
    ...                 "\\n4000 3000 0 3000\\n0 3000 0 0\\n2000 0 2000 3000")
    >>> try:
    ...     parse_scenario("start = [2000, 1500, 0]", Waypoints(), "s.toml", world=w)
    ... except ScenarioError as exc:
    ...     print(str(exc)[:61])
    s.toml: `start`: the robot (radius 270 mm) at (2000, 1500) mm
    """
    from core.robot import ROBOT_RADIUS
    from sim.simulator import start_pose

    src = scenario.source or scenario.name
    nominal = start_pose(scenario, waypoints, world)
    dx, dy, _ = scenario.start_offset
    x, y = nominal.x + dx, nominal.y + dy
    key = "start_offset" if any(scenario.start_offset[:2]) else "start"
    where = f"({x / MM:.0f}, {y / MM:.0f}) mm"
    if not world.contains(x, y):
        raise ScenarioError(f"{src}: `{key}`: the start {where} is outside the world "
                            f"(0 .. {world.width / MM:.0f} x 0 .. {world.height / MM:.0f} mm)")
    segs = np.asarray(world.segments, dtype=float).reshape(-1, 4)
    if len(segs):
        dist = _segment_distance(segs, x, y)
        i = int(np.argmin(dist))
        if dist[i] < ROBOT_RADIUS - 1e-3:
            line = int(world.lines[i]) if len(getattr(world, "lines", ())) > i else 0
            at = f" of world line {line}" if line else ""
            raise ScenarioError(
                f"{src}: `{key}`: the robot (radius {ROBOT_RADIUS / MM:.0f} mm) at {where} "
                f"overlaps a wall{at} ({dist[i] / MM:.0f} mm from its centre): "
                f"expected a start at least {ROBOT_RADIUS / MM:.0f} mm from every wall")
    for i, ob in enumerate(scenario.obstacles):
        g = ob.geometry
        lo = (g[0], g[1]) if ob.kind == "box" else (g[0] - g[2], g[1] - g[2])
        hi = (g[2], g[3]) if ob.kind == "box" else (g[0] + g[2], g[1] + g[2])
        if lo[0] < 0 or lo[1] < 0 or hi[0] > world.width or hi[1] > world.height:
            raise ScenarioError(f"{src}: `obstacles[{i}].{ob.kind}`: expected an obstacle "
                                f"inside the world (0 .. {world.width / MM:.0f} x "
                                f"0 .. {world.height / MM:.0f} mm)")
        if _overlaps(ob, x, y, ROBOT_RADIUS):
            raise ScenarioError(f"{src}: `obstacles[{i}].{ob.kind}`: the obstacle covers the "
                                f"robot at its start {where}: expected it clear of the start")
    for i, p in enumerate(scenario.people):
        for j, (px, py) in enumerate(p.path):
            if not world.contains(px, py):
                raise ScenarioError(f"{src}: `people[{i}].path[{j}]`: expected a point "
                                    f"inside the world, got ({px / MM:.0f}, {py / MM:.0f}) mm")
        px, py = p.path[0]
        if math.hypot(px - x, py - y) < p.radius + ROBOT_RADIUS:
            raise ScenarioError(f"{src}: `people[{i}].path[0]`: the person stands on the "
                                f"robot at its start {where}: expected a first point clear "
                                "of the start")


def load_scenario(path: Path, waypoints: Waypoints) -> Scenario:
    """Read and parse a scenario file; errors name the file.

    Raises
    ------
    ScenarioError
        When the file cannot be read or is not a valid scenario.
    """
    path = Path(path)
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):  # a FIFO would block, /dev/zero fill the memory
            raise ScenarioError(f"{path}: cannot read the scenario: not a regular file")
        if st.st_size > MAX_SCENARIO_BYTES:
            raise ScenarioError(f"{path}: cannot read the scenario: {st.st_size} bytes; a "
                                f"scenario is at most {MAX_SCENARIO_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read the scenario: {e}") from None
    return parse_scenario(text, waypoints, source=str(path))
