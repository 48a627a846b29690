"""The simulated robot's motion and contacts: limits, bumpers, doors, people, table tops."""

from __future__ import annotations

import math

import pytest
from simhelpers import box_world, ias_sim, run

from core.frames import BUMPER_COUNT, VelocityCommand
from core.interpoints import Waypoints
from sim.contents import DOOR_CLEARANCE
from sim.robot import MAX_V, MAX_W, ROBOT_RADIUS, bumper_index
from sim.scenario import PersonSpec, Scenario
from sim.simulator import Simulator

NO_BUMP = (False,) * BUMPER_COUNT


def _box_sim(start=(5000, 5000, 0), extra="", seed=0) -> Simulator:
    return Simulator(box_world(extra=extra, start=start), Waypoints(), Scenario.default(), seed)


def test_speed_is_ramped_and_limited():
    sim = _box_sim(start=(1000, 5000, 0))
    xs = [sim.truth().pose.x]
    for _ in range(30):
        sim.step(VelocityCommand(2.0, 0.0))
        xs.append(sim.truth().pose.x)
    speeds = [(b - a) / 0.1 for a, b in zip(xs, xs[1:], strict=False)]
    gains = [b - a for a, b in zip(speeds[1:8], speeds[2:9], strict=False)]
    assert gains == pytest.approx([0.05] * len(gains), abs=1e-6)  # 0.5 m/s^2 over 0.1 s
    assert speeds[-1] == pytest.approx(MAX_V, abs=1e-6)


def test_turn_rate_is_limited():
    sim = _box_sim()
    run(sim, VelocityCommand(0.0, 5.0), 20)
    a0 = sim.truth().pose.theta
    sim.step(VelocityCommand(0.0, 5.0))
    rate = math.remainder(sim.truth().pose.theta - a0, 2 * math.pi) / 0.1
    assert rate == pytest.approx(MAX_W, rel=0.02)


def test_no_bumper_while_driving_free():
    sim = _box_sim(start=(2000, 5000, 0))
    frames = run(sim, VelocityCommand(0.4, 0.1), 60)
    assert all(f.bumpers == NO_BUMP for f in frames)
    assert sim.truth().contacts == 0


def test_driving_into_a_wall_stops_and_presses_the_front_bumper():
    sim = _box_sim(start=(8000, 5000, 0))
    frames = run(sim, VelocityCommand(0.4, 0.0), 80)
    x = sim.truth().pose.x
    assert x == pytest.approx(10.0 - ROBOT_RADIUS, abs=0.02)  # stopped at the wall x = 10 m
    assert frames[-1].bumpers[2] and sum(frames[-1].bumpers) == 1  # the middle front bumper
    assert not any(frames[0].bumpers)
    assert sim.truth().contacts >= 1


def test_reversing_into_a_wall_presses_a_rear_bumper():
    sim = _box_sim(start=(1000, 5000, 0))
    frames = run(sim, VelocityCommand(-0.3, 0.0), 60)
    assert sim.truth().pose.x == pytest.approx(ROBOT_RADIUS, abs=0.02)
    assert frames[-1].bumpers[7] and not any(frames[-1].bumpers[:5])


def test_a_contact_on_the_left_front_presses_a_left_front_bumper():
    # heading 60 deg towards the wall y = 10 m: the contact is 30 deg left of the heading
    sim = _box_sim(start=(5000, 9000, 60))
    frames = run(sim, VelocityCommand(0.3, 0.0), 40)
    pressed = [i for i, b in enumerate(frames[-1].bumpers) if b]
    assert pressed == [bumper_index(math.radians(30.0))] == [1]


def test_a_door_closing_in_front_of_the_robot_stops_it():
    sim = ias_sim('start = [16200, 9600, -90]\n[[doors]]\nat = [16200, 8350]\nstate = "closed"\n'
                  "at_time = 1.5\n")
    assert sim.truth().doors[(16.2, 8.35)] is True
    frames = run(sim, VelocityCommand(0.4, 0.0), 60)
    truth = sim.truth()
    assert truth.doors[(16.2, 8.35)] is False
    assert truth.pose.y == pytest.approx(8.4 + ROBOT_RADIUS, abs=0.02)
    assert frames[-1].bumpers[2]
    scan = next(f.laser for f in reversed(frames) if f.laser is not None)
    assert scan.ranges[180] == pytest.approx(ROBOT_RADIUS, abs=0.03)  # the door leaf


def test_an_open_door_lets_the_robot_through():
    sim = ias_sim("start = [16200, 9600, -90]\n")
    frames = run(sim, VelocityCommand(0.4, 0.0), 60)
    assert sim.truth().pose.y < 7.8
    assert all(f.bumpers == NO_BUMP for f in frames)


def test_set_door_at_run_time_and_unknown_door():
    sim = ias_sim("start = [16200, 9600, -90]\n")
    sim.set_door((16.2, 8.35), False)
    run(sim, VelocityCommand(0.4, 0.0), 60)
    assert sim.truth().pose.y > 8.6
    sim.set_door((16.2, 8.35), True)
    run(sim, VelocityCommand(0.4, 0.0), 30)
    assert sim.truth().pose.y < 8.0
    with pytest.raises(ValueError, match="no DOOR edge"):
        sim.set_door((5.0, 5.0), True)


