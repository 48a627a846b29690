"""The robot's substeps through chipmunk directly: the same physics as through pymunk."""

from __future__ import annotations

import math

import pymunk
from simhelpers import box_world

from core.geometry import Pose
from sim.contents import add_walls
from sim.robot import SUBSTEPS, Robot


def _space_and_robot() -> tuple[pymunk.Space, Robot]:
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.collision_slop = 0.0005
    space.iterations = 15
    add_walls(space, box_world(4000, 3000, start=(2000, 1500, 0)))
    return space, Robot(space, Pose(2.0, 1.5, 0.3))


def _state(robot: Robot) -> tuple:
    b = robot.body
    return (tuple(b.position), b.angle, tuple(b.velocity), b.angular_velocity,
            tuple(robot.bumpers), robot.contacts)


def test_advance_is_drive_then_space_step_bit_for_bit_through_contacts():
    fast_space, fast = _space_and_robot()
    slow_space, slow = _space_and_robot()
    dt = 0.1 / SUBSTEPS
    for k in range(400):  # drives into the walls again and again, turning
        v, w = 0.7, (0.8 if (k // 30) % 2 else -0.6)
        fast.command(v, w)
        slow.command(v, w)
        fast.advance(dt, SUBSTEPS)
        for _ in range(SUBSTEPS):
            slow.drive()
            slow_space.step(dt)
        assert _state(fast) == _state(slow), f"cycle {k}"
    assert fast.contacts > 3  # the drive really touched the walls


def test_advance_after_a_shape_was_removed_is_still_the_same():
    fast_space, fast = _space_and_robot()
    slow_space, slow = _space_and_robot()
    dt = 0.1 / SUBSTEPS
    for space in (fast_space, slow_space):  # a post standing in the way, then taken away
        post = pymunk.Circle(space.static_body, 0.2, (2.6, 1.7))
        space.add(post)
        space.step(dt)
        space.remove(post)
    for _ in range(30):
        fast.command(0.4, 0.0)
        slow.command(0.4, 0.0)
        fast.advance(dt, SUBSTEPS)
        for _ in range(SUBSTEPS):
            slow.drive()
            slow_space.step(dt)
    assert _state(fast) == _state(slow)
    assert math.isfinite(fast.body.position.x)
