"""Scenario files: the IAS set loads; bad files give clear errors (file, key, expectation)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from simhelpers import SCENARIOS, ias

from core.geometry import Pose
from sim.scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from sim.simulator import Simulator

EXPECTED = {"nominal", "obstacles", "people", "pclabor_door_closed",
            "prozesslabor_east_door_closed", "corridor_blocked", "waypoint_occupied", "tour_mix"}


def _parse(text: str) -> Scenario:
    return parse_scenario(text, ias()[1], source="bad.toml")


def test_every_ias_scenario_loads_and_builds_a_simulator():
    world, waypoints = ias()
    names = {p.stem for p in SCENARIOS.glob("*.toml")}
    assert EXPECTED <= names
    for path in sorted(SCENARIOS.glob("*.toml")):
        scenario = load_scenario(path, waypoints)
        sim = Simulator(world, waypoints, scenario, scenario.seed)
        start = scenario.start if isinstance(scenario.start, Pose) else \
            Pose(waypoints.points[scenario.start].x, waypoints.points[scenario.start].y, 0.0)
        assert sim.truth().pose.distance_to(start) < 0.1   # at its start (point 1 for most)


def test_door_scenarios_close_the_named_doors():
    world, waypoints = ias()
    for name, door in (("pclabor_door_closed", (16.2, 8.35)),
                       ("prozesslabor_east_door_closed", (12.6, 8.35))):
        scenario = load_scenario(SCENARIOS / f"{name}.toml", waypoints)
        doors = Simulator(world, waypoints, scenario, 0).truth().doors
        assert [c for c, is_open in doors.items() if not is_open] == [door]


def test_the_full_format_is_read_in_si_units():
    s = _parse("""