def test_a_person_walks_its_path_at_its_speed():
    sim = _box_sim(start=(1000, 1000, 0))
    sim.add_person(PersonSpec(path=((2.0, 5.0), (6.0, 5.0), (6.0, 8.0)), speed=0.5,
                              start_time=1.0))
    run(sim, VelocityCommand(), 30)  # 3 s: walked 1 m
    x, y, r = sim.truth().people[0]
    assert (x, y, r) == pytest.approx((3.0, 5.0, 0.25), abs=1e-9)
    run(sim, VelocityCommand(), 120)  # 15 s: the path (7 m) ends after 14 s of walking
    assert sim.truth().people[0][:2] == pytest.approx((6.0, 8.0), abs=1e-9)


def test_a_looping_person_comes_back():
    sim = _box_sim(start=(1000, 1000, 0))
    sim.add_person(PersonSpec(path=((2.0, 5.0), (4.0, 5.0)), speed=1.0, loop=True))
    run(sim, VelocityCommand(), 30)  # 3 m on a 4 m loop: on the way back
    assert sim.truth().people[0][:2] == pytest.approx((3.0, 5.0), abs=1e-9)


def test_the_robot_touches_a_person_and_sees_it():
    sim = _box_sim(start=(2000, 5000, 0))
    sim.add_person(PersonSpec(path=((5.0, 5.0), (5.0, 8.0)), speed=0.5, start_time=1e6))
    first = sim.step(VelocityCommand(0.3, 0.0))
    assert first.laser.ranges[180] == pytest.approx(5.0 - 0.25 - 2.0 - 0.0015, abs=0.03)
    assert first.sonar[3] < 3.0 and first.sonar[4] < 3.0  # the +-10 deg transducers see it
    frames = run(sim, VelocityCommand(0.3, 0.0), 150)
    assert frames[-1].bumpers[2]
    assert sim.truth().pose.x == pytest.approx(5.0 - 0.25 - ROBOT_RADIUS, abs=0.03)


def test_a_table_top_is_not_seen_by_the_laser_but_stops_the_robot():
    # the middle table of Prozesslabor 2: top 9890..10900 x 4340..5800, invisible, solid
    sim = ias_sim("start = [10650, 6700, -90]\n")
    first = sim.step(VelocityCommand(0.0, 0.0))
    assert first.laser.ranges[180] > 3.0     # the beam passes under the top
    frames = run(sim, VelocityCommand(0.3, 0.0), 60)
    assert sim.truth().pose.y == pytest.approx(5.8 + ROBOT_RADIUS, abs=0.02)
    assert frames[-1].bumpers[2]


def test_an_obstacle_added_at_run_time_blocks_until_removed():
    sim = _box_sim(start=(2000, 5000, 0))
    oid = sim.add_obstacle(box=(4.0, 4.0, 4.5, 6.0))
    assert [o.id for o in sim.truth().obstacles] == [oid]
    assert sim.step(VelocityCommand()).laser.ranges[180] == pytest.approx(2.0, abs=0.02)
    run(sim, VelocityCommand(0.4, 0.0), 60)
    assert sim.truth().pose.x == pytest.approx(4.0 - ROBOT_RADIUS, abs=0.02)
    sim.remove_obstacle(oid)
    assert sim.truth().obstacles == ()
    run(sim, VelocityCommand(0.4, 0.0), 30)
    assert sim.truth().pose.x > 4.5
    with pytest.raises(KeyError):
        sim.remove_obstacle(oid)
    with pytest.raises(ValueError, match="exactly one of"):
        sim.add_obstacle()


def test_a_door_does_not_close_onto_the_robot_in_its_gap():
    sim = ias_sim("start = [16200, 8350, -90]\n")
    sim.set_door((16.2, 8.35), False)
    assert sim.truth().doors[(16.2, 8.35)] is True       # waits: the robot is in the gap
    run(sim, VelocityCommand(0.4, 0.0), 20)              # drives on into PC-Labor 2
    assert sim.truth().doors[(16.2, 8.35)] is False      # closed behind it
    assert sim.truth().contacts == 0


def test_a_door_does_not_close_just_in_front_of_the_robot():
    # the robot's front 0.1 m from the door box (y 8.3 .. 8.4): within DOOR_CLEARANCE
    sim = ias_sim(f"start = [16200, {8400 + 1000 * ROBOT_RADIUS + 100:.0f}, -90]\n")
    sim.set_door((16.2, 8.35), False)
    run(sim, VelocityCommand(0.0, 0.0), 5)
    assert sim.truth().doors[(16.2, 8.35)] is True       # waits for the robot to be clear
    run(sim, VelocityCommand(-0.15, 0.0), 20)            # it backs away
    assert sim.truth().pose.y > 8.4 + ROBOT_RADIUS + DOOR_CLEARANCE
    assert sim.truth().doors[(16.2, 8.35)] is False      # and the door shuts
    assert sim.truth().contacts == 0


def test_scenario_doors_change_state_at_their_times():
    sim = ias_sim('[[doors]]\nat = [1800, 8350]\nstate = "closed"\nat_time = 0.5\n'
                  '[[doors]]\nat = [1800, 8350]\nstate = "open"\nat_time = 1.0\n')
    states = []
    for _ in range(12):
        sim.step(VelocityCommand())
        states.append(sim.truth().doors[(1.8, 8.35)])
    # the step starting at 0.5 s (the 6th) closes it, the one starting at 1.0 s opens it
    assert states == [True] * 5 + [False] * 5 + [True] * 2
