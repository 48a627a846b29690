"""Every shipped scenario (``maps/ias/scenarios/*.toml``) at every station of the tour.

Each scenario is driven once, as ``robias tour 2 3 4 5 6 7 8 9 10 --scenario NAME
--on-error skip`` drives it: one session from the scenario's start with the scenario's own
seed, an ERROR ends that leg and the tour goes on to the next station (tests/navhelpers.py
caches the tour, so the tests of a scenario share one run). Every leg is then its own test:
it ends as the scenario says it must (``EXPECTED``, written from the scenario file, not from
what the navigator does today), an OK leg ends within issue 11's bar (0.05 m and 3 degrees
of the station's true pose), and no leg touches anything.

A station that fails today is a strict xfail naming what fails (``FAILING``): it fails the
suite as soon as a fix makes it pass, so that the mark is removed with the fix.
"""

from __future__ import annotations

import pytest

from core.events import Reason, Result
from robias_console.legs import LegResult
from tests.navhelpers import SCENARIOS, tour

TOUR = tuple(range(2, 11))
MAX_ERROR_M = 0.05
MAX_HEADING_DEG = 3.0
MAX_PATH_RATIO = 1.3

OK = (Result.OK.value, Reason.REACHED.value)
DOOR_CLOSED = (Result.ERROR.value, Reason.DOOR_CLOSED.value)
WAY_BLOCKED = (Result.ERROR.value, Reason.WAY_BLOCKED.value)
SENSOR_MISSING = (Result.ERROR.value, Reason.SENSOR_MISSING.value)


def _every(end: tuple[str, str]) -> dict[int, tuple[str, str]]:
    return dict.fromkeys(TOUR, end)


EXPECTED: dict[str, dict[int, tuple[str, str]]] = {
    # the map and nothing else
    "nominal": _every(OK),
    # every obstacle leaves at least 1.1 m free beside it (the robot is 0.54 m across)
    "obstacles": _every(OK),
    # people cross the way and leave it again, and give way to the robot
    "people": _every(OK),
    # the only door of PC-Labor 2 is shut: stations 2 and 3 behind it cannot be reached
    "pclabor_door_closed": {2: DOOR_CLOSED, 3: DOOR_CLOSED} | {s: OK for s in range(4, 11)},
    # the east door of Prozesslabor 2 is shut; every station is reached (its west door)
    "prozesslabor_east_door_closed": _every(OK),
    # the corridor is walled off between 33 and 34: everything west of it (Prozesslabor 2,
    # both of whose doors lie west of the wall: stations 4 to 10) cannot be reached
    "corridor_blocked": {2: OK, 3: OK} | {s: WAY_BLOCKED for s in range(4, 11)},
    # an exhibit stands on point 35, the corridor beside it is free: the point is skipped
    "waypoint_occupied": _every(OK),
    # furniture, people, the east door of Prozesslabor 2 shut from 120 s to 300 s (its west
    # door is the alternative), a start 7 cm and 2 degrees off: every station is reached
    "tour_mix": _every(OK),
    # the laser is lost at 30 s, during the first leg (station 2 takes about 45 s): that
    # leg and every later one end "sensor missing" (the robot does not drive blind)
    "laser_lost": _every(SENSOR_MISSING),
    # a table top no sensor sees, across half the corridor just west of the start: only
    # the bumpers find it on the first leg; the robot backs off and goes around
    "table_top": _every(OK),
    # a chair hides the corners station 5 is localized with (from station 4): all reached
    "chair_hides_corner": _every(OK),
    # two boxes between station 8 and point 7, 0.78 m beside the table (from station 8)
    "boxes_before_point_7": _every(OK),
    # a row of boxes across Prozesslabor 2: the way round it first leads away (from 8)
    "detour_leads_away": _every(OK),
}

CONTACTS_EXPECTED = {("table_top", 2)}
"""Legs where a contact is the scenario's point (an obstacle no sensor sees)."""

PATH_CHECKED = ("nominal", "obstacles", "people", "waypoint_occupied", "table_top")
"""Scenarios whose OK legs drive the planned way (nothing closes, nothing walls it off)."""

