"""Start conditions (thesis /F20/), sensor faults (E.6) and collisions (/F42/)."""

from __future__ import annotations

import math

import pytest

from core.events import NavState, Reason
from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, scenario


def session_with(tmp_path, body: str) -> Session:
    path = tmp_path / "scenario.toml"
    path.write_text('name = "test"\nseed = 3\nstart = 1\n' + body)
    return Session(MAP, path)


def first_fix(session: Session, station: int, cycles: int = 30):
    session.goto(station)
    for _ in range(cycles):
        rec = session.step()
        if rec.output.fix is not None:
            return rec
    return None


def test_start_pose_a_little_off_is_corrected_by_the_first_localization(tmp_path):
    session = session_with(tmp_path, "start_offset = [0, 120, 3.0]\n")
    rec = first_fix(session, 9)
    assert rec is not None and rec.output.fix.point == 1
    est, true = rec.output.estimate, rec.truth.pose
    assert abs(est.y - true.y) < 0.03  # the corridor fixes y ...
    assert abs(math.degrees(est.theta - true.theta)) < 1.0  # ... and the heading


def test_start_pose_a_little_off_still_reaches_the_station(tmp_path):
    session = session_with(tmp_path, "start_offset = [0, 120, 3.0]\n")
    result = run_leg(session, 2, max_time_s=300)
    assert result.ok and result.final_error_m <= 0.10


def test_start_pose_far_off_is_reported_as_lost(tmp_path):
    session = session_with(tmp_path, "start_offset = [0, 800, 25.0]\n")
    result = run_leg(session, 2, max_time_s=60)
    assert result.reason == Reason.LOST.value
    assert result.path_length_m < 0.05  # it did not drive off blind


def test_sensor_missing_at_the_start_is_an_error_before_moving(tmp_path):
    session = session_with(tmp_path, "[faults]\nlaser_off_at = 0.0\n")
    result = run_leg(session, 9, max_time_s=60)
    assert result.reason == Reason.SENSOR_MISSING.value
    assert result.path_length_m < 0.01


def test_laser_lost_on_the_way_stops_the_robot_with_an_error():
    session = Session(MAP, scenario("laser_lost"))
    result = run_leg(session, 5, max_time_s=200)
    assert result.reason == Reason.SENSOR_MISSING.value
    assert 25.0 <= result.sim_time_s <= 40.0
    session.run_for(3.0)
    assert session.navigator.state is NavState.WAIT_RESUME
    assert session.last.output.command.v == 0.0
    assert abs(session.last.frame.velocity[0]) < 0.01  # standing still, not driving blind


@pytest.fixture(scope="module")
def invisible_box_run(tmp_path_factory):
    """An obstacle no sensor sees across half the corridor: only the bumpers find it."""
    path = tmp_path_factory.mktemp("scen") / "invisible.toml"
    path.write_text('name = "invisible box"\nseed = 4\nstart = 1\n'
                    '[[obstacles]]\nbox = [19600, 9300, 19900, 10800]\nvisible_to = []\n')
    session = Session(MAP, path)
    stops = []

    def watch(rec):
        if any(rec.frame.bumpers):
            stops.append(rec.output.command.v)

    session.add_listener(watch)
    result = run_leg(session, 2, max_time_s=300)
    return result, stops


def test_a_bumper_contact_stops_forward_motion_at_once(invisible_box_run):
    result, stops = invisible_box_run
    assert result.bumper_contacts >= 1
    assert stops and all(v <= 0.0 for v in stops)


def test_after_a_contact_the_robot_backs_off_and_goes_around(invisible_box_run):
    result, _ = invisible_box_run
    assert any(e["kind"] == "bump" for e in result.events)
    assert result.ok and result.final_error_m <= 0.10


def test_an_invisible_wall_across_the_corridor_is_reported_as_way_blocked(tmp_path):
    session = session_with(tmp_path, "[[obstacles]]\nbox = [19600, 8400, 19900, 10800]\n"
                                     "visible_to = []\n")
    result = run_leg(session, 2, max_time_s=300)
    assert result.bumper_contacts >= 1
    assert result.reason == Reason.WAY_BLOCKED.value
