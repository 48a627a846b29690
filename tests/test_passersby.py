"""Passers-by (issue 11, items 2 and 7): people who do not give way, the robot that slows
down and waits for them, never drives into them, and edits its graph only for what stays.

Each navigation case has its own scenario file in ``tests/data/passersby/``.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from simhelpers import box_world, run

from core.contacts import BUMPER_BEARING, toward_speed
from core.events import NavState, Reason
from core.frames import LASER_ANGLES, VelocityCommand
from core.geometry import Pose
from core.interpoints import Waypoints
from core.movers import (
    MotionMap,
    crossing_ahead,
    mover_motion,
    passerby_speed,
    standing_speed,
    walker_speed,
)
from core.navconfig import NavConfig
from core.robot import ROBOT_RADIUS
from core.world import parse_world
from robias_console.campaign.randomize import scenario_text
from robias_console.campaign.spec import SpecError, parse_spec
from robias_console.legs import LegResult, driving_into, run_leg
from robias_console.mapfiles import load_map
from robias_console.paths import default_map_dir
from robias_console.session import Session
from sim.contents import PRESS_DEPTH
from sim.scenario import PersonSpec, Scenario, ScenarioError, parse_scenario
from sim.simulator import Simulator

DATA = Path(__file__).parent / "data" / "passersby"
MAP = default_map_dir()
FILES = load_map(MAP)


@cache
def _leg(name: str, station: int = 2) -> tuple[LegResult, tuple[NavState, ...]]:
    session = Session(MAP, DATA / f"{name}.toml")
    states: list[NavState] = []
    result = run_leg(session, station, max_time_s=300.0,
                     on_cycle=lambda rec: states.append(rec.output.state))
    return result, tuple(states)


def _kinds(result: LegResult) -> list[str]:
    return [e["kind"] for e in result.events]


def _cycle_of(result: LegResult, kind: str) -> int:
    return next(e["cycle"] for e in result.events if e["kind"] == kind)


# --------------------------------------------------------------------------- the robot
def test_a_person_who_does_not_give_way_crossing_the_way_is_never_driven_into():
    result, states = _leg("crossing_rude")
    assert result.forward_contacts == 0
    assert result.ok, result.events[-5:]
    assert NavState.WAITING in states  # it stood for the person in its way


def test_a_passerby_on_a_door_point_is_waited_for_and_the_graph_is_not_edited():
    result, states = _leg("pause_at_33")
    assert result.ok, result.events[-5:]
    kinds = _kinds(result)
    # it waits, then goes on once the point is clear (passed) or a position in front of the
    # door is free in sight (displaced) as the passer-by walks off
    on = [k for k in kinds if k in ("passed", "displaced")]
    assert "passerby" in kinds and on and kinds.index("passerby") < kinds.index(on[0])
    assert "alternative" not in kinds  # rule a would have cut the only way to station 2
    assert NavState.WAITING in states


def test_someone_who_stays_on_a_door_point_gets_rule_a_after_the_wait():
    result, _ = _leg("stays_at_33")
    assert result.reason == Reason.WAY_BLOCKED.value
    rules = [e["text"] for e in result.events if e["kind"] == "alternative"]
    assert rules and "a: remove all edges of the occupied door point 33" in rules[0]
    waited_s = (_cycle_of(result, "alternative") - _cycle_of(result, "passerby")) * 0.1
    assert waited_s >= NavConfig().passerby_wait_s - 0.11
    assert _cycle_of(result, "waited") == _cycle_of(result, "alternative")


def test_waiting_is_a_state_the_navigator_rests_in():
    assert not NavState.WAITING.instant and not NavState.WAITING.idle
    from core.navigator import HANDLERS
    assert NavState.WAITING in HANDLERS


# --------------------------------------------------------------------------- motion map
_WORLD = parse_world("width 10000\nheight 10000\n0 0 10000 0\n0 7000 10000 7000")


def test_something_that_comes_where_the_laser_saw_through_is_a_mover_until_seen_through():
    m = MotionMap(_WORLD)
    pose = Pose(2.0, 5.0, 0.0)
    free = np.full(LASER_ANGLES.shape, np.inf)
    m.update(free, pose, 0.2)
    ahead = free.copy()
    ahead[175:186] = 2.0
    m.update(ahead, pose, 0.4)
    assert m.near(4.0, 5.0, 0.15, 0.4)
    m.update(free, pose, 0.6)
    assert not m.near(4.0, 5.0, 0.5, 0.6)


def test_a_wall_and_what_was_there_from_the_first_scan_are_no_movers():
    m = MotionMap(_WORLD)
    ranges = np.full(LASER_ANGLES.shape, np.inf)
    ranges[175:186] = 2.0                    # a box 2 m ahead, there from the start
    up = np.abs(LASER_ANGLES - math.pi / 2) < 0.3
    ranges[up] = 2.0 / np.sin(LASER_ANGLES[up])  # the mapped wall at y = 7 m
    for k in range(20):
        m.update(ranges, Pose(2.0 + 0.02 * k, 5.0, 0.0), 0.2 * (k + 1))
    assert len(m.movers(4.0)) == 0


@settings(max_examples=30, deadline=None)
@given(st.floats(0.0, 3.0), st.floats(-1.0, 1.0), st.floats(-math.pi, math.pi))
def test_the_passerby_speed_never_exceeds_the_command_and_stops_close_ahead(d, y, theta):
    est = Pose(0.0, 0.0, theta)
    cell = np.array([[math.cos(theta) * (ROBOT_RADIUS + d) - math.sin(theta) * y,
                      math.sin(theta) * (ROBOT_RADIUS + d) + math.cos(theta) * y]])
    v = passerby_speed(cell, est, ROBOT_RADIUS, 0.45, 1.5, 0.35, 0.4)
    assert 0.0 <= v <= 0.4
    if abs(y) < 0.1 and d < 0.4:
        assert v == 0.0


def _disc_ranges(pose: Pose, cx: float, cy: float, r: float) -> np.ndarray:
    """Laser ranges (m) from ``pose`` to a disc of radius ``r`` at ``(cx, cy)``; inf elsewhere."""
    a = pose.theta + LASER_ANGLES
    ux, uy = np.cos(a), np.sin(a)
    dx, dy = cx - pose.x, cy - pose.y
    along = ux * dx + uy * dy
    off2 = dx * dx + dy * dy - along * along
    hit = (along > 0) & (off2 < r * r)
    return np.where(hit, along - np.sqrt(np.maximum(r * r - off2, 0.0)), np.inf)


def test_the_motion_of_someone_walking_across_is_told_from_the_cells_they_came_into():
    m, pose = MotionMap(_WORLD), Pose(2.0, 5.0, 0.0)
    for k in range(11):                       # walking north at 0.8 m/s, 2 m ahead
        t = 0.1 * k
        m.update(_disc_ranges(pose, 4.0, 3.6 + 0.8 * t, 0.25), pose, t)
    xy, at = m.timed(1.0, 1.0)
    position, velocity = mover_motion(xy, at, 1.0)
    assert velocity[1] == pytest.approx(0.8, abs=0.15)
    assert abs(math.degrees(math.atan2(velocity[0], velocity[1]))) < 20.0  # the visible arc
    assert 4.4 < position[1] < 4.4 + 0.25 + 0.1    # now: on them, at their leading side
    assert crossing_ahead(position, velocity, pose, ROBOT_RADIUS, 0.35, 1.5, 2.0)


def test_a_crosser_is_given_way_to_before_its_line_and_not_once_it_has_crossed():
    est, north = Pose(0.0, 0.0, 0.0), np.array([0.0, 0.8])
    assert crossing_ahead(np.array([1.0, -1.2]), north, est, ROBOT_RADIUS, 0.35, 1.5, 2.0)
    assert not crossing_ahead(np.array([1.0, 0.2]), north, est, ROBOT_RADIUS, 0.35, 1.5, 2.0)
    assert not crossing_ahead(np.array([1.0, -3.0]), north, est, ROBOT_RADIUS, 0.35, 1.5, 2.0)
    assert not crossing_ahead(np.array([-0.6, -1.2]), north, est, ROBOT_RADIUS, 0.35, 1.5, 2.0)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(-math.pi, math.pi))
def test_beside_someone_standing_the_robot_can_stop_before_they_could_walk_into_it(gap, side):
    est = Pose(0.0, 0.0, 0.0)
    d = ROBOT_RADIUS + gap
    cell = np.array([[d * abs(math.cos(side)) + 1e-6, d * math.sin(side)]])
    v = standing_speed(cell, est, ROBOT_RADIUS, 0.5, 0.8, 0.2, 0.06, 0.4)
    braking_s = max(gap / 0.8 - 0.2, 0.0)
    assert v <= max(0.5 * braking_s, 0.06) + 1e-5 and 0.06 <= v <= 0.4


@pytest.mark.parametrize("name", ["turn_at_the_flank", "retrace_the_trail"])
def test_people_who_do_not_give_way_walking_at_the_robot_from_close_by_are_not_driven_into(name):
    session = Session(MAP, DATA / f"{name}.toml")
    legs = [run_leg(session, station, max_time_s=900.0) for station in (2, 3, 4)]
    assert all(leg.ok for leg in legs), [leg.events[-3:] for leg in legs]
    assert legs[2].bumper_contacts >= 1                       # they did walk into it ...
    assert [leg.forward_contacts for leg in legs] == [0, 0, 0]  # ... and it was not moving


@pytest.mark.parametrize("name", ["turn_at_the_flank", "retrace_the_trail"])
def test_without_the_walker_watch_the_robot_is_walked_into_while_it_drives(name):
    # what main did before core.movers.walker_speed (people_rude 9410, 1041): the scenarios
    # show the case
    session = Session(MAP, DATA / f"{name}.toml", config=NavConfig(walker_watch=False))
    legs = [run_leg(session, station, max_time_s=900.0) for station in (2, 3, 4)]
    assert legs[2].forward_contacts >= 1


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 2.0), st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3))
def test_near_someone_walking_the_robot_is_all_but_stopped_before_they_could_reach_it(
        gap, bearing):
    d = ROBOT_RADIUS + gap
    point = np.array([[d * math.cos(bearing), d * math.sin(bearing)]])
    v = walker_speed(point, Pose(0.0, 0.0, 0.0), ROBOT_RADIUS, 0.5, 1.0, 0.3, 0.015, 0.4)
    braked = max(v - 0.5 * max(gap / 1.0 - 0.3, 0.0), 0.0)   # when they could be at it
    pressed = (np.abs(BUMPER_BEARING[:5] - bearing) <= math.radians(18.0) + 1e-9).tolist()
    assert 0.015 <= v <= 0.4
    assert toward_speed(tuple(pressed) + (False,) * 5, braked) <= 0.015 + 1e-9


def test_a_contact_counts_as_driving_into_only_on_a_front_bumper_while_driving_forward():
    front, rear = (True,) + (False,) * 9, (False,) * 7 + (True,) + (False,) * 2
    assert driving_into(front, 0.3, 0.3)
    assert driving_into(front, 0.0, 0.1)          # still rolling forward
    assert not driving_into(front, 0.0, 0.0)      # someone walked into a robot that stood
    assert not driving_into(rear, 0.3, 0.3)       # someone walked into its back
    assert not driving_into(front, -0.15, -0.15)  # backing off


# --------------------------------------------------------------------------- the simulator
def test_a_person_who_does_not_give_way_walks_into_a_standing_robot_and_does_not_push_it():
    sim = Simulator(box_world(start=(2000, 5000, 0)), Waypoints(), Scenario.default(), 0)
    sim.add_person(PersonSpec(path=((5.0, 5.0), (0.5, 5.0)), speed=0.8, yields=False))
    frames = run(sim, VelocityCommand(), 60)
    x, _, r = sim.truth().people[0]
    pose = sim.truth().pose
    assert any(any(f.bumpers[:5]) for f in frames)          # it walked into the robot
    assert pose.x == pytest.approx(2.0, abs=PRESS_DEPTH + 0.01)  # and did not push it on
    assert x - pose.x >= r + ROBOT_RADIUS - PRESS_DEPTH - 1e-6


def test_a_person_who_gives_way_keeps_its_distance_from_a_standing_robot():
    sim = Simulator(box_world(start=(2000, 5000, 0)), Waypoints(), Scenario.default(), 0)
    sim.add_person(PersonSpec(path=((5.0, 5.0), (0.5, 5.0)), speed=0.8))
    frames = run(sim, VelocityCommand(), 60)
    assert not any(any(f.bumpers) for f in frames)
    x, _, r = sim.truth().people[0]
    assert x - 2.0 > r + ROBOT_RADIUS + 0.2


def test_yields_is_read_per_person_and_defaults_to_giving_way():
    s = parse_scenario("[[people]]\npath = [[0, 0], [1000, 0]]\nspeed = 1\nyields = false\n"
                       "[[people]]\npath = [[0, 0], [1000, 0]]\nspeed = 1\n", Waypoints())
    assert [p.yields for p in s.people] == [False, True]


@given(st.one_of(st.integers(), st.text(max_size=5), st.floats(allow_nan=False)))
def test_yields_other_than_true_or_false_is_an_error_naming_file_and_key(value):
    text = f"[[people]]\npath = [[0, 0], [1000, 0]]\nspeed = 1\nyields = {value!r}\n"
    text = text.replace("'", '"')
    try:
        parse_scenario(text, Waypoints(), "p.toml")
    except ScenarioError as err:
        msg = str(err)
        assert msg.startswith("p.toml: ")
        assert "`people[0].yields`" in msg or "not valid TOML" in msg
    else:
        raise AssertionError(f"yields = {value!r} was taken")


# --------------------------------------------------------------------------- campaigns
def _people_family(yields: str):
    text = ('name = "p"\nseeds = [1]\ngoto = 2\n[[family]]\nname = "p"\n'
            f'scenario = "nominal"\n[family.people]\ncount = 3\nwhere = [1, 37]\n{yields}')
    return parse_spec(text, FILES, MAP, "p.toml").families[0]


def test_a_people_family_that_does_not_give_way_writes_yields_false_for_everyone():
    for seed in range(3):
        sc = parse_scenario(scenario_text(_people_family("yields = false\n"), seed, FILES),
                            FILES.waypoints)
        assert len(sc.people) == 3 and not any(p.yields for p in sc.people)


def test_a_people_family_by_default_gives_way_and_its_files_stay_as_they_were():
    default = _people_family("")
    assert default.people.yields == 1.0
    text = scenario_text(default, 1, FILES)
    assert "yields" not in text
    assert text == scenario_text(_people_family("yields = true\n"), 1, FILES)


def test_a_fraction_of_people_who_give_way_draws_each_person():
    fam = _people_family("yields = 0.5\n")
    drawn = [p.yields for s in range(8) for p in
             parse_scenario(scenario_text(fam, s, FILES), FILES.waypoints).people]
    assert any(drawn) and not all(drawn)


@pytest.mark.parametrize("value", ["1.5", '"no"', "-0.1"])
def test_a_bad_yields_in_a_campaign_names_the_key(value):
    with pytest.raises(SpecError, match=r"`family\[0\]\.people\.yields`.*fraction 0\.\.1"):
        _people_family(f"yields = {value}\n")


def test_people_who_keep_crossing_the_way_make_the_robot_take_rule_c_after_the_patience():
    session = Session(MAP, DATA / "crossing_forever.toml")
    result = run_leg(session, 4, max_time_s=900.0)
    kinds = _kinds(result)
    stood = [k for k, e in enumerate(result.events) if e["kind"] == "blocked"
             and e["text"].startswith("people keep crossing my way: stood 1")]
    assert stood, result.events[-5:]
    assert "alternative" in kinds[stood[0]:]      # rule c: the way round (or way blocked)
    assert result.forward_contacts == 0


def test_the_way_round_after_the_patience_ran_out_has_its_own_patience():
    session = Session(MAP, DATA / "corridor_pacers.toml")
    legs = [run_leg(session, s, max_time_s=600.0, on_error="skip") for s in (2, 3, 4)]
    texts = [e["text"] for e in legs[2].events]
    assert any(t.startswith("people keep crossing my way") for t in texts)   # it ran out once
    assert legs[2].ok, texts[-6:]
