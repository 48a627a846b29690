"""The tour-guide contract: GoTo and Resume return only when navigation ends, OK or ERROR."""

import math

import pytest

from core import tourguide
from core.events import NavState, Reason, Result
from robias_console.session import Session
from tests.navhelpers import MAP, scenario


def test_goto_returns_ok_only_when_the_station_is_reached():
    session = Session(MAP)
    outcome = tourguide.goto(session, 2)
    assert outcome.result is Result.OK and outcome.reason is Reason.REACHED
    assert session.navigator.state is NavState.DONE
    point, truth = session.waypoints.points[2], session.sim.truth().pose
    assert math.hypot(truth.x - point.x, truth.y - point.y) < 0.1


def test_goto_returns_error_with_reason_and_visitor_message():
    session = Session(MAP, scenario("pclabor_door_closed"))
    outcome = tourguide.goto(session, 2)
    assert outcome.result is Result.ERROR
    assert outcome.reason is Reason.DOOR_CLOSED
    assert outcome.message == "Door closed, please open it"
    assert session.navigator.state is NavState.WAIT_RESUME


def test_resume_false_ends_the_goto_with_aborted():
    session = Session(MAP, scenario("pclabor_door_closed"))
    tourguide.goto(session, 2)
    outcome = tourguide.resume(session, False)
    assert outcome.reason is Reason.ABORTED and outcome.result is Result.ERROR
    assert session.navigator.state is NavState.READY


def test_a_navigation_that_does_not_end_in_time_is_a_timeout():
    session = Session(MAP)
    with pytest.raises(tourguide.NavigationTimeout, match="simulated time"):
        tourguide.goto(session, 6, max_cycles=50)
