"""Navigator.stop(): the operator ends the running navigation, whatever its state."""

from __future__ import annotations

from core.events import NavState, Reason, Result
from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, scenario


def _stop_now(session: Session):
    session.navigator.stop()
    return session.step()


def test_stop_while_driving_ends_with_error_stopped_by_operator_and_halts():
    session = Session(MAP)
    session.goto(5)
    session.run_for(5.0)
    assert session.navigator.state is not NavState.READY
    record = _stop_now(session)
    outcome = record.output.outcome
    assert outcome is not None and outcome.result is Result.ERROR
    assert outcome.reason is Reason.STOPPED and outcome.station == 5
    assert outcome.message == "The operator has stopped me, please wait"
    assert record.output.command.v == 0.0 and record.output.command.w == 0.0
    assert record.output.state is NavState.READY
    session.run_for(1.0)  # let the robot brake
    halted = session.sim.truth().pose
    later = [session.step().output for _ in range(20)]
    assert all(o.command.v == 0.0 and o.command.w == 0.0 for o in later)
    assert session.sim.truth().pose.distance_to(halted) < 1e-3


def test_stop_while_waiting_for_resume_ends_the_navigation():
    session = Session(MAP, scenario("pclabor_door_closed"))
    first = run_leg(session, 2)
    assert first.reason == Reason.DOOR_CLOSED.value
    assert session.navigator.state is NavState.WAIT_RESUME
    record = _stop_now(session)
    assert record.output.outcome.reason is Reason.STOPPED
    assert session.navigator.state is NavState.READY


def test_stop_with_nothing_running_is_refused_without_an_outcome():
    session = Session(MAP)
    record = _stop_now(session)
    assert record.output.outcome is None
    assert [e.kind for e in record.output.events] == ["refused"]


def test_a_goto_after_a_stop_reaches_its_station():
    session = Session(MAP)
    session.goto(5)
    session.run_for(5.0)
    _stop_now(session)
    session.goto(5)
    outcome = session.run_until_outcome(300.0)
    assert outcome is not None and outcome.ok
