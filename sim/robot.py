"""The PeopleBot as a pymunk body: differential drive, limits, contacts and bumpers.

The footprint (about 0.47 x 0.38 m) is modelled for contacts as a circle of radius
``ROBOT_RADIUS`` = 0.27 m around the robot centre, which encloses the real base; the navigator
is told nothing about it. The dynamic robot body is driven through a kinematic *control
body* joined by a ``PivotJoint`` (``max_bias`` 0, limited force) and a ``GearJoint``, so a
velocity command moves the robot while walls, doors, obstacles and people really stop it.

Commands are limited to ``MAX_V`` / ``MAX_W`` and ramped at ``ACC_V`` / ``ACC_W`` (cruise is
0.4 m/s; the limit is 0.8 m/s). A contact is reported on the bumper on its side:
indices 0..4 front (left to right), 5..9 rear (right to left), see ``bumper_index``.
"""

from __future__ import annotations

import math

import pymunk

from core.frames import BUMPER_COUNT, CYCLE_S
from core.geometry import Pose, wrap_angle
from core.robot import ROBOT_RADIUS  # the contact radius (m), defined once in core

ROBOT_MASS = 30.0
MAX_V = 0.8
MAX_W = math.radians(100.0)
ACC_V = 0.5
ACC_W = math.radians(100.0)
SUBSTEPS = 4

COLLISION_ROBOT = 1
COLLISION_WALL = 2
COLLISION_DOOR = 3
COLLISION_OBSTACLE = 4
COLLISION_PERSON = 5


def bumper_index(phi: float) -> int:
    """The bumper (0..9) hit by a contact at bearing ``phi`` (rad) from the robot heading.

    >>> bumper_index(0.0), bumper_index(math.radians(80)), bumper_index(math.pi)
    (2, 0, 7)
    """
    deg = math.degrees(wrap_angle(phi))
    if -90.0 <= deg <= 90.0:
        return min(max(int((90.0 - deg) // 36.0), 0), 4)
    psi = deg % 360.0  # 90..270 for the rear half
    return 5 + min(max(int((270.0 - psi) // 36.0), 0), 4)


def _ramp(current: float, target: float, step: float) -> float:
    return current + min(max(target - current, -step), step)


class Robot:
    """The robot's bodies in ``space``, at true pose ``start``."""

    def __init__(self, space: pymunk.Space, start: Pose):
        self.space = space
        moment = pymunk.moment_for_circle(ROBOT_MASS, 0.0, ROBOT_RADIUS)
        self.body = pymunk.Body(ROBOT_MASS, moment)
        self.body.position = (start.x, start.y)
        self.body.angle = start.theta
        self.shape = pymunk.Circle(self.body, ROBOT_RADIUS)
        self.shape.friction = 0.3
        self.shape.elasticity = 0.0
        self.shape.collision_type = COLLISION_ROBOT
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = self.body.position
        self.control.angle = start.theta
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0.0
        pivot.max_force = 2000.0
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.error_bias = 0.0
        gear.max_bias = 0.0
        gear.max_force = 2000.0
        space.add(self.body, self.shape, self.control, pivot, gear)
        self.v = 0.0  # commanded (ramped) velocities
        self.w = 0.0
        self.bumpers = [False] * BUMPER_COUNT
        self.contacts = 0
        space.on_collision(COLLISION_ROBOT, None, begin=self._begin, pre_solve=self._touch)

    @property
    def pose(self) -> Pose:
        x, y = self.body.position
        return Pose(float(x), float(y), wrap_angle(float(self.body.angle)))

    def _begin(self, arb: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        self.contacts += 1

    def _touch(self, arb: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        pts = arb.contact_point_set.points
        if not pts:
            return
        bx, by = self.body.position
        cx = sum(0.5 * (p.point_a.x + p.point_b.x) for p in pts) / len(pts)
        cy = sum(0.5 * (p.point_a.y + p.point_b.y) for p in pts) / len(pts)
        phi = math.atan2(cy - by, cx - bx) - self.body.angle
        self.bumpers[bumper_index(phi)] = True

    def command(self, v: float, w: float) -> None:
        """Take the command ``v`` (m/s), ``w`` (rad/s) for the coming cycle: limited, ramped."""
        v = min(max(v, -MAX_V), MAX_V) if math.isfinite(v) else 0.0
        w = min(max(w, -MAX_W), MAX_W) if math.isfinite(w) else 0.0
        if any(self.bumpers):
            # pressed against something the wheels stall: the ramp starts from the real speed
            # (a stall slows the wheels; being shoved does not drive them the other way)
            a = self.body.angle
            vx, vy = self.body.velocity
            real = vx * math.cos(a) + vy * math.sin(a)
            self.v = min(max(real, min(self.v, 0.0)), max(self.v, 0.0))
        self.v = _ramp(self.v, v, ACC_V * CYCLE_S)
        self.w = _ramp(self.w, w, ACC_W * CYCLE_S)
        self.bumpers = [False] * BUMPER_COUNT

    def drive(self) -> None:
        """Steer the control body along the current heading; call before every substep."""
        a = self.body.angle
        self.control.velocity = (self.v * math.cos(a), self.v * math.sin(a))
        self.control.angular_velocity = self.w
