"""What the simulated floor holds: walls, doors, obstacles and people, as pymunk shapes and
as geometry for the sensors.

- Walls: every world segment is a thin static pymunk segment (table tops too: solid, even
  though the sensors do not see them).
- Doors: named by their DOOR centre in ``interpoints.txt``. :func:`core.doors.find_door_gap`
  finds the gap in the world's walls around the centre; a closed door is a static box filling it,
  seen by laser and sonar; an open door is no shape at all. A door never closes onto the
  robot, nor just in front of it: as a person closing a door stops for a robot in the doorway
  or about to enter it, the closing waits while the robot's body is within ``DOOR_CLEARANCE``
  of the gap's box and happens as soon as it is that clear (behind the robot once it has
  driven through, or before it once it has stopped or turned away).
- Obstacles: boxes and circles, static, each with its own sensor visibility.
- People: kinematic circles walking a polyline at their speed. A person who gives way (the
  default) waits while the next step would bring it within ``PERSONAL_DISTANCE`` of the robot;
  one who does not (``yields = false``) walks on until it presses ``PRESS_DEPTH`` into the
  robot's contact circle (a contact, the bumpers feel it) and stands there, touching it (it
  does not push the robot on). Either turns back after ``PATIENCE_S`` of standing.

All metres, radians, seconds.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np
import pymunk

from core.interpoints import Orientation, Waypoints
from core.robot import ROBOT_RADIUS
from core.world import World
from sim.raycast import box_segments
from sim.robot import (
    COLLISION_OBSTACLE,
    COLLISION_PERSON,
    COLLISION_WALL,
    set_position,
    set_velocity,
)
from sim.scenario import SONAR_ROWS, ObstacleSpec, PersonSpec

WALL_RADIUS = 0.005
"""Half thickness of the pymunk wall segments (m)."""
PERSONAL_DISTANCE = 0.3
"""Gap (m) a walking person keeps between itself and the robot."""
PATIENCE_S = 3.0
"""How long (s) a person waits for the robot before turning back along its path."""
DOOR_CLEARANCE = 0.2
"""A closing door waits while the robot's body is within this (m) of the door's gap box: the
robot, stopping at most ~0.15 m from its approach speeds, never runs into a door that shut in
front of it, and a door never shuts onto a robot in the doorway."""
PRESS_DEPTH = 0.02
"""How far (m) a person who does not give way walks into the robot's contact circle."""


def door_orientations(waypoints: Waypoints) -> dict[tuple[float, float], Orientation]:
    """DOOR centre (m) -> orientation of its wall, for every DOOR edge of the waypoints."""
    return {(e.door.x, e.door.y): e.door.orientation for e in waypoints.edges if e.door}


@dataclass
class DoorState:
    """A door: its centre (m), gap box (m), state and pymunk shape when closed."""

    centre: tuple[float, float]
    box: tuple[float, float, float, float]
    open: bool = True
    shape: pymunk.Poly | None = None


@dataclass
class Obstacle:
    """A placed obstacle: ``id``, its spec (geometry in m) and its pymunk shape."""

    id: int
    spec: ObstacleSpec
    shape: pymunk.Shape

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def geometry(self) -> tuple[float, ...]:
        return self.spec.geometry


class Person:
    """A kinematic circle walking a polyline (see :class:`sim.scenario.PersonSpec`)."""

    def __init__(self, spec: PersonSpec, space: pymunk.Space):
        self.spec = spec
        pts = np.array(spec.path, dtype=float)
        if spec.loop:
            pts = np.vstack([pts, pts[:1]])
        self._pts = pts
        seg = np.hypot(*np.diff(pts, axis=0).T)
        self._cum = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self._cum[-1])
        self._cum_list = [float(v) for v in self._cum]  # plain floats: point_at runs per step
        self._pts_list = [(float(a), float(b)) for a, b in pts]
        self.s = 0.0  # distance walked (m)
        self._direction = 1.0  # +1 along the path, -1 back along it
        self._waited = 0.0  # seconds waited for the robot
        self._pos = self.point_at(0.0)
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.body.position = tuple(pts[0])
        self.shape = pymunk.Circle(self.body, spec.radius)
        self.shape.friction = 0.5
        self.shape.collision_type = COLLISION_PERSON
        space.add(self.body, self.shape)

    def point_at(self, s: float) -> tuple[float, float]:
        """Where the person is after walking ``s`` metres."""
        if self.length <= 0.0:
            return float(self._pts[0, 0]), float(self._pts[0, 1])
        s = s % self.length if self.spec.loop else min(max(s, 0.0), self.length)
        cum = self._cum_list
        i = bisect.bisect_right(cum, s) - 1  # numpy's searchsorted(side="right") - 1
        i = min(max(i, 0), len(cum) - 2)
        seg = cum[i + 1] - cum[i]
        f = 0.0 if seg <= 0 else (s - cum[i]) / seg
        p, q = self._pts_list[i], self._pts_list[i + 1]
        return p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])

    @property
    def position(self) -> tuple[float, float]:
        """Where the person is now (m)."""
        return self._pos

    def plan(self, time: float, dt: float, robot_xy: tuple[float, float]) -> None:
        """Set the body's velocity for the step ``[time, time + dt]``.

        The person stands before ``start_time`` and at the end of a non-loop path. One who
        gives way keeps a personal distance from the robot: it waits while walking on would
        bring it closer than that. One who does not walks on as far as it can without
        pressing deeper than ``PRESS_DEPTH`` into the robot (the step, or a half or a quarter
        of it); once touching, it takes no step closer. After ``PATIENCE_S`` of waiting either
        turns back along its path, as people do when a robot stands in their way.
        """
        here = self.position
        set_position(self.body, here)
        s_next = self.s
        if time + 1e-9 >= self.spec.start_time:
            s_next = self.s + self._direction * self.spec.speed * dt
            if not self.spec.loop:
                s_next = min(max(s_next, 0.0), self.length)
        nxt = self.point_at(s_next)
        rx, ry = robot_xy
        d_here = math.hypot(here[0] - rx, here[1] - ry)
        yields = self.spec.yields
        touch = self.spec.radius + ROBOT_RADIUS
        # one who does not give way walks into the robot, then stands: it does not push it on
        keep = touch + PERSONAL_DISTANCE if yields else \
            (math.inf if d_here <= touch + PRESS_DEPTH else touch - PRESS_DEPTH)
        blocked = False
        for k in range(1 if yields else 3):  # the step, then (walking on) a half, a quarter
            d_next = math.hypot(nxt[0] - rx, nxt[1] - ry)
            blocked = d_next < keep and d_next < d_here
            if not blocked:
                break
            if k < (0 if yields else 2):
                s_next = 0.5 * (self.s + s_next)
                nxt = self.point_at(s_next)
        if blocked:
            s_next, nxt = self.s, here  # would walk into the robot: wait
            self._waited += dt
            if self._waited >= PATIENCE_S - 1e-9:
                self._direction = -self._direction
                self._waited = 0.0
        else:
            self._waited = 0.0
        set_velocity(self.body, ((nxt[0] - here[0]) / dt, (nxt[1] - here[1]) / dt))
        self._s_next = s_next
        self._next_pos = nxt

    def commit(self) -> None:
        """After the physics step: the person is where it planned to be."""
        self.s = self._s_next
        self._pos = self._next_pos
        set_velocity(self.body, (0.0, 0.0))
        set_position(self.body, self._pos)


