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

try:  # chipmunk's own functions, as pymunk calls them (see ``Robot.advance``)
    from pymunk._chipmunk_cffi import lib as _cp
except ImportError:  # pragma: no cover - another pymunk layout: the public API only
    _cp = None
_PENDING = ("_bodies_to_check", "_removed_shapes", "_add_later", "_remove_later",
            "_post_step_callbacks")
"""pymunk's ``Space`` bookkeeping that ``Space.step`` handles around chipmunk's step."""
if _cp is not None:  # the direct path needs pymunk's layout as this module knows it
    _probe = pymunk.Space()
    if not (all(hasattr(_probe, a) for a in (*_PENDING, "_locked", "_space"))
            and hasattr(pymunk.Body(), "_body")):  # pragma: no cover - another pymunk
        _cp = None
    del _probe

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


def set_position(body: pymunk.Body, xy: tuple[float, float]) -> None:
    """``body.position = xy``, by chipmunk's setter directly (as pymunk calls it)."""
    if _cp is None:  # pragma: no cover - fallback
        body.position = xy
    else:
        _cp.cpBodySetPosition(body._body, xy)


def set_velocity(body: pymunk.Body, v: tuple[float, float]) -> None:
    """``body.velocity = v``, by chipmunk's setter directly (as pymunk calls it)."""
    if _cp is None:  # pragma: no cover - fallback
        body.velocity = v
    else:
        _cp.cpBodySetVelocity(body._body, v)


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

    def xyt(self) -> tuple[float, float, float]:
        """The true pose as plain floats ``(x, y, theta)``: the fields of :attr:`pose`."""
        if _cp is None:  # pragma: no cover - fallback
            p = self.pose
            return p.x, p.y, p.theta
        b = self.body._body
        v = _cp.cpBodyGetPosition(b)
        return v.x, v.y, wrap_angle(_cp.cpBodyGetAngle(b))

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

    def advance(self, dt: float, substeps: int = SUBSTEPS) -> None:
        """``substeps`` physics steps of ``dt`` (s), each after :meth:`drive`.

        The same as ``drive(); space.step(dt)`` per substep, call for call, but through
        chipmunk's functions directly (as pymunk's ``Space.step`` and the body properties call
        them), without pymunk's per-call Python layers; when the space has work pending for
        pymunk's layer (bodies or shapes added or removed since the last step, post-step
        callbacks) the substeps go through ``Space.step`` itself.
        """
        space = self.space
        if _cp is None or space.threaded:  # pragma: no cover - fallback
            for _ in range(substeps):
                self.drive()
                space.step(dt)
            return
        if (space._bodies_to_check or space._removed_shapes or space._add_later
                or space._remove_later or space._post_step_callbacks):
            for _ in range(substeps):  # pymunk's layer has work to do first
                self.drive()
                space.step(dt)
            return
        body, control, sp = self.body._body, self.control._body, space._space
        v, w = self.v, self.w
        cos, sin = math.cos, math.sin
        space._locked = True
        try:
            for _ in range(substeps):
                a = _cp.cpBodyGetAngle(body)
                _cp.cpBodySetVelocity(control, (v * cos(a), v * sin(a)))
                _cp.cpBodySetAngularVelocity(control, w)
                _cp.cpSpaceStep(sp, dt)
                if space._add_later or space._remove_later or space._post_step_callbacks:
                    space._locked = False  # a callback asked for changes: as Space.step does
                    _after_step(space)
                    space._locked = True
        finally:
            space._locked = False


def _after_step(space: pymunk.Space) -> None:
    """The end of pymunk's ``Space.step``: the additions, removals and post-step callbacks
    that callbacks asked for while the space was locked."""
    space.add(*space._add_later)
    space._add_later.clear()
    removed = set()
    while space._remove_later:
        obj, _ = space._remove_later.popitem()
        if obj not in removed:
            removed.add(obj)
            space._remove(obj)
    for key in space._post_step_callbacks:
        space._post_step_callbacks[key](space)
    space._post_step_callbacks.clear()
