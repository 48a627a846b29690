"""Localization and position correction (core.localization): corners, corridors, walls.

Scans are ray-cast here from a true pose against world segments with the simulator's noise
(5 mm range, 0.04 deg angle) from a seeded generator; the estimate handed to ``localize`` is
the true pose disturbed, and the fix must give the true pose back.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from core.features import LocalizationParams, detect_corners, detect_corridors, detect_walls
from core.geometry import Pose, wrap_angle
from core.interpoints import (
    Corner,
    Localization,
    LocalizationKind,
    Orientation,
    Point,
    parse_interpoints,
)
from core.lines import extract_lines
from core.localization import localize, localize_any
from core.world import parse_world
from tests.scanhelpers import box, cast_scan

MAPS = Path(__file__).resolve().parent.parent / "maps" / "ias"
DEG = math.pi / 180.0


def cast(pose: Pose, segments, seed: int | None = 0, **noise) -> np.ndarray:
    """Ranges seen from ``pose`` along LASER_ANGLES against ``(N, 4)`` world segments (m)."""
    rng = None if seed is None else np.random.default_rng(seed)
    return cast_scan(pose.x, pose.y, pose.theta, segments, rng, **noise)


def off(pose: Pose, dx: float, dy: float, dth_deg: float) -> Pose:
    return Pose(pose.x + dx, pose.y + dy, wrap_angle(pose.theta + dth_deg * DEG))


def dtheta(a: Pose, b: Pose) -> float:
    return abs(wrap_angle(a.theta - b.theta))


def point(kind, x=0.0, y=0.0, orientation=None, width=None, coord=None, number=32) -> Point:
    return Point(number, x, y, 0.0, Localization(kind, orientation, width, coord))


# --------------------------------------------------------------------------- scenes
ROOM = box(0.0, 0.0, 6.0, 5.0)                      # seen from inside: four concave corners
ROOM_CORNERS = (Corner(6.0, 5.0, 45 * DEG, False), Corner(0.0, 5.0, 135 * DEG, False),
                Corner(0.0, 0.0, 225 * DEG, False), Corner(6.0, 0.0, 315 * DEG, False))
HALL = box(-5.0, -5.0, 15.0, 12.0)
PILLAR = box(3.0, 1.0, 3.6, 1.6)                    # its corner (3, 1) points at the robot
PILLAR_CORNER = Corner(3.0, 1.0, 45 * DEG, True)
# a corridor 2.4 m wide along x between y = 8.4 and 10.8, with a door gap in the lower wall
CORRIDOR = [[0.0, 8.4, 7.5, 8.4], [8.5, 8.4, 20.0, 8.4], [0.0, 10.8, 20.0, 10.8]]
CORRIDOR_POINT = point(LocalizationKind.CORRIDOR, 9.0, 9.6, Orientation.HORIZONTAL, width=2.4)


def corner_point():
    return point(LocalizationKind.CORNER, 3.5, 2.8)


# --------------------------------------------------------------------------- corners
def test_detected_room_corner_is_concave_with_its_bisector_into_the_walls():
    truth = Pose(3.5, 2.8, 30 * DEG)
    corners = detect_corners(extract_lines(cast(truth, ROOM)))
    near = [c for c in corners if math.dist(truth.to_world(c.x, c.y), (6.0, 5.0)) < 0.02]
    assert len(near) == 1
    (c,) = near
    assert not c.convex
    assert abs(wrap_angle(c.bisector + truth.theta - 45 * DEG)) < 0.3 * DEG
    assert abs(c.angle - math.pi / 2) < 0.5 * DEG


def test_detected_pillar_corner_is_convex_with_its_bisector_into_the_pillar():
    truth = Pose(1.5, -0.5, 45 * DEG)
    corners = detect_corners(extract_lines(cast(truth, HALL + PILLAR)))
    near = [c for c in corners if math.dist(truth.to_world(c.x, c.y), (3.0, 1.0)) < 0.02]
    assert len(near) == 1 and near[0].convex
    assert abs(wrap_angle(near[0].bisector + truth.theta - 45 * DEG)) < 0.5 * DEG


def test_two_lines_not_at_right_angles_are_no_corner():
    # a wedge of 135 degrees: walls y = 0 (x > 0) and the diagonal from the origin
    wedge = [[6.0, 0.0, 0.0, 0.0], [0.0, 0.0, -4.0, 4.0]]
    truth = Pose(1.0, 2.0, 90 * DEG)
    assert detect_corners(extract_lines(cast(truth, wedge))) == ()


def test_room_corner_recovers_x_y_and_heading():
    truth = Pose(3.5, 2.8, 30 * DEG)
    estimate = off(truth, 0.16, -0.12, 3.0)          # 0.2 m and 3 degrees off
    fix = localize(cast(truth, ROOM, seed=11), estimate, corner_point(), ROOM_CORNERS)
    assert fix is not None and fix.method == "corner" and fix.accepted
    assert fix.fixed == ("x", "y", "theta")
    assert fix.pose.distance_to(truth) < 0.02 and dtheta(fix.pose, truth) < 0.5 * DEG
    assert fix.reference in ROOM_CORNERS and fix.estimate == estimate
    assert fix.residual < 0.01


def test_convex_pillar_corner_recovers_x_y_and_heading():
    truth = Pose(1.5, -0.5, 45 * DEG)
    estimate = off(truth, -0.12, 0.16, -3.0)
    fix = localize(cast(truth, HALL + PILLAR, seed=12), estimate, corner_point(), [PILLAR_CORNER])
    assert fix is not None and fix.method == "corner" and fix.reference == PILLAR_CORNER
    assert fix.pose.distance_to(truth) < 0.02 and dtheta(fix.pose, truth) < 0.5 * DEG


def test_correction_reports_the_change_from_the_estimate():
    truth = Pose(3.5, 2.8, 30 * DEG)
    estimate = off(truth, 0.16, -0.12, 3.0)
    fix = localize(cast(truth, ROOM, seed=13), estimate, corner_point(), ROOM_CORNERS)
    dx, dy, dth = fix.correction
    assert (dx, dy) == pytest.approx((-0.16, 0.12), abs=0.02)
    assert dth == pytest.approx(-3.0 * DEG, abs=0.5 * DEG)


def test_concave_corner_is_not_matched_to_a_convex_declaration():
    truth = Pose(3.5, 2.8, 30 * DEG)
    convex_instead = [Corner(k.x, k.y, k.orientation, True) for k in ROOM_CORNERS]
    assert localize(cast(truth, ROOM), off(truth, 0.1, 0.1, 2.0), corner_point(),
                    convex_instead) is None


def test_corner_point_without_declared_corners_in_view_gives_none():
    truth = Pose(3.5, 2.8, 30 * DEG)
    behind = [Corner(0.0, 0.0, 225 * DEG, False), Corner(0.0, 5.0, 135 * DEG, False)]
    assert localize(cast(truth, ROOM), truth, corner_point(), behind) is None
    far = [Corner(k.x + 20.0, k.y, k.orientation, k.convex) for k in ROOM_CORNERS]
    assert localize(cast(truth, ROOM), truth, corner_point(), far) is None


def test_correction_beyond_the_gate_is_rejected():
    # the estimate is the true pose turned 14 degrees about the corner (6, 5): the corner
    # appears where it is predicted and the bisector within the 15 degree gate, but the
    # correction it implies moves the robot about 0.8 m -- the estimate was far off
    truth = Pose(3.5, 2.8, 30 * DEG)
    turn = 14 * DEG
    c, s = math.cos(turn), math.sin(turn)
    rx, ry = truth.x - 6.0, truth.y - 5.0
    estimate = Pose(6.0 + c * rx - s * ry, 5.0 + s * rx + c * ry, truth.theta + turn)
    fix = localize(cast(truth, ROOM, seed=14), estimate, corner_point(), ROOM_CORNERS[:1])
    assert fix is not None and fix.rejected and not fix.accepted
    assert "exceeds 0.60 m" in fix.reason
    assert fix.pose.distance_to(truth) < 0.03          # what it would have corrected to


def test_rotation_beyond_the_gate_is_rejected():
    truth = Pose(3.5, 2.8, 30 * DEG)
    params = LocalizationParams(max_rotation=2.0 * DEG)
    fix = localize(cast(truth, ROOM, seed=15), off(truth, 0.0, 0.0, 3.0), corner_point(),
                   ROOM_CORNERS, params)
    assert fix is not None and fix.rejected and "deg exceeds 2.0 deg" in fix.reason


# --------------------------------------------------------------------------- corridors
def test_detected_corridor_has_the_walls_on_opposite_sides_at_its_width():
    truth = Pose(9.3, 9.45, 2 * DEG)
    found = detect_corridors(extract_lines(cast(truth, CORRIDOR)), 2.4)
    assert found
    for f in found:
        assert f.width == pytest.approx(2.4, abs=0.02)
        assert sorted(f.d) == pytest.approx([1.05, 1.35], abs=0.02)


def test_corridor_recovers_y_and_heading_and_keeps_x():
    truth = Pose(9.3, 9.45, 2 * DEG)
    estimate = off(truth, 0.15, 0.13, 3.0)
    fix = localize(cast(truth, CORRIDOR, seed=21), estimate, CORRIDOR_POINT, [])
    assert fix is not None and fix.method == "corridor" and fix.accepted
    assert fix.fixed == ("y", "theta")
    assert fix.pose.y == pytest.approx(truth.y, abs=0.01)
    assert dtheta(fix.pose, truth) < 0.3 * DEG
    assert fix.pose.x == estimate.x
    assert fix.residual < 0.01


def test_corridor_recovers_heading_when_driving_the_other_way():
    truth = Pose(9.3, 9.7, 178 * DEG)
    estimate = off(truth, -0.1, -0.15, -3.0)
    fix = localize(cast(truth, CORRIDOR, seed=22), estimate, CORRIDOR_POINT, [])
    assert fix.pose.y == pytest.approx(9.7, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_vertical_corridor_recovers_x():
    walls = [[4.0, 0.0, 4.0, 20.0], [6.0, 0.0, 6.0, 20.0]]
    truth = Pose(4.9, 10.5, 92 * DEG)
    info = point(LocalizationKind.CORRIDOR, 5.0, 10.0, Orientation.VERTICAL, width=2.0)
    fix = localize(cast(truth, walls, seed=23), off(truth, 0.15, -0.13, 3.0), info, [])
    assert fix is not None and fix.fixed == ("x", "theta")
    assert fix.pose.x == pytest.approx(4.9, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_corridor_fix_survives_a_person_standing_in_the_corridor():
    truth = Pose(9.3, 9.45, 2 * DEG)
    legs = box(10.8, 9.3, 10.92, 9.42) + box(10.8, 9.6, 10.92, 9.72)
    fix = localize(cast(truth, CORRIDOR + legs, seed=24), off(truth, 0.15, 0.13, 3.0),
                   CORRIDOR_POINT, [])
    assert fix is not None and fix.pose.y == pytest.approx(truth.y, abs=0.01)
    assert dtheta(fix.pose, truth) < 0.3 * DEG


def test_corridor_of_another_width_is_not_matched():
    truth = Pose(9.3, 9.45, 2 * DEG)
    wide = point(LocalizationKind.CORRIDOR, 9.0, 9.6, Orientation.HORIZONTAL, width=3.0)
    assert localize(cast(truth, CORRIDOR), truth, wide, []) is None


def test_corridor_with_one_wall_hidden_is_not_matched():
    truth = Pose(9.3, 9.45, 2 * DEG)
    cupboards = [[0.0, 9.0, 20.0, 9.0]]              # hides the lower wall completely
    assert localize(cast(truth, CORRIDOR + cupboards), truth, CORRIDOR_POINT, []) is None


# --------------------------------------------------------------------------- walls
def test_wall_recovers_y_and_heading_despite_clutter_opposite():
    clutter = box(4.0, 8.2, 4.6, 8.6) + box(7.0, 8.0, 7.3, 8.3) + [[9.0, 8.5, 12.0, 8.1]]
    wall = [[0.0, 10.8, 20.0, 10.8]]
    truth = Pose(5.0, 9.7, 3 * DEG)
    info = point(LocalizationKind.WALL, 5.0, 9.6, Orientation.HORIZONTAL, coord=10.8)
    fix = localize(cast(truth, wall + clutter, seed=31), off(truth, -0.12, 0.16, -3.0), info, [])
    assert fix is not None and fix.method == "wall" and fix.fixed == ("y", "theta")
    assert fix.pose.y == pytest.approx(9.7, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_vertical_wall_recovers_x():
    truth = Pose(1.9, 5.2, 90 * DEG)
    info = point(LocalizationKind.WALL, 1.9, 5.2, Orientation.VERTICAL, coord=0.05)
    fix = localize(cast(truth, [[0.05, 0.0, 0.05, 12.0]], seed=32), off(truth, 0.16, 0.12, 3.0),
                   info, [])
    assert fix is not None and fix.fixed == ("x", "theta")
    assert fix.pose.x == pytest.approx(1.9, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_wall_beyond_the_distance_gate_is_not_matched():
    truth = Pose(5.0, 9.7, 0.0)
    info = point(LocalizationKind.WALL, 5.0, 9.6, Orientation.HORIZONTAL, coord=11.5)
    assert localize(cast(truth, [[0.0, 10.8, 20.0, 10.8]]), truth, info, []) is None


def test_short_lines_are_no_walls():
    lines = extract_lines(cast(Pose(0.0, 0.0, 0.0), [[2.0, -0.4, 2.0, 0.4], [3.0, 1.0, 3.0, 3.0]]))
    walls = detect_walls(lines)
    assert len(walls) == 1 and walls[0].d == pytest.approx(3.0, abs=0.01)


def test_two_comparable_walls_near_the_prediction_are_ambiguous():
    # a 1.5 m cupboard 0.25 m in front of the wall: both lines are long and inside the gate
    scene = [[0.0, 10.8, 20.0, 10.8], [5.0, 10.55, 6.5, 10.55], [6.5, 10.55, 6.5, 10.8]]
    truth = Pose(5.0, 9.6, 0.0)
    info = point(LocalizationKind.WALL, 5.0, 9.6, Orientation.HORIZONTAL, coord=10.8)
    assert localize(cast(truth, scene, seed=33), off(truth, 0.0, 0.1, 0.0), info, []) is None


# --------------------------------------------------------------------------- misc
def test_point_without_localization_info_gives_none():
    bare = Point(40, 9.0, 9.6)
    assert localize(cast(Pose(9.0, 9.6, 0.0), CORRIDOR), Pose(9.0, 9.6, 0.0), bare, []) is None


def test_scan_of_wrong_length_is_a_clear_error():
    with pytest.raises(ValueError, match="expected 361"):
        localize(np.ones(10), Pose(0.0, 0.0, 0.0), CORRIDOR_POINT, [])


def test_wall_info_without_its_coordinate_is_a_clear_error():
    incomplete = point(LocalizationKind.WALL, 5.0, 9.6, Orientation.HORIZONTAL, number=33)
    with pytest.raises(ValueError, match="point 33: WALL needs its coord"):
        localize(cast(Pose(5.0, 9.6, 0.0), CORRIDOR), Pose(5.0, 9.6, 0.0), incomplete, [])


def test_same_inputs_give_identical_fixes():
    truth = Pose(3.5, 2.8, 30 * DEG)
    r = cast(truth, ROOM, seed=41)
    a = localize(r, off(truth, 0.1, 0.1, 2.0), corner_point(), ROOM_CORNERS)
    b = localize(r.copy(), off(truth, 0.1, 0.1, 2.0), corner_point(), ROOM_CORNERS)
    assert a == b and a is not None


def test_localize_any_prefers_a_corner_in_view():
    truth = Pose(3.5, 2.8, 30 * DEG)
    world = parse_world("width 6000\nheight 5000\n0 0 6000 0\n6000 0 6000 5000\n"
                        "6000 5000 0 5000\n0 5000 0 0\n")
    fix = localize_any(cast(truth, ROOM, seed=42), off(truth, 0.1, -0.1, 2.0), ROOM_CORNERS,
                       world)
    assert fix.method == "corner" and fix.pose.distance_to(truth) < 0.02


def test_localize_any_falls_back_to_a_corridor_of_the_map():
    world = parse_world("width 20000\nheight 12000\n0 8400 7500 8400\n8500 8400 20000 8400\n"
                        "0 10800 20000 10800\n")
    truth = Pose(12.0, 9.4, 1 * DEG)
    fix = localize_any(cast(truth, CORRIDOR, seed=43), off(truth, 0.1, 0.15, -2.0), [], world)
    assert fix is not None and fix.method == "corridor"
    assert fix.pose.y == pytest.approx(9.4, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_localize_any_falls_back_to_a_single_wall_of_the_map():
    world = parse_world("width 20000\nheight 12000\n0 10800 20000 10800\n")
    truth = Pose(12.0, 9.4, 1 * DEG)
    r = cast(truth, [[0.0, 10.8, 20.0, 10.8]], seed=44)
    fix = localize_any(r, off(truth, 0.1, 0.15, -2.0), [], world)
    assert fix is not None and fix.method == "wall" and fix.fixed == ("y", "theta")
    assert fix.pose.y == pytest.approx(9.4, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_localize_any_without_world_or_corners_gives_none():
    truth = Pose(12.0, 9.4, 0.0)
    assert localize_any(cast(truth, CORRIDOR), truth, []) is None


# --------------------------------------------------------------------------- the IAS map
@pytest.fixture(scope="module")
def ias():
    world = parse_world((MAPS / "Ias.wld").read_text())
    waypoints = parse_interpoints((MAPS / "interpoints.txt").read_text(), world)
    return world, waypoints


def _ias_fix(ias, number: int, heading_deg: float, seed: int, error=(0.12, -0.1, 3.0)):
    world, waypoints = ias
    p = waypoints.points[number]
    truth = Pose(p.x, p.y, heading_deg * DEG)
    r = cast(truth, world.segments[world.laser_visible], seed=seed)
    return truth, localize(r, off(truth, *error), p, waypoints.corners)


def test_station_5_localizes_on_a_corner_of_the_side_table_of_the_ias_map(ias):
    truth, fix = _ias_fix(ias, 5, 90.0, seed=51)
    assert fix is not None and fix.method == "corner" and fix.accepted
    # the table's convex corner, or the concave one where it meets the west wall
    assert round(fix.reference.y, 3) == 5.3 and round(fix.reference.x, 3) in (0.6, 0.05)
    assert fix.pose.distance_to(truth) < 0.03 and dtheta(fix.pose, truth) < 0.6 * DEG


@pytest.mark.parametrize(("number", "heading"), [
    (8, 90.0), (9, 90.0), (10, -90.0), (38, 180.0), (39, 0.0), (40, 90.0), (42, -90.0),
    (43, 180.0), (45, 90.0),
])
def test_corner_points_of_the_ias_map_localize(ias, number, heading):
    truth, fix = _ias_fix(ias, number, heading, seed=number)
    assert fix is not None and fix.method == "corner" and fix.accepted
    assert fix.pose.distance_to(truth) < 0.05 and dtheta(fix.pose, truth) < 1.0 * DEG


@pytest.mark.parametrize(("number", "heading", "method"), [
    (1, 180.0, "corridor"), (32, 0.0, "corridor"), (35, 180.0, "corridor"),
    (36, 0.0, "corridor"), (2, 180.0, "wall"), (7, 180.0, "wall"), (33, 0.0, "wall"),
    (37, 180.0, "wall"), (41, 0.0, "wall"),
])
def test_horizontal_corridor_and_wall_points_of_the_ias_map_fix_y(ias, number, heading, method):
    truth, fix = _ias_fix(ias, number, heading, seed=number)
    assert fix is not None and fix.method == method and fix.fixed == ("y", "theta")
    assert fix.pose.y == pytest.approx(truth.y, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


@pytest.mark.parametrize(("number", "heading"), [(3, 90.0), (4, 90.0), (44, -90.0)])
def test_vertical_wall_points_of_the_ias_map_fix_x(ias, number, heading):
    truth, fix = _ias_fix(ias, number, heading, seed=number)
    assert fix is not None and fix.method == "wall" and fix.fixed == ("x", "theta")
    assert fix.pose.x == pytest.approx(truth.x, abs=0.01) and dtheta(fix.pose, truth) < 0.3 * DEG


def test_estimate_far_off_on_the_ias_map_gives_no_accepted_fix(ias):
    _, fix = _ias_fix(ias, 5, 90.0, seed=52, error=(0.8, 0.6, 12.0))
    assert fix is None or fix.rejected
