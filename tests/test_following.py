"""Following the waypoint sequence (core.following), the estimate (core.estimate) and the
door check's look (core.doorcheck): the small parts the navigator's handlers are made of."""

from __future__ import annotations

import math

import numpy as np

from core.doorcheck import DoorCheck, DoorVerdict
from core.doors import DoorGap
from core.estimate import Estimate
from core.following import Follower, Leg, NoPathChecker, OccupancyChecker, ProgressChecker
from core.frames import LASER_ANGLES, LaserScan
from core.geometry import Pose
from core.gradient import GradientPlanner
from core.interpoints import Door, Localization, LocalizationKind, Orientation, Point
from core.localgrid import LocalGrid
from core.navconfig import NavConfig
from core.world import parse_world

WORLD = parse_world("width 10000\nheight 6000\n0 0 10000 0\n0 6000 10000 6000")


def test_progress_checker_is_stuck_only_after_its_window_without_getting_closer():
    p = ProgressChecker(min_m=0.3, window_s=25.0)
    p.reset(0.0)
    assert not p.stuck(5.0, 0.1)
    assert not p.stuck(4.9, 25.0)       # 0.1 m closer is no progress, but the window is open
    assert p.stuck(4.9, 25.2)


def test_progress_checker_restart_gives_a_new_window_and_keeps_the_best_distance():
    p = ProgressChecker(min_m=0.3, window_s=25.0)
    p.reset(0.0)
    p.stuck(5.0, 0.0)
    p.restart(20.0)
    assert not p.stuck(4.9, 44.0) and p.stuck(4.9, 45.1)
    assert not p.stuck(4.6, 45.2)       # 0.4 m better than 5.0: progress


def test_occupancy_must_hold_without_a_break():
    o = OccupancyChecker(hold_s=2.0)
    assert not o.occupied(True, 0.0) and not o.occupied(False, 1.0)
    assert not o.occupied(True, 1.5) and not o.occupied(True, 3.4)
    assert o.occupied(True, 3.5)


def test_no_path_checker_forgets_once_a_path_is_found():
    n = NoPathChecker(hold_s=6.0)
    assert not n.blocked(False, 0.0) and not n.blocked(True, 5.0)
    assert not n.blocked(False, 6.0) and n.blocked(False, 12.0)


def _follower(sequence):
    f = Follower(NavConfig())
    f.start(sequence, 0.0)
    return f


def test_an_intermediate_point_within_the_reach_radius_is_reached():
    f = _follower((1, 32, 2))
    v = f.step(Pose(2.5, 3.0, 0.0), Point(32, 3.0, 3.0), LocalGrid(WORLD), GradientPlanner(), 0.1)
    assert v.leg is Leg.REACHED and v.situation is None


def test_the_final_point_within_the_approach_radius_hands_over_to_the_approach():
    f = _follower((1, 2))
    v = f.step(Pose(2.6, 3.0, 0.0), Point(2, 3.0, 3.0), LocalGrid(WORLD), GradientPlanner(), 0.1)
    assert v.leg is Leg.APPROACH


def test_a_far_point_is_driven_to_with_the_gradient_command():
    f = _follower((1, 2))
    v = f.step(Pose(1.0, 3.0, 0.0), Point(2, 8.0, 3.0), LocalGrid(WORLD), GradientPlanner(), 0.1)
    assert v.leg is Leg.DRIVE and v.command.v > 0.3 and v.distance == 7.0


def test_a_leg_that_lasts_past_its_limit_makes_no_progress_whatever_its_checkers_say():
    f = _follower((1, 32, 2))
    grid, planner, goal = LocalGrid(WORLD), GradientPlanner(), Point(32, 8.0, 3.0)
    legs = []
    for k in range(32):                       # waits restart the checkers every 10 s, for ever
        t = 10.0 * k
        f.reset_leg(t)
        legs.append(f.step(Pose(1.0 + 0.5 * (k % 2), 3.0, 0.0), goal, grid, planner, t).leg)
    assert set(legs[:30]) == {Leg.DRIVE}      # 0 .. 290 s
    assert legs[31] is Leg.NO_PROGRESS        # 310 s: past leg_limit_s (300 s)


