"""The final approach at a station (core.approach): the exact position, then the heading."""

from __future__ import annotations

import math

import pytest

from core.approach import FinalApproach, turn_command
from core.frames import VelocityCommand
from core.geometry import Pose, wrap_angle

DT = 0.1


def step_unicycle(pose: Pose, cmd: VelocityCommand) -> Pose:
    """Exact integration of a unicycle over one cycle."""
    th = pose.theta
    if abs(cmd.w) < 1e-9:
        return Pose(pose.x + cmd.v * DT * math.cos(th), pose.y + cmd.v * DT * math.sin(th), th)
    th2 = th + cmd.w * DT
    r = cmd.v / cmd.w
    return Pose(pose.x + r * (math.sin(th2) - math.sin(th)),
                pose.y - r * (math.cos(th2) - math.cos(th)), wrap_angle(th2))


def approach(start: Pose, goal, heading: float, cycles: int, approach: FinalApproach):
    """Drive as the navigator does: CORRECTING until in position, then TURNING."""
    approach.start(0.0)
    pose, turning, arrived = start, False, False
    for k in range(cycles):
        turning = turning or approach.in_position(pose, goal, k * DT)
        cmd = approach.turn_command(pose, heading) if turning else \
            approach.drive_command(pose, goal)
        if cmd is None:
            arrived = True
            break
        pose = step_unicycle(pose, cmd)
    return pose, arrived


def test_exact_approach_stops_within_two_centimetres_and_turns_to_the_final_heading():
    goal, heading = (4.0, 3.0), math.radians(90.0)
    end, arrived = approach(Pose(3.2, 2.6, math.radians(-30.0)), goal, heading, 600,
                            FinalApproach(tolerance=0.02, heading_tolerance=math.radians(1.0)))
    assert arrived
    assert math.dist((end.x, end.y), goal) <= 0.02
    assert abs(wrap_angle(end.theta - heading)) <= math.radians(1.0)


def test_a_station_just_behind_is_approached_backwards():
    a = FinalApproach()
    cmd = a.drive_command(Pose(1.2, 2.0, 0.0), (1.0, 2.0))
    assert cmd.v < 0.0 and cmd.w == 0.0


def test_the_approach_gives_up_driving_after_its_time():
    a = FinalApproach(max_s=40.0)
    a.start(10.0)
    far = Pose(0.0, 0.0, 0.0)
    assert not a.in_position(far, (1.0, 0.0), 50.0)
    assert a.in_position(far, (1.0, 0.0), 50.1)


def test_each_reached_heading_counts_one_pass():
    a = FinalApproach()
    a.begin(0.0)
    assert a.turn_command(Pose(0.0, 0.0, 0.0), 0.5) is not None and a.passes == 0
    assert a.turn_command(Pose(0.0, 0.0, 0.5), 0.5) is None and a.passes == 1


def test_turning_is_never_slower_than_a_tenth_of_a_radian_per_second():
    assert turn_command(0.001, 0.8).w == 0.1 and turn_command(-0.001, 0.8).w == -0.1


def test_the_drive_stops_within_its_aim_well_inside_the_tolerance():
    goal, heading = (4.0, 3.0), math.radians(90.0)
    a = FinalApproach(tolerance=0.03, aim=0.008)
    end, arrived = approach(Pose(3.6, 2.9, math.radians(10.0)), goal, heading, 600, a)
    assert arrived
    assert math.dist((end.x, end.y), goal) <= 0.012  # the aim and one slow cycle at most


def test_a_station_beside_the_robot_within_the_tolerance_is_in_position():
    a = FinalApproach(tolerance=0.03, aim=0.008)
    a.start(0.0)
    assert a.in_position(Pose(1.0, 2.02, 0.0), (1.0, 2.0), 1.0)      # abeam, 2 cm: stop
    assert not a.in_position(Pose(0.98, 2.0, 0.0), (1.0, 2.0), 1.0)  # 2 cm ahead: drive on


def test_off_is_none_only_within_both_tolerances():
    a = FinalApproach(tolerance=0.03, heading_tolerance=math.radians(1.5))
    assert a.off(Pose(1.02, 2.0, math.radians(1.0)), (1.0, 2.0), 0.0) is None
    d, dth = a.off(Pose(1.0, 2.0, math.radians(12.0)), (1.0, 2.0), 0.0)
    assert d == 0.0 and math.degrees(dth) == pytest.approx(12.0)
    assert a.off(Pose(1.05, 2.0, 0.0), (1.0, 2.0), 0.0)[0] == pytest.approx(0.05)
