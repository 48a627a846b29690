"""The gradient method: intrinsic cost, navigation function, descent and commands."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from core.frames import STOP, VelocityCommand
from core.geometry import Pose, point_segment_distance, wrap_angle
from core.gradient import GradientConfig, GradientPlanner
from core.localgrid import GridConfig, LocalGrid, Window
from core.steering import clearance_speed, heading_command
from core.wavefront import (
    Wavefront,
    cost_from_distance,
    descent_direction,
    intrinsic_cost,
    navigation_function,
    obstacle_distance,
)
from core.world import parse_world
from tests.scanhelpers import cast_scan

RES = 0.1
DT = 0.1


def window_of(occ: np.ndarray, res: float = RES) -> Window:
    """A window whose cell (i, j) is centred on (i * res, j * res)."""
    occ = np.asarray(occ, dtype=bool)
    for a in (occ,):
        a.setflags(write=False)
    return Window(occ=occ, map_occ=occ, sensor_occ=np.zeros_like(occ), origin=(-res / 2, -res / 2),
                  resolution=res, cell0=(0, 0), time=0.0)


def wall_with_gap(first_free: int, last_free: int, n: int = 60) -> np.ndarray:
    """An n x n grid cut by a wall at x = 3.0 m (column 30), free only in rows first..last."""
    occ = np.zeros((n, n), dtype=bool)
    occ[30, :] = True
    occ[30, first_free:last_free + 1] = False
    return occ


def step_unicycle(pose: Pose, cmd: VelocityCommand) -> Pose:
    """Exact integration of a unicycle over one cycle."""
    th = pose.theta
    if abs(cmd.w) < 1e-9:
        return Pose(pose.x + cmd.v * DT * math.cos(th), pose.y + cmd.v * DT * math.sin(th), th)
    th2 = th + cmd.w * DT
    r = cmd.v / cmd.w
    return Pose(pose.x + r * (math.sin(th2) - math.sin(th)),
                pose.y - r * (math.cos(th2) - math.cos(th)), wrap_angle(th2))


# ------------------------------------------------------------------------------- intrinsic cost
def test_intrinsic_cost_is_infinite_within_the_robot_radius_and_zero_beyond_the_safe_distance():
    cfg = GradientConfig(robot_radius=0.27, safe_distance=0.7)
    occ = np.zeros((41, 41), dtype=bool)
    occ[20, 20] = True
    cost = intrinsic_cost(occ, RES, cfg)
    ii, jj = np.indices(occ.shape)
    d = np.hypot(ii - 20, jj - 20) * RES
    assert np.isinf(cost[d < 0.27]).all()
    assert np.isfinite(cost[d >= 0.27]).all()
    assert (cost[d >= 0.7] == 0.0).all()
    between = (d >= 0.27) & (d < 0.7)
    assert (cost[between] > 0.0).all()


def test_intrinsic_cost_falls_smoothly_with_the_distance():
    d = np.linspace(0.27, 0.7, 200)
    c = cost_from_distance(d, GradientConfig())
    assert c[0] == pytest.approx(GradientConfig().cost_scale)
    assert (np.diff(c) < 0).all()
    assert np.abs(np.diff(c)).max() < 0.1            # no jumps
    assert c[-1] == pytest.approx(0.0, abs=1e-12)


def test_obstacle_distance_is_infinite_without_obstacles():
    assert np.isinf(obstacle_distance(np.zeros((5, 5), dtype=bool), RES)).all()


def test_obstacle_distance_margin_is_subtracted_and_floored():
    occ = np.zeros((1, 4), dtype=bool)
    occ[0, 0] = True
    assert obstacle_distance(occ, RES, margin=0.05).round(3).tolist() == [[0.0, 0.05, 0.15, 0.25]]


# ------------------------------------------------------------------------------- navigation fn
def test_navigation_function_on_a_free_grid_is_the_octile_distance():
    f = navigation_function(np.zeros((12, 9)), (3, 2), resolution=0.5)
    ii, jj = np.indices(f.shape)
    dx, dy = np.abs(ii - 3), np.abs(jj - 2)
    octile = np.maximum(dx, dy) + (math.sqrt(2) - 1) * np.minimum(dx, dy)
    assert np.allclose(f, 0.5 * octile)


def test_shortest_way_around_a_wall_has_the_expected_length():
    cost = np.zeros((20, 20))
    cost[10, :15] = np.inf                          # a wall with its end at row 14
    f = navigation_function(cost, (5, 5))
    # the way from (15, 5) to (5, 5) must cross column 10 at row 15 or above
    assert f[15, 5] == pytest.approx(2 * (10 + 5 * (math.sqrt(2) - 1)))
    assert np.isinf(f[10, 3])


def test_navigation_function_matches_networkx_on_random_costs():
    rng = np.random.default_rng(3)
    for _ in range(3):
        cost = rng.uniform(0.0, 3.0, (15, 13))
        cost[rng.random(cost.shape) < 0.2] = np.inf
        cost[2, 2] = 0.0
        f = navigation_function(cost, (2, 2), resolution=0.1)
        g = nx.Graph()
        for i in range(15):
            for j in range(13):
                for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
                    a, b = i + di, j + dj
                    if 0 <= a < 15 and 0 <= b < 13 and np.isfinite(cost[i, j]) and \
                            np.isfinite(cost[a, b]):
                        w = math.hypot(di, dj) * 0.1 * (1 + (cost[i, j] + cost[a, b]) / 2)
                        g.add_edge((i, j), (a, b), weight=w)
        ref = nx.single_source_dijkstra_path_length(g, (2, 2))
        for i in range(15):
            for j in range(13):
                if (i, j) in ref:
                    assert f[i, j] == pytest.approx(ref[(i, j)], rel=1e-9, abs=1e-12)
                elif (i, j) != (2, 2):
                    assert np.isinf(f[i, j])


def test_bounded_wavefront_is_exact_below_its_limit():
    cost = np.zeros((30, 30))
    cost[15, 5:25] = np.inf
    full = navigation_function(cost, (5, 15), resolution=0.1)
    part = navigation_function(cost, (5, 15), resolution=0.1, limit=1.5)
    assert np.array_equal(part[full <= 1.5], full[full <= 1.5])
    assert np.isinf(part[full > 1.5]).all()


def test_field_leads_around_the_wall_to_the_goal():
    cost = np.zeros((20, 20))
    cost[10, :15] = np.inf
    f = navigation_function(cost, (5, 5))
    u, v = 15.0, 5.0
    for _ in range(200):
        if math.hypot(u - 5, v - 5) < 0.6:
            break
        d = descent_direction(f, u, v)
        assert d is not None
        u, v = u + 0.3 * d[0], v + 0.3 * d[1]
        assert np.isfinite(cost[round(u), round(v)])
        assert not (abs(u - 10) < 0.5 and v < 14.5)      # never through the wall
    assert math.hypot(u - 5, v - 5) < 0.6


def test_descent_direction_is_none_at_the_goal():
    f = navigation_function(np.zeros((5, 5)), (2, 2))
    assert descent_direction(f, 2.0, 2.0) is None


# ------------------------------------------------------------------------------- gaps
def test_no_way_through_a_gap_narrower_than_the_robot():
    # free rows 28..31: the gap's middle is 0.25 m from the wall ends, less than 0.27 m
    res = GradientPlanner().update(window_of(wall_with_gap(28, 31)), Pose(1.5, 3.0, 0.0),
                                   (4.5, 3.0))
    assert not res.path_exists
    assert math.isinf(res.cost_at_robot)
    assert res.command == STOP


def test_a_gap_wider_than_the_robot_is_used():
    res = GradientPlanner().update(window_of(wall_with_gap(26, 35)), Pose(1.5, 3.05, 0.0),
                                   (4.5, 3.05))
    assert res.path_exists
    assert 3.0 <= res.cost_at_robot < 3.6           # straight through, a little intrinsic cost
    assert abs(wrap_angle(res.direction)) < math.radians(10)
    assert res.command.v > 0.0


def test_a_gap_just_wide_enough_is_still_found():
    # free rows 27..32: the middle is 0.3 m from both wall ends
    res = GradientPlanner().update(window_of(wall_with_gap(27, 32)), Pose(1.5, 2.95, 0.0),
                                   (4.5, 2.95))
    assert res.path_exists


# ------------------------------------------------------------------------------- commands
def test_command_turns_on_the_spot_towards_the_gradient_when_far_off():
    occ = wall_with_gap(26, 35)
    for heading in (math.pi, math.radians(100), math.radians(-100)):
        res = GradientPlanner().update(window_of(occ), Pose(1.5, 3.05, heading), (4.5, 3.05))
        assert res.command.v == 0.0
        assert math.copysign(1, res.command.w) == math.copysign(1, wrap_angle(res.direction
                                                                              - heading))


def test_gradient_steering_follows_the_interpolated_gradient_around_an_obstacle():
    occ = np.zeros((60, 60), dtype=bool)
    occ[28:33, 25:36] = True                         # a box between the robot and the goal
    planner = GradientPlanner(GradientConfig(steering="gradient"))
    res = planner.update(window_of(occ), Pose(1.5, 3.2, 0.0), (4.5, 3.0))
    u, v = res.window.to_cell(1.5, 3.2)
    d = descent_direction(res.field, u, v)
    assert res.direction == pytest.approx(math.atan2(d[1], d[0]))
    assert res.direction > math.radians(5)           # not straight at the goal: around the box
    assert res.command.w > 0.0 and res.command.v > 0.0


def test_path_steering_heads_along_the_descent_path_around_an_obstacle():
    occ = np.zeros((60, 60), dtype=bool)
    occ[28:33, 25:36] = True
    res = GradientPlanner().update(window_of(occ), Pose(1.5, 3.2, 0.0), (4.5, 3.0))
    # the descent path passes the box on the side the robot is on (above it) ...
    above = res.path[(res.path[:, 0] > 2.7) & (res.path[:, 0] < 3.3)]
    assert (above[:, 1] >= 3.5 + 0.27).all()
    # ... and the robot heads for a point of it, not at the goal behind the box
    ahead = res.path[1:16]
    bearings = np.arctan2(ahead[:, 1] - 3.2, ahead[:, 0] - 1.5)
    assert np.isclose(bearings, res.direction, atol=1e-9).any()
    assert res.direction > math.radians(5)
    assert res.command.w > 0.0 and res.command.v > 0.0


def test_path_steering_has_no_sector_bias_beside_the_straight_way():
    occ = wall_with_gap(26, 35)
    pose = Pose(1.5, 3.05, 0.0)                      # half a cell beside the goal's row
    by_path = GradientPlanner().update(window_of(occ), pose, (4.5, 3.05))
    by_gradient = GradientPlanner(GradientConfig(steering="gradient")).update(
        window_of(occ), pose, (4.5, 3.05))
    assert abs(by_path.direction) < math.radians(3)
    assert abs(by_gradient.direction) > math.radians(10)   # the 8-connected field's bias


def test_command_slows_near_obstacles():
    free = np.zeros((60, 60), dtype=bool)
    near = free.copy()
    near[:, 25] = True                               # a wall 0.45 m to the right of the path
    pose, goal = Pose(1.0, 3.0, 0.0), (5.0, 3.0)
    fast = GradientPlanner().update(window_of(free), pose, goal)
    slow = GradientPlanner().update(window_of(near), pose, goal)
    assert fast.command.v == pytest.approx(0.4)
    assert 0.0 < slow.command.v < 0.25
    assert slow.clearance == pytest.approx(0.5)


def test_robot_within_its_radius_of_an_obstacle_stops_without_a_path():
    occ = np.zeros((60, 60), dtype=bool)
    occ[30, 32] = True                               # 0.2 m from the robot
    res = GradientPlanner().update(window_of(occ), Pose(3.0, 3.0, 0.0), (5.0, 3.0))
    assert not res.path_exists and res.command == STOP


def test_a_robot_a_radius_clear_on_a_forbidden_cell_keeps_its_way_from_a_neighbour_cell():
    # its cell centre is 0.22 m from the obstacle cell, the robot itself 0.285 m: the cell is
    # forbidden by the cell-centre rounding only (in a one-cell gap the robot flipped between
    # a way and none, backing out and creeping in again: obstacles seed 7040)
    occ = np.zeros((60, 60), dtype=bool)
    occ[32, 31] = True
    res = GradientPlanner().update(window_of(occ), Pose(2.955, 2.955, 0.0), (5.0, 3.0))
    assert res.clearance >= 0.27
    assert res.path_exists and res.command != STOP


def test_goal_on_an_obstacle_is_reported_blocked_and_approached_to_the_nearest_free_cell():
    occ = np.zeros((60, 60), dtype=bool)
    occ[45, 30] = True                               # someone standing on the waypoint
    for robot in ((1.0, 3.0), (5.5, 5.0)):
        res = GradientPlanner().update(window_of(occ), Pose(*robot, 0.0), (4.5, 3.0))
        assert res.goal_blocked and res.path_exists
        gx, gy = res.goal_xy
        assert 0.27 <= math.dist((gx, gy), (4.5, 3.0)) <= 0.4
        assert math.dist((gx, gy), robot) < math.dist((4.5, 3.0), robot)   # the robot's side


def test_goal_deep_in_an_obstacle_has_no_path():
    occ = np.zeros((60, 60), dtype=bool)
    occ[35:56, 20:41] = True                         # a 2 m box around the waypoint
    res = GradientPlanner().update(window_of(occ), Pose(1.0, 3.0, 0.0), (4.5, 3.0))
    assert res.goal_blocked and not res.path_exists and res.command == STOP


def test_clearance_speed_rises_from_creeping_to_cruise():
    cfg = GradientConfig()
    v = [clearance_speed(c, cfg) for c in np.linspace(0.0, 2.0, 81)]
    assert v[0] == 0.0 and v[-1] == cfg.v_max
    assert all(b >= a for a, b in zip(v, v[1:], strict=False))
    assert clearance_speed(cfg.robot_radius, cfg) == cfg.v_min


def test_heading_command_speed_falls_with_the_heading_error():
    v = [heading_command(e, 0.0, 0.4).v for e in np.radians([0, 10, 20, 40])]
    assert v[0] == 0.4 and v[0] > v[1] > v[2] > v[3] > 0.0


# ------------------------------------------------------------------------------- goals
def test_far_goal_is_clipped_into_the_window_on_the_line_towards_it():
    occ = np.zeros((100, 100), dtype=bool)
    pose = Pose(5.0, 5.0, 0.0)
    goal = (5.0 + 20 * math.cos(0.5), 5.0 + 20 * math.sin(0.5))
    res = GradientPlanner().update(window_of(occ), pose, goal)
    assert res.goal_clipped and res.path_exists
    gx, gy = res.goal_xy
    assert math.atan2(gy - 5.0, gx - 5.0) == pytest.approx(0.5)
    assert gx == pytest.approx(9.9 - GradientConfig().goal_margin)
    assert res.direction == pytest.approx(0.5)


def test_clipped_goal_on_a_wall_moves_to_a_free_cell_nearby():
    occ = np.zeros((100, 100), dtype=bool)
    occ[89, :] = True                                # a wall where the clipped goal falls
    res = GradientPlanner().update(window_of(occ), Pose(5.0, 5.0, 0.0), (30.0, 5.0))
    assert res.goal_clipped and not res.goal_blocked and res.path_exists
    assert res.goal_xy[0] <= 8.9 - 0.27


def test_robot_outside_the_window_is_refused():
    with pytest.raises(ValueError, match="outside the window"):
        GradientPlanner().update(window_of(np.zeros((20, 20), dtype=bool)), Pose(5.0, 5.0, 0.0),
                                 (1.0, 1.0))


# ------------------------------------------------------------------------------- reuse
def test_unchanged_window_and_goal_reuse_the_field():
    occ = wall_with_gap(26, 35)
    pl = GradientPlanner()
    first = pl.update(window_of(occ), Pose(1.5, 3.0, 0.0), (4.5, 3.0))
    again = pl.update(window_of(occ.copy()), Pose(1.52, 3.0, 0.0), (4.5, 3.0))
    assert not first.reused and again.reused
    moved = occ.copy()
    moved[10, 10] = True
    assert not pl.update(window_of(moved), Pose(1.52, 3.0, 0.0), (4.5, 3.0)).reused


def test_a_planner_with_history_answers_like_a_fresh_one():
    occ = np.zeros((100, 100), dtype=bool)
    occ[48:53, 40:60] = True
    kept = GradientPlanner(GradientConfig(commitment=0.0))
    pose = Pose(2.0, 5.0, 0.0)
    limits = []
    for k in range(60):
        occ = occ.copy()
        occ[99, k] = True                            # something changes every cycle, far away
        a = kept.update(window_of(occ), pose, (8.0, 5.3))
        b = GradientPlanner(GradientConfig(commitment=0.0)).update(window_of(occ), pose,
                                                                   (8.0, 5.3))
        assert (a.command, a.cost_at_robot, a.direction, a.path_exists) == \
            (b.command, b.cost_at_robot, b.direction, b.path_exists)
        limits.append(a.field_limit)
        pose = step_unicycle(pose, a.command)
    assert sum(lim < math.inf for lim in limits) > 50   # the bounded wavefront was used


def test_the_chosen_way_around_is_kept_while_the_other_is_only_a_little_cheaper():
    occ = np.zeros((100, 100), dtype=bool)
    occ[50, 48:53] = True                            # someone straight ahead: two equal ways
    pose, goal = Pose(3.0, 5.0, 0.0), (7.0, 5.0)
    kept = GradientPlanner()
    first = kept.update(window_of(occ), pose, goal)
    side = math.copysign(1.0, first.direction)
    # a reading makes the chosen side a little costlier
    tilted = occ.copy()
    tilted[50, 53 if side > 0 else 47] = True
    fresh = GradientPlanner().update(window_of(tilted), pose, goal)
    again = kept.update(window_of(tilted), pose, goal)
    assert math.copysign(1.0, fresh.direction) == -side
    assert math.copysign(1.0, again.direction) == side
    # the chosen side closes: the other way is taken at once
    closed = occ.copy()
    if side > 0:
        closed[50, 48:] = True
    else:
        closed[50, :53] = True
    assert math.copysign(1.0, kept.update(window_of(closed), pose, goal).direction) == -side


# ------------------------------------------------------------------------------- driving
BOX = ((3500, 2500), (4500, 3500))                   # mm, a 1 m box in the middle of the room


def room(with_box: bool):
    (x1, y1), (x2, y2) = BOX
    text = "width 8000\nheight 6000\n0 0 8000 0\n8000 0 8000 6000\n8000 6000 0 6000\n0 6000 0 0\n"
    if with_box:
        text += (f"{x1} {y1} {x2} {y1}\n{x2} {y1} {x2} {y2}\n"
                 f"{x2} {y2} {x1} {y2}\n{x1} {y2} {x1} {y1}\n")
    return parse_world(text)


def box_segments() -> np.ndarray:
    (x1, y1), (x2, y2) = np.array(BOX) / 1000.0
    return np.array([[x1, y1, x2, y1], [x2, y1, x2, y2], [x2, y2, x1, y2], [x1, y2, x1, y1]])


def laser_scan(pose: Pose, segs: np.ndarray) -> np.ndarray:
    """Ranges of the 361 beams against segments, without noise."""
    return cast_scan(pose.x, pose.y, pose.theta, segs)


def drive(grid: LocalGrid, start: Pose, goal, cycles: int, *, laser_segs=None, tolerance=0.1):
    planner = GradientPlanner()
    pose, poses, res = start, [start], None
    for k in range(cycles):
        grid.time = k * DT
        if laser_segs is not None and k % 2 == 0:        # a scan every 200 ms
            grid.add_laser(laser_scan(pose, laser_segs), pose, grid.time)
        res = planner.update(grid, pose, goal)
        if math.dist((pose.x, pose.y), goal) < tolerance:
            break
        pose = step_unicycle(pose, res.command)
        poses.append(pose)
    return poses, res


@pytest.mark.parametrize("known", [True, False], ids=["box in the map", "box seen by the laser"])
def test_robot_follows_the_gradient_around_a_box_to_the_goal_without_touching_it(known):
    grid = LocalGrid(room(with_box=known), GridConfig())
    start, goal = Pose(1.5, 3.1, 0.0), (6.5, 2.9)
    poses, _ = drive(grid, start, goal, 400, laser_segs=None if known else box_segments())
    end = poses[-1]
    assert math.dist((end.x, end.y), goal) < 0.1
    closest = min(point_segment_distance(p.x, p.y, box_segments()).min() for p in poses)
    assert closest >= 0.27
    length = sum(math.dist((a.x, a.y), (b.x, b.y)) for a, b in zip(poses, poses[1:],
                                                                    strict=False))
    assert length < 1.3 * math.dist((start.x, start.y), goal)


def test_robot_heads_steadily_for_a_goal_far_outside_the_window():
    grid = LocalGrid(parse_world("width 30000\nheight 10000\n0 0 30000 0\n0 10000 30000 10000\n"
                                 "12000 3000 12000 7000\n"))      # a wall to go around
    start, goal = Pose(2.0, 5.0, 0.0), (28.0, 5.0)
    poses, res = drive(grid, start, goal, 300)
    assert res.goal_clipped and res.path_exists
    assert poses[-1].x > 2.0 + 8.0                          # 30 s at up to 0.4 m/s: 8 m on
    assert all(p.x >= q.x - 0.02 for q, p in zip(poses, poses[1:], strict=False))  # no going back
    closest = min(point_segment_distance(p.x, p.y, np.array([[12.0, 3.0, 12.0, 7.0]])).min()
                  for p in poses)
    assert closest >= 0.27


def test_same_inputs_give_the_same_outputs():
    runs = []
    for _ in range(2):
        grid = LocalGrid(room(with_box=False))
        poses, _ = drive(grid, Pose(1.5, 3.1, 0.3), (6.5, 2.9), 60, laser_segs=box_segments())
        runs.append([p.as_tuple() for p in poses])
    assert runs[0] == runs[1]


def test_the_results_field_is_the_whole_bounded_wavefront_though_the_planner_scans_less():
    """The planner scans the wavefront only as far as the robot's cell; the field a result
    hands out is nevertheless the whole one up to its limit, bit for bit."""
    occ = wall_with_gap(26, 35)
    pl = GradientPlanner()
    pose, goal = Pose(1.5, 3.0, 0.0), (4.5, 3.0)
    first = pl.update(window_of(occ), pose, goal)
    scanned = int(np.isfinite(first.wave.field).sum())
    moved = pl.update(window_of(occ[::-1].copy()), Pose(1.6, 3.05, 0.0), goal)  # bounded
    assert not moved.reused and moved.field_limit < math.inf
    scanned_moved = int(np.isfinite(moved.wave.field).sum())
    for res, seen in ((first, scanned), (moved, scanned_moved)):
        win = res.window
        cell = tuple(round(c) for c in win.to_cell(*res.goal_xy))
        whole = Wavefront(res.cost, cell, win.resolution, res.field_limit).field
        assert seen < int(np.isfinite(whole).sum())
        assert np.array_equal(res.field, whole)
