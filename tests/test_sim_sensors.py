"""Laser and sonar as the navigator gets them: period, ranges, cones, rows, faults."""

from __future__ import annotations

import math

import numpy as np
import pytest
from simhelpers import box_world, ias_sim, run

from core.frames import LASER_BEAMS, SONAR_COUNT, SONAR_RING, VelocityCommand
from core.interpoints import Waypoints
from sim.raycast import cast_rays
from sim.scenario import Scenario, parse_scenario
from sim.simulator import Simulator

STOP = VelocityCommand()


def _box_sim(text: str = "", start=(5000, 5000, 0), seed=0) -> Simulator:
    scenario = parse_scenario(text, Waypoints(), "t.toml") if text else Scenario.default()
    return Simulator(box_world(start=start), Waypoints(), scenario, seed)


def test_laser_scans_every_second_cycle_by_default():
    sim = ias_sim()
    frames = run(sim, VelocityCommand(0.3, 0.0), 10)
    assert [f.laser is not None for f in frames] == [True, False] * 5
    assert all(f.laser_ok for f in frames)
    scan = frames[4].laser
    assert scan.ranges.shape == (LASER_BEAMS,)
    assert scan.stamp == frames[4].time and scan.pose == frames[4].odometry


def test_laser_period_from_the_scenario():
    sim = ias_sim("[sensors]\nlaser_period = 0.5\n")
    frames = run(sim, STOP, 10)
    assert [i for i, f in enumerate(frames) if f.laser is not None] == [0, 5]


def test_laser_sees_the_corridor_walls_at_their_distance():
    # start: 21600 9600 facing west; walls at y = 8.4 (left) and 10.8 (right), 1.2 m away
    scan = ias_sim().step(STOP).laser
    assert scan.ranges[0] == pytest.approx(1.2, abs=0.02)     # -90 deg: north wall
    assert scan.ranges[-1] == pytest.approx(1.2, abs=0.02)    # +90 deg: south wall
    assert np.all(np.isinf(scan.ranges[178:183]))              # along the corridor: > 8 m


def test_laser_range_noise_is_millimetres():
    sim = _box_sim()
    frames = run(sim, STOP, 80)
    ranges = np.array([f.laser.ranges[180] for f in frames if f.laser is not None])
    assert ranges.mean() == pytest.approx(5.0, abs=0.004)
    assert 0.002 < ranges.std() < 0.01


def test_a_sonar_cone_sees_an_obstacle_the_centre_ray_misses():
    sim = _box_sim()
    # transducer 3 looks 10 deg left; a post (r = 8 cm) 12 deg left of its axis, 1.5 m away
    ax = math.radians(10.0)
    ox, oy = 5.0 + SONAR_RING * math.cos(ax), 5.0 + SONAR_RING * math.sin(ax)
    px, py = ox + 1.5 * math.cos(ax + math.radians(12)), oy + 1.5 * math.sin(ax + math.radians(12))
    sim.add_obstacle(circle=(px, py, 0.08), visible_to=("sonar",))
    centre = cast_rays(ox, oy, np.array([math.cos(ax)]), np.array([math.sin(ax)]),
                       None, np.array([[px, py, 0.08]]),
                       5.0)
    assert centre[0] == math.inf
    sonar = sim.step(STOP).sonar
    assert sonar[3] == pytest.approx(1.42, abs=0.1)


def test_sonar_reads_min_and_max_range():
    sim = _box_sim(start=(5000, 300, 0))   # 0.3 m from the wall y = 0, right side faces it
    sonar = sim.step(STOP).sonar
    assert sonar.shape == (SONAR_COUNT,)
    assert sonar[7] == pytest.approx(0.15, abs=1e-9)     # -90 deg: 0.1 m, below the minimum
    assert sonar[0] == math.inf                          # +90 deg: 9.5 m, beyond 5 m


def test_sonar_rows_see_what_the_scenario_says():
    # a box on the robot's left: seen by transducer 0 (low row, +90) or 8 (high row, +90)
    low = _box_sim('[[obstacles]]\nbox = [4500, 6000, 5500, 6500]\nsonar_rows = ["low"]\n')
    high = _box_sim('[[obstacles]]\nbox = [4500, 6000, 5500, 6500]\nsonar_rows = ["high"]\n')
    s_low, s_high = low.step(STOP).sonar, high.step(STOP).sonar
    assert s_low[0] == pytest.approx(0.8, abs=0.1) and s_low[8] > 4.0
    assert s_high[8] == pytest.approx(0.8, abs=0.1) and s_high[0] > 4.0


def test_an_obstacle_invisible_to_the_laser_is_still_solid():
    sim = _box_sim('[[obstacles]]\nbox = [6000, 4000, 6500, 6000]\nvisible_to = ["sonar"]\n')
    first = sim.step(STOP)
    assert first.laser.ranges[180] == pytest.approx(5.0, abs=0.02)
    assert first.sonar[3] < 1.5
    run(sim, VelocityCommand(0.3, 0.0), 50)
    assert sim.truth().pose.x == pytest.approx(6.0 - 0.27, abs=0.02)


def test_laser_fault_reports_a_missing_laser():
    sim = ias_sim("[faults]\nlaser_off_at = 0.5\n")
    frames = run(sim, STOP, 10)
    assert [f.laser_ok for f in frames] == [True] * 4 + [False] * 6
    assert all(f.laser is None for f in frames[4:])
    assert all(f.sonar is not None for f in frames)


def test_sonar_fault_reports_a_missing_sonar():
    sim = ias_sim("[faults]\nsonar_off_at = 0.3\n")
    frames = run(sim, STOP, 6)
    assert [f.sonar is None for f in frames] == [False, False, True, True, True, True]
    assert all(f.laser_ok for f in frames)


def test_the_frame_carries_no_ground_truth():
    sim = ias_sim("start_offset = [100, -50, 3]\n")
    frame = sim.step(STOP)
    assert frame.odometry.x == pytest.approx(21.6) and frame.odometry.y == pytest.approx(9.6)
    truth = sim.truth().pose
    assert (truth.x, truth.y) == pytest.approx((21.7, 9.55), abs=1e-3)
    assert math.degrees(truth.theta) == pytest.approx(-177.0, abs=0.01)