def add_walls(space: pymunk.Space, world: World) -> None:
    """Add every world segment to ``space`` as a static pymunk segment (all solid)."""
    shapes = []
    for x1, y1, x2, y2 in world.segments:
        seg = pymunk.Segment(space.static_body, (float(x1), float(y1)), (float(x2), float(y2)),
                             WALL_RADIUS)
        seg.friction = 0.5
        seg.collision_type = COLLISION_WALL
        shapes.append(seg)
    space.add(*shapes)


def box_shape(space: pymunk.Space, box: tuple[float, float, float, float],
              collision_type: int) -> pymunk.Poly:
    """A static axis-aligned box (m) added to ``space``."""
    x1, y1, x2, y2 = box
    shape = pymunk.Poly(space.static_body, [(x1, y1), (x2, y1), (x2, y2), (x1, y2)])
    shape.friction = 0.5
    shape.collision_type = collision_type
    space.add(shape)
    return shape


def obstacle_shape(space: pymunk.Space, spec: ObstacleSpec) -> pymunk.Shape:
    """The static pymunk shape of an obstacle, added to ``space``."""
    if spec.kind == "box":
        return box_shape(space, spec.geometry, COLLISION_OBSTACLE)  # type: ignore[arg-type]
    x, y, r = spec.geometry
    shape = pymunk.Circle(space.static_body, r, (x, y))
    shape.friction = 0.5
    shape.collision_type = COLLISION_OBSTACLE
    space.add(shape)
    return shape


@dataclass(frozen=True)
class SensorGeometry:
    """Moving or changeable geometry for the sensors, split by who sees it (m).

    ``segments[k]`` / ``circles[k]`` for ``k`` in ``"laser"``, ``"low"``, ``"high"`` (the
    two sonar rows). ``rows_same`` tells whether the two sonar rows see the same geometry
    (``None``: not known, the sonar compares them).
    """

    segments: dict[str, np.ndarray]
    circles: dict[str, np.ndarray]
    rows_same: bool | None = None


def sensor_geometry(doors: list[DoorState], obstacles: list[Obstacle]) -> SensorGeometry:
    """Collect the closed doors and the obstacles each sensor sees (people move: the
    simulator adds them each cycle)."""
    segs: dict[str, list[np.ndarray]] = {k: [] for k in ("laser", *SONAR_ROWS)}
    circ: dict[str, list[tuple[float, float, float]]] = {k: [] for k in ("laser", *SONAR_ROWS)}
    for d in doors:
        if not d.open:
            for k in segs:
                segs[k].append(box_segments(*d.box))
    for o in obstacles:
        who = (["laser"] if o.spec.laser else []) + (
            [r for r in SONAR_ROWS if r in o.spec.sonar_rows] if o.spec.sonar else [])
        for k in who:
            if o.kind == "box":
                segs[k].append(box_segments(*o.geometry))
            else:
                circ[k].append(o.geometry)  # type: ignore[arg-type]
    segments = {k: (np.vstack(v) if v else np.zeros((0, 4))) for k, v in segs.items()}
    circles = {k: (np.array(v, dtype=float).reshape(-1, 3)) for k, v in circ.items()}
    same = (np.array_equal(segments["low"], segments["high"])
            and np.array_equal(circles["low"], circles["high"]))
    return SensorGeometry(segments, circles, bool(same))