FAILING: dict[tuple[str, str, int], str] = {}
"""Legs that fail today: (test, scenario, station) -> what fails, e.g.
``("ends", "obstacles", 2): "issue 11: ... way blocked"`` (each a strict xfail). Empty since
the issue 11 fixes were merged (before them: obstacles 2 and tour_mix 10 ended way blocked,
and OK legs at obstacles 7, people 3 and 7, prozesslabor_east_door_closed 7,
waypoint_occupied 4 and tour_mix 7 ended 5.1 to 6.0 cm from the station)."""


KINDS: dict[str, list[tuple[str, int]]] = {}
"""The (scenario, station) pairs each kind of test runs (filled by :func:`_params`)."""


def _params(kind: str, keep=lambda name, station: True) -> list:
    KINDS[kind] = []
    out = []
    for name in EXPECTED:
        for station in TOUR:
            if not keep(name, station):
                continue
            KINDS[kind].append((name, station))
            why = FAILING.get((kind, name, station))
            marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
            out.append(pytest.param(name, station, marks=marks, id=f"{name}-{station}"))
    return out


def leg_of(name: str, station: int) -> LegResult:
    """The leg to ``station`` of scenario ``name``'s tour (fails when it was not driven)."""
    legs, trace = tour(TOUR, name, on_error="skip")
    for leg in legs:
        if leg.station == station:
            return leg
    pytest.fail(f"{name}: the leg to station {station} was not driven ({trace.timeout})")


def test_every_shipped_scenario_states_the_end_of_every_station():
    shipped = sorted(p.stem for p in SCENARIOS.glob("*.toml"))
    assert sorted(EXPECTED) == shipped
    assert all(sorted(ends) == list(TOUR) for ends in EXPECTED.values())


def test_every_known_failure_marks_a_test_that_runs():
    assert [k for k in FAILING if (k[1], k[2]) not in KINDS.get(k[0], [])] == []


@pytest.mark.parametrize(("name", "station"), _params("ends"))
def test_each_leg_of_the_tour_ends_as_the_scenario_says(name, station):
    leg = leg_of(name, station)
    assert (leg.outcome, leg.reason) == EXPECTED[name][station], leg.message


@pytest.mark.parametrize(("name", "station"),
                         _params("precise", lambda n, s: EXPECTED[n][s] == OK))
def test_each_ok_leg_ends_within_5_cm_and_3_degrees_of_the_station(name, station):
    leg = leg_of(name, station)
    assert leg.ok, f"{leg.outcome} ({leg.reason})"
    assert leg.final_error_m <= MAX_ERROR_M
    assert leg.final_heading_error_deg <= MAX_HEADING_DEG


@pytest.mark.parametrize(("name", "station"),
                         _params("contacts", lambda n, s: (n, s) not in CONTACTS_EXPECTED))
def test_each_leg_of_the_tour_touches_nothing(name, station):
    assert leg_of(name, station).bumper_contacts == 0


@pytest.mark.parametrize(("name", "station"), _params(
    "path", lambda n, s: n in PATH_CHECKED and EXPECTED[n][s] == OK))
def test_each_ok_leg_drives_at_most_1_3_times_the_planned_way(name, station):
    leg = leg_of(name, station)
    assert leg.ok, f"{leg.outcome} ({leg.reason})"
    assert leg.path_length_m <= MAX_PATH_RATIO * leg.planned_length_m


def test_the_table_top_is_found_by_the_bumpers_and_gone_around():
    leg = leg_of("table_top", 2)
    assert leg.bumper_contacts >= 1 and any(e["kind"] == "bump" for e in leg.events)
    assert leg.ok


def test_after_the_laser_is_lost_no_leg_drives_on():
    legs, _ = tour(TOUR, "laser_lost", on_error="skip")
    assert 25.0 <= legs[0].sim_time_s <= 40.0  # the first leg stops when the laser goes
    assert all(leg.path_length_m < 0.05 for leg in legs[1:])
