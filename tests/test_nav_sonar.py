"""Issue 11, item 1: the sonar no longer inflates small obstacles into walls -- and still keeps
the robot off what only the sonar sees. Each case drives the real simulator through its own
scenario file (tests/data/sonar/, and the shipped obstacles scenario)."""

from __future__ import annotations

from pathlib import Path

from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, scenario

DATA = Path(__file__).parent / "data" / "sonar"


def goto(station: int, path: Path, seed: int):
    return run_leg(Session(MAP, path, seed), station, max_time_s=200.0)


def test_a_chair_on_the_approach_to_station_9_is_driven_around():
    result = goto(9, DATA / "chair_on_approach_9.toml", 11)
    assert result.ok, result.reason                       # was "way blocked" every time


def test_a_chair_beside_station_9_where_the_robot_fits_does_not_block_the_target():
    result = goto(9, DATA / "chair_beside_9.toml", 12)
    assert result.ok, result.reason                       # was "target blocked" every time


def test_station_2_is_reached_past_the_obstacles_of_the_obstacles_scenario():
    result = goto(2, scenario("obstacles"), 2)           # the "goto 2 --seed 2"
    assert result.ok, result.reason


def test_a_box_only_the_sonar_sees_is_driven_around_without_touching_it():
    result = goto(2, DATA / "sonar_only_box.toml", 22)
    assert result.ok, result.reason
    assert result.bumper_contacts == 0


def test_a_chair_just_outside_the_clearance_circle_of_station_5_does_not_block_the_target():
    result = goto(5, DATA / "chair_beyond_station_5.toml", 13)
    assert result.ok, result.reason                       # its laser cell's square reached in