name = "all"
seed = 3
start = [1000, 2000, 90]
start_offset = [10, -20, 1.5]
[odometry]
scale_error = 0.02
heading_drift_deg_per_m = 1.0
noise = 0.01
[sensors]
laser_period = 0.3
laser_range_sigma = 10
[[doors]]
at = [1800, 8350]
state = "open"
at_time = 4.0
[[obstacles]]
box = [3000, 4000, 2000, 5000]
visible_to = ["laser"]
sonar_rows = ["high"]
[[people]]
path = [[0, 0], [1000, 0]]
speed = 0.5
loop = true
radius = 300
[faults]
laser_off_at = 30.0
""")
    assert s.name == "all" and s.seed == 3
    assert s.start == Pose(1.0, 2.0, math.pi / 2)
    assert s.start_offset == pytest.approx((0.01, -0.02, math.radians(1.5)))
    assert s.odometry.heading_drift == pytest.approx(math.radians(1.0))
    assert s.sensors.laser_period == pytest.approx(0.3) and s.sensors.laser_range_sigma == 0.01
    assert s.doors[0].at == (1.8, 8.35) and s.doors[0].open and s.doors[0].at_time == 4.0
    ob = s.obstacles[0]
    assert ob.geometry == (2.0, 4.0, 3.0, 5.0) and ob.laser and not ob.sonar
    assert s.people[0].path == ((0.0, 0.0), (1.0, 0.0)) and s.people[0].radius == 0.3
    assert s.faults.laser_off_at == 30.0 and s.faults.sonar_off_at is None


def test_default_scenario_is_nominal():
    s = Scenario.default()
    assert s.start == 1 and not s.doors and not s.obstacles and not s.people


@pytest.mark.parametrize(("text", "key", "expected"), [
    ("colour = 3", "colour", "expected one of"),
    ("[odometry]\nscale = 0.1", "odometry.scale", "expected one of"),
    ("[[obstacles]]\nbox = [1, 2, 3, 4]\nsolid = true", "obstacles[0].solid", "expected one of"),
    ("seed = 1.5", "seed", "a non-negative integer"),
    ('name = 3', "name", "a string"),
    ("start = 99", "start", "a point number of the waypoints"),
    ("start = [1, 2]", "start", "[x_mm, y_mm, theta_deg]"),
    ('[[obstacles]]\nbox = [1, 2, "3", 4]', "obstacles[0].box[2]", "[x1_mm"),
    ("[[obstacles]]\nvisible_to = []", "obstacles[0]", "exactly one of"),
    ('[[obstacles]]\ncircle = [1, 2, 3]\nvisible_to = ["radar"]', "obstacles[0].visible_to[0]",
     '"laser" or "sonar"'),
    ('[[obstacles]]\ncircle = [1, 2, 3]\nsonar_rows = ["middle"]', "obstacles[0].sonar_rows[0]",
     '"low" or "high"'),
    ("[[people]]\npath = [[0, 0]]\nspeed = 1", "people[0].path", "at least two points"),
    ("[[people]]\npath = [[0, 0], [1, 1]]", "people[0].speed", "a walking speed"),
    ("[[people]]\npath = [[0, 0], [1, 1]]\nspeed = -1", "people[0].speed", "0 < speed"),
    ('[[doors]]\nat = [12600, 8350]\nstate = "ajar"', "doors[0].state", '"open" or "closed"'),
    ("[[doors]]\nat = [12600, 8000]", "doors[0].at", "the centre of a DOOR edge"),
    ("[faults]\nlaser_off_at = true", "faults.laser_off_at", "a time >= 0 s"),
    ("[sensors]\nlaser_period = 0.25", "sensors.laser_period", "a multiple of the 0.1 s cycle"),
    ("doors = 3", "doors", "an array of tables"),
])
def test_bad_scenarios_name_file_key_and_expectation(text, key, expected):
    with pytest.raises(ScenarioError) as err:
        _parse(text)
    msg = str(err.value)
    assert msg.startswith("bad.toml: ")
    assert f"`{key}`" in msg and expected in msg


def test_a_door_error_lists_the_known_door_centres():
    with pytest.raises(ScenarioError, match=r"\[16200, 8350\], \[12600, 8350\], \[1800, 8350\]"):
        _parse("[[doors]]\nat = [5000, 5000]")


def test_toml_syntax_errors_name_the_file_and_line():
    with pytest.raises(ScenarioError, match=r"bad.toml: not valid TOML: .*line 2"):
        _parse('name = "x"\nseed = = 3')


def test_an_unreadable_file_is_a_scenario_error(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "missing.toml", ias()[1])


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=120))
def test_any_text_parses_or_gives_a_scenario_error(text):
    try:
        _parse(text)
    except ScenarioError as e:
        assert str(e).startswith("bad.toml: ")


@settings(max_examples=80, deadline=None)
@given(x1=st.integers(0, 37000), y1=st.integers(0, 30000), w=st.integers(1, 3000),
       h=st.integers(1, 3000), rows=st.sets(st.sampled_from(["low", "high"])))
def test_obstacle_boxes_come_back_in_metres(x1, y1, w, h, rows):
    s = _parse(f"[[obstacles]]\nbox = [{x1 + w}, {y1}, {x1}, {y1 + h}]\n"
               f"sonar_rows = {sorted(rows)!r}".replace("'", '"'))
    assert s.obstacles[0].geometry == pytest.approx((x1 / 1e3, y1 / 1e3, (x1 + w) / 1e3,
                                                      (y1 + h) / 1e3))
    assert s.obstacles[0].sonar_rows == frozenset(rows)


def test_a_door_without_a_gap_in_the_world_is_a_scenario_error():
    from simhelpers import box_world

    from core.interpoints import parse_interpoints

    world = box_world(extra="0 5000 10000 5000")  # a wall with no gap at y = 5 m
    waypoints = parse_interpoints("1 5000 4000 90\n32 5000 6000\n"
                                  "EDGE 1 32 1.0 DOOR 5000 5000 HORIZONTAL\n")
    scenario = parse_scenario('[[doors]]\nat = [5000, 5000]\nstate = "closed"\n', waypoints,
                              source="gapless.toml")
    with pytest.raises(ScenarioError, match=r"gapless.toml: .*no gap in a horizontal wall"):
        Simulator(world, waypoints, scenario, 0)
