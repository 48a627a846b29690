"""What comes at the robot in its lane (issue 11, item 7): the watch that tells someone
walking at the robot from what stands, the speed from which the robot stops before they
meet, the robot that stands when a walker who does not give way comes back at it along
their own path (``tests/data/oncoming/``), and a contact counted as driven into by what the
robot did, not by the push of whoever walked into it.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core.frames import LASER_ANGLES, VelocityCommand
from core.geometry import Pose
from core.oncoming import OncomingWatch, oncoming_speed
from core.robot import ROBOT_RADIUS
from robias_console.legs import LegStats, run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

DATA = Path(__file__).parent / "data" / "oncoming"
NO_WALLS = (np.zeros((300, 300), dtype=bool), 0.1, 2)


def _disc_scan(pose: Pose, centre: tuple[float, float], radius: float) -> np.ndarray:
    """The ranges a laser at ``pose`` reads off a disc (someone, a round chair)."""
    dx, dy = centre[0] - pose.x, centre[1] - pose.y
    a = LASER_ANGLES + pose.theta
    along = dx * np.cos(a) + dy * np.sin(a)
    aside2 = dx * dx + dy * dy - along * along
    r = along - np.sqrt(np.maximum(radius * radius - aside2, 0.0))
    return np.where((aside2 < radius * radius) & (along > 0), r, np.inf)


def _watch(walls=NO_WALLS) -> OncomingWatch:
    return OncomingWatch(walls, ROBOT_RADIUS, 0.35, 4.0)


def test_something_standing_ahead_does_not_close_in_while_the_robot_drives_at_it():
    watch = _watch()
    closing = []
    for k in range(12):                         # 0.4 m/s towards a chair 3 m ahead, 5 scans/s
        pose = Pose(1.0 + 0.08 * k, 5.0, 0.02 * math.sin(k))
        watch.update(_disc_scan(pose, (4.0, 5.0), 0.25), pose, 0.2 * k)
        closing.append(watch.closing)
    assert watch.gap < 2.0 and max(closing) == 0.0


def test_someone_walking_at_the_robot_closes_in_at_their_speed():
    watch = _watch()
    for k in range(5):                          # the robot stands, they walk at 1 m/s
        watch.update(_disc_scan(Pose(1.0, 5.0, 0.0), (5.0 - 0.2 * k, 5.0), 0.3),
                     Pose(1.0, 5.0, 0.0), 0.2 * k)
    assert math.isclose(watch.closing, 1.0, abs_tol=0.05)


def test_someone_stepping_into_the_lane_from_the_side_is_not_taken_for_one_walking_at_it():
    watch = _watch()
    pose = Pose(1.0, 5.0, 0.0)
    watch.update(_disc_scan(pose, (4.5, 5.0), 0.3), pose, 0.0)
    both = np.minimum(_disc_scan(pose, (4.5, 5.0), 0.3), _disc_scan(pose, (2.2, 5.1), 0.3))
    watch.update(both, pose, 0.2)               # the nearest return jumped 2.3 m nearer
    assert watch.gap < 1.0 and watch.closing == 0.0


def test_someone_walking_at_the_robots_flank_arrives_scan_after_scan():
    watch, pose = _watch(), Pose(1.0, 5.0, 0.0)
    counts = []
    for k in range(6):                          # from 1.5 m off its right side, 1 m/s, 10 scans/s
        watch.update(_disc_scan(pose, (1.1, 3.5 + 0.1 * k), 0.25), pose, 0.1 * k)
        counts.append(len(watch.arrived))
    assert counts[:2] == [0, 0] and min(counts[2:]) > 0   # two scans to compare with
    assert np.all(np.hypot(watch.arrived[:, 0] - 1.1, watch.arrived[:, 1] - 4.0) < 0.26)


def test_a_chair_beside_a_robot_driving_past_it_never_arrives():
    watch = _watch()
    for k in range(20):                         # 0.4 m/s past a chair 0.6 m off its left
        pose = Pose(1.0 + 0.04 * k, 5.0, 0.05 * math.sin(k))
        watch.update(_disc_scan(pose, (1.8, 5.85), 0.25), pose, 0.1 * k)
        assert len(watch.arrived) == 0


def test_someone_stepping_where_someone_else_was_a_moment_before_arrives():
    watch, pose = _watch(), Pose(1.0, 5.0, 0.0)
    for k in range(8):                          # one walks off to the right, at 0.9 m/s ...
        watch.update(_disc_scan(pose, (1.8, 5.0 - 0.09 * k), 0.25), pose, 0.1 * k)
    for k in range(8, 11):                      # ... the other comes back along their line
        watch.update(_disc_scan(pose, (1.8, 5.0 - 0.09 * (16 - k)), 0.25), pose, 0.1 * k)
    assert len(watch.arrived) > 0


def test_after_the_estimate_jumped_nothing_arrives_until_two_scans_more():
    watch, pose = _watch(), Pose(1.0, 5.0, 0.0)
    for k in range(3):
        watch.update(_disc_scan(pose, (2.0, 5.0), 0.25), pose, 0.1 * k)
    watch.shifted()
    moved = Pose(1.0, 5.2, 0.0)                 # placed 0.2 m off: the chair seems to move
    watch.update(_disc_scan(pose, (2.0, 5.0), 0.25), moved, 0.3)
    assert len(watch.arrived) == 0


def test_a_return_within_the_gate_of_a_map_wall_is_the_wall():
    near = np.zeros((300, 300), dtype=bool)
    near[40:48, 45:56] = True                   # a wall 0.8 m thick across the lane at x = 3.8 m
    watch = _watch((near, 0.1, 2))
    pose = Pose(1.0, 5.0, 0.0)
    watch.update(_disc_scan(pose, (4.25, 5.0), 0.3), pose, 0.0)   # a pillar in the wall
    assert watch.gap == math.inf


@given(gap=st.floats(0.0, 4.0), closing=st.floats(0.01, 2.5), v_max=st.floats(0.05, 0.6))
def test_from_the_oncoming_speed_the_robot_stops_before_the_margin(gap, closing, v_max):
    decel, latency, margin = 0.5, 0.3, 0.15
    v = oncoming_speed(gap, closing, decel, latency, margin, v_max)
    assert 0.0 <= v <= v_max
    if v > 0.0:                                 # it goes on, brakes, and the other walks on
        covered = v * latency + v * v / (2 * decel) + closing * (latency + v / decel)
        assert covered <= gap - margin + 1e-9


def test_a_walker_coming_back_along_their_path_meets_a_robot_that_stands():
    session = Session(default_map_dir(), DATA / "walker_laps.toml", 13)
    closing = []
    legs = [run_leg(session, s, max_time_s=300.0, on_error="skip",
                    on_cycle=lambda rec: closing.append(session.navigator.oncoming.closing))
            for s in (2, 3, 4)]
    assert max(closing) > 0.5                   # they did come at the robot
    assert sum(leg.forward_contacts for leg in legs) == 0


def test_a_push_by_someone_walking_into_a_creeping_robot_is_no_contact_driven_into():
    session = Session(default_map_dir(), None, 3)
    records = []
    session.add_listener(records.append)
    session.step()
    session.remove_listener(records.append)
    rec = records[0]
    creeping = replace(rec, frame=replace(rec.frame, velocity=(0.06, 0.0)),
                       output=replace(rec.output, command=VelocityCommand(0.06, 0.0)))
    side = (False,) * 4 + (True,) + (False,) * 5          # the front bumper at -72 deg
    pushed = replace(creeping, cycle=rec.cycle + 1,        # they push it to 0.075 m/s
                     frame=replace(rec.frame, velocity=(0.075, 0.0), bumpers=side))
    stats = LegStats()
    for r in (creeping, pushed):
        stats(r, session)
    assert stats.bumper_contacts == 1 and stats.forward_contacts == 0
