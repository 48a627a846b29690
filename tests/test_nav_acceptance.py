"""The thesis' test specification (3.5, English 2983-3140), automated on the IAS floor.

Each scenario leg runs once (tests/navhelpers.py caches it) and several tests read it.
Every station of every shipped scenario, in a whole tour, is tests/test_shipped_scenarios.py.
"""

from __future__ import annotations

import pytest

from core.events import Reason
from core.navigator import NavConfig
from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, event_kinds, leg, scenario, sequences, tour

STATIONS = list(range(2, 11))
SEEDS = (1, 2)


# 4.1 GoTo --------------------------------------------------------------------------------
def test_goto_plans_the_printed_sequence_and_starts_towards_it():
    session = Session(MAP)
    session.goto(9)
    records = [session.step() for _ in range(40)]
    plans = [e for r in records for e in r.output.events if e.kind == "plan"]
    assert plans and plans[0].data["sequence"] == [1, 32, 33, 34, 42, 41, 40, 46, 9]
    start, now = records[0].truth.pose, records[-1].truth.pose
    assert now.x < start.x - 0.5  # towards 32, west along the corridor


# 4.2 Nominal ------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("station", STATIONS)
def test_nominal_goto_reaches_the_station(station, seed):
    result, _ = leg(station, "nominal", seed)
    assert result.ok, result.events[-5:]


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("station", STATIONS)
def test_nominal_goto_touches_nothing(station, seed):
    result, _ = leg(station, "nominal", seed)
    assert result.bumper_contacts == 0


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("station", STATIONS)
def test_nominal_final_pose_is_within_10_cm_and_5_degrees(station, seed):
    result, _ = leg(station, "nominal", seed)
    assert result.final_error_m <= 0.10
    assert result.final_heading_error_deg <= 5.0


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("station", STATIONS)
def test_nominal_path_is_at_most_1_3_times_the_plan(station, seed):
    result, _ = leg(station, "nominal", seed)
    assert result.path_length_m <= 1.3 * result.planned_length_m


@pytest.mark.parametrize("station", STATIONS)
def test_nominal_goto_localizes_on_the_way(station):
    result, _ = leg(station, "nominal", SEEDS[0])
    assert result.localizations["count"] >= 2


# 4.3 Fixed obstacles, 4.4 People crossing: every station of `obstacles` and `people`, in
# a whole tour each, is in tests/test_shipped_scenarios.py.


# 4.5 Closed doors ---------------------------------------------------------------------------
def test_pc_labor_door_closed_is_an_error_door_closed():
    result, _ = leg(2, "pclabor_door_closed")
    assert result.outcome == "ERROR"
    assert result.reason == Reason.DOOR_CLOSED.value
    assert result.message == "Door closed, please open it"


def test_prozesslabor_east_door_closed_is_detected_and_the_west_door_taken():
    result, _ = leg(10, "prozesslabor_east_door_closed")
    assert "doorclosed" in event_kinds(result)
    assert result.ok, result.events[-5:]
    assert any(38 in s and 37 in s for s in sequences(result)[1:])


# 4.6 Way blocked ----------------------------------------------------------------------------
def test_fully_blocked_corridor_is_an_error_way_blocked():
    result, _ = leg(9, "corridor_blocked")
    assert result.outcome == "ERROR"
    assert result.reason == Reason.WAY_BLOCKED.value
    assert "alternative" in event_kinds(result)


def test_obstacle_on_a_non_critical_waypoint_is_skipped():
    result, _ = leg(4, "waypoint_occupied")
    assert result.ok, result.events[-5:]
    assert any("skip the occupied point" in e["text"] for e in result.events)


# 4.7 Resume ---------------------------------------------------------------------------------
def test_resume_true_after_the_door_opens_reaches_the_target():
    session = Session(MAP, scenario("pclabor_door_closed"))
    first = run_leg(session, 2)
    assert first.reason == Reason.DOOR_CLOSED.value
    session.set_door((16.2, 8.35), True)
    session.resume(True)
    outcome = session.run_until_outcome(300.0)
    assert outcome is not None and outcome.ok


def test_resume_false_ends_without_reaching_the_target():
    session = Session(MAP, scenario("pclabor_door_closed"))
    run_leg(session, 2)
    session.resume(False)
    outcome = session.run_until_outcome(30.0)
    assert outcome.reason is Reason.ABORTED
    truth = session.sim.truth().pose
    point = session.waypoints.points[2]
    assert abs(truth.y - point.y) > 1.0  # still in the corridor, not at the station


def test_invalid_target_is_an_immediate_error():
    session = Session(MAP)
    session.goto(99)
    record = session.step()
    assert record.output.outcome is not None
    assert record.output.outcome.reason is Reason.INVALID_TARGET


def test_config_travels_in_a_dict():
    c = NavConfig(reach_radius=0.7)
    assert NavConfig.from_dict(c.to_dict()) == c


# 4.8 A whole tour: `tour_mix`, every station, is in tests/test_shipped_scenarios.py.
TOUR = tuple(range(2, 11))


# Localization matters ---------------------------------------------------------------------
def test_with_localization_the_estimate_stays_within_15_cm_during_a_whole_tour():
    _, trace = tour(TOUR, "nominal", on_error="skip")  # shared with test_shipped_scenarios
    assert max(trace.estimate_errors) <= 0.15


def test_without_localization_the_same_tour_drifts_beyond_half_a_metre():
    _, trace = tour(TOUR, "nominal", localization=False)
    assert max(trace.estimate_errors) > 0.5
