"""Door gaps in the world and the door-closed check on laser scans."""

import math

import numpy as np
import pytest

from core.doorcheck import door_blocked_fraction
from core.doors import find_gap
from core.frames import LASER_ANGLES
from core.geometry import Pose
from core.interpoints import Door, Orientation
from core.world import parse_world

WALL = "width 6000\nheight 6000\n0 3000 2000 3000\n3000 3000 6000 3000\n"


def test_gap_of_a_horizontal_door_is_between_the_wall_ends():
    gap = find_gap(parse_world(WALL), Door(2.5, 3.0, Orientation.HORIZONTAL))
    assert (gap.a, gap.b) == pytest.approx((2.0, 3.0))
    assert gap.width == pytest.approx(1.0)


def test_door_centre_on_a_wall_has_no_gap():
    assert find_gap(parse_world(WALL), Door(1.0, 3.0, Orientation.HORIZONTAL)) is None


def test_door_centre_with_the_wrong_orientation_has_no_gap():
    assert find_gap(parse_world(WALL), Door(2.5, 3.0, Orientation.VERTICAL)) is None


def test_ias_doors_are_one_metre_gaps():
    from robias_console.paths import default_map_dir

    world = parse_world((default_map_dir() / "Ias.wld").read_text())
    for x in (16.2, 12.6, 1.8):
        gap = find_gap(world, Door(x, 8.35, Orientation.HORIZONTAL))
        assert gap.width == pytest.approx(1.0)


def cast_to_wall(pose: Pose, y_wall: float, gap: tuple[float, float] | None) -> np.ndarray:
    """Ranges from ``pose`` to the line y = y_wall, with an opening ``gap`` (x range)."""
    ang = LASER_ANGLES + pose.theta
    dy = np.sin(ang)
    with np.errstate(divide="ignore"):
        t = (y_wall - pose.y) / dy
    x = pose.x + t * np.cos(ang)
    r = np.where((t > 0), t, np.inf)
    if gap is not None:
        r = np.where((x > gap[0]) & (x < gap[1]), np.inf, r)
    return r


def test_open_door_is_seen_open():
    world = parse_world(WALL)
    gap = find_gap(world, Door(2.5, 3.0, Orientation.HORIZONTAL))
    pose = Pose(2.5, 1.8, math.pi / 2)
    ranges = cast_to_wall(pose, 3.0, (2.0, 3.0))
    assert door_blocked_fraction(ranges, pose, gap) == 0.0


def test_closed_door_is_seen_closed():
    world = parse_world(WALL)
    gap = find_gap(world, Door(2.5, 3.0, Orientation.HORIZONTAL))
    pose = Pose(2.5, 1.8, math.pi / 2)
    ranges = cast_to_wall(pose, 3.0, None)  # the door leaf fills the gap
    assert door_blocked_fraction(ranges, pose, gap) == 1.0


def test_door_behind_the_robot_is_not_in_view():
    world = parse_world(WALL)
    gap = find_gap(world, Door(2.5, 3.0, Orientation.HORIZONTAL))
    pose = Pose(2.5, 1.8, -math.pi / 2)
    ranges = np.full(LASER_ANGLES.shape, np.inf)
    assert door_blocked_fraction(ranges, pose, gap) is None