def test_an_occupied_point_calls_for_an_alternative_with_its_distance():
    f = _follower((1, 32, 2))
    grid = LocalGrid(WORLD)
    grid.mark_contact(Pose(6.05, 3.0, 0.0), (True,) * 5 + (False,) * 5, 0.27)  # at 6.3
    goal = Point(32, 6.3, 3.0)
    for t in (0.1, 1.0, 2.2):
        v = f.step(Pose(4.5, 3.0, 0.0), goal, grid, GradientPlanner(), t)
    assert v.leg is Leg.OCCUPIED
    assert v.event == ("occupied", "point 32 is occupied")
    assert math.isclose(v.distance_to_target, 1.8)


def test_the_third_bump_blocks_the_way_and_each_backs_away_from_the_pressed_side():
    f = _follower((1, 2))
    front = (True,) + (False,) * 9
    rear = (False,) * 9 + (True,)
    assert f.bumped(front, 1.0) == (False, -0.15)
    assert f.bumped(rear, 2.0) == (False, 0.15)
    assert f.bumped(front, 3.0)[0]


def _estimate(config: NavConfig | None = None):
    events = []
    est = Estimate(WORLD, config or NavConfig(), LocalGrid(WORLD),
                   lambda kind, text, **data: events.append(kind))
    return est, events


def test_a_fix_changes_the_estimate_not_the_odometry():
    est, events = _estimate()
    est.odometry = Pose(2.0, 3.0, 0.0)
    est.apply(Pose(2.1, 2.9, 0.0), Pose(2.0, 3.0, 0.0), Point(32, 2.0, 3.0), "wall")
    assert est.odometry == Pose(2.0, 3.0, 0.0)
    assert math.isclose(est.pose.x, 2.1) and math.isclose(est.pose.y, 2.9)
    assert est.fix.method == "wall" and est.localized_once and events == ["fix"]


def test_no_localization_is_asked_for_with_localization_off_or_without_info():
    info = Localization(LocalizationKind.WALL, Orientation.HORIZONTAL, coord=0.0)
    est, _ = _estimate(NavConfig(localization=False))
    est.request(Point(32, 2.0, 3.0, 0.0, info))
    assert est.pending is None
    est, _ = _estimate()
    est.request(Point(32, 2.0, 3.0))
    assert est.pending is None
    est.request(Point(33, 2.0, 3.0, 0.0, info))
    assert est.pending.number == 33


def _door_check():
    return DoorCheck(32, 33, DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0))


def test_the_door_look_waits_for_a_scan_taken_after_the_turn_then_gives_up():
    check, old = _door_check(), LaserScan(np.full(361, 0.9), 0.5, Pose(2.5, 1.8, math.pi / 2))
    assert check.look(old, 0.5, 1.0, lambda o: o, 1.0, 0.5)[0] is DoorVerdict.WAITING
    assert check.look(None, 0.5, 1.6, lambda o: o, 1.0, 0.5)[0] is DoorVerdict.NO_SCAN


def test_a_door_leaf_across_the_opening_is_a_closed_door():
    check, pose = _door_check(), Pose(2.5, 1.8, math.pi / 2)
    with np.errstate(divide="ignore"):
        leaf = 1.2 / np.sin(LASER_ANGLES + pose.theta)  # the leaf in the wall's line y = 3.0
    scan = LaserScan(np.where(leaf > 0, leaf, np.inf), 1.0, pose)
    verdict, opening, at_scan = check.look(scan, 0.5, 1.0, lambda o: o, 1.0, 0.5)
    assert verdict is DoorVerdict.CLOSED and opening is None
    assert check.event(verdict, opening)[:2] == ("doorclosed", "the door between 32 and 33 "
                                                 "is closed")


def test_a_robot_turned_away_from_the_door_turns_towards_it_first():
    check = _door_check()
    assert check.face(Pose(2.5, 1.8, 0.0), 0.8).w == 0.8        # the door is to the left
    assert check.face(Pose(2.5, 1.8, math.pi / 2), 0.8) is None
