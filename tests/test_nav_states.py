"""The navigator's states (Fig. 10): every one is reached in the shipped scenarios (waiting:
in a passer-by scenario of ``tests/data/passersby/``), and the
recordings made of them show it -- rest states in ``NavOutput.state``, every change of state
as a ``state`` event from/to.

The runs are recorded with the real recorder to a temporary file and read back with the real
reader (short runs: the whole module takes seconds).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from core.events import NavState
from core.navigator import HANDLERS
from robias_console.recording.reader import read_recording
from robias_console.recording.writer import Recorder
from robias_console.session import Session
from tests.navhelpers import MAP, scenario


def _recorded(folder, name: str, scenario_name: str | Path, script) -> list:
    session = Session(MAP, scenario_name if isinstance(scenario_name, Path)
                      else scenario(scenario_name))
    path = folder / f"{name}.mcap"
    recorder = Recorder(path, session.meta, world=session.world, waypoints=session.waypoints)
    session.add_listener(recorder.write)
    try:
        script(session)
    finally:
        recorder.close(session.outcomes)
    return read_recording(path).cycles


def _nominal(s: Session) -> None:
    s.step()                                    # one cycle at rest before the GoTo
    s.goto(2)
    assert s.run_until_outcome(120.0).ok
    s.run_for(0.5)


def _door_closed(s: Session) -> None:
    s.goto(2)
    assert s.run_until_outcome(120.0).reason.value == "door closed"
    s.resume(False)
    s.run_for(0.5)


def _blocked_resume(s: Session) -> None:
    s.goto(7)
    assert s.run_until_outcome(120.0).reason.value == "way blocked"
    s.resume(True)                              # the boxes are still there
    assert s.run_until_outcome(120.0).reason.value == "way blocked"


def _table_top(s: Session) -> None:
    s.goto(2)
    assert s.run_until_outcome(300.0).ok


def _passerby(s: Session) -> None:
    s.goto(2)
    assert s.run_until_outcome(300.0).ok


PASSERBY = Path(__file__).parent / "data" / "passersby" / "pause_at_33.toml"
RUNS = {"nominal": ("nominal", _nominal),
        "passerby": (PASSERBY, _passerby),
        "door_closed": ("pclabor_door_closed", _door_closed),
        "blocked_resume": ("corridor_blocked", _blocked_resume),
        "table_top": ("table_top", _table_top)}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    folder = tmp_path_factory.mktemp("states")
    return {name: _recorded(folder, name, scen, script)
            for name, (scen, script) in RUNS.items()}


def _state_events(cycle) -> list[tuple[str, str]]:
    return [(e.data["from"], e.data["to"]) for e in cycle.output.events if e.kind == "state"]


def test_every_state_a_cycle_can_start_in_has_a_handler():
    assert set(HANDLERS) == {s for s in NavState if not s.instant}


def test_every_state_appears_in_the_recordings_of_the_shipped_scenarios(recorded):
    seen = set()
    for cycles in recorded.values():
        for c in cycles:
            seen.add(c.output.state.value)
            seen.update(v for change in _state_events(c) for v in change)
    assert seen == {s.value for s in NavState}


def test_every_rest_state_is_the_reported_state_of_some_recorded_cycle(recorded):
    reported = {c.output.state for cycles in recorded.values() for c in cycles}
    assert reported == {s for s in NavState if not s.instant}


def test_state_events_lead_from_the_last_reported_state_to_this_one(recorded):
    for name, cycles in recorded.items():
        state = NavState.READY.value
        for c in cycles:
            for a, b in _state_events(c):
                assert a == state and a != b, (name, c.cycle, a, b)
                state = b
            assert state == c.output.state.value, (name, c.cycle)


def test_a_goto_passes_planning_within_its_first_cycle(recorded):
    first = next(c for c in recorded["nominal"] if c.commands)
    assert ("ready", "planning") in _state_events(first)
    assert first.output.state is NavState.LOCALIZING     # the start fix


def test_a_closed_door_is_found_facing_it_and_leads_to_an_alternative(recorded):
    changes = [ch for c in recorded["door_closed"] for ch in _state_events(c)]
    assert changes.index(("facing_door", "checking_door")) < \
        changes.index(("checking_door", "alternative"))


def test_resume_after_a_blocked_way_plans_again(recorded):
    changes = [ch for c in recorded["blocked_resume"] for ch in _state_events(c)]
    assert ("wait_resume", "planning") in changes


def test_a_bumper_contact_backs_off_and_then_follows_again(recorded):
    states = [c.output.state for c in recorded["table_top"]]
    k = states.index(NavState.BACKING_OFF)
    backing = Counter(states)[NavState.BACKING_OFF]
    assert backing >= 10                                  # backoff_s = 1.2 s
    assert NavState.FOLLOWING in states[k:]


def test_a_reached_station_is_done_and_an_aborted_goto_ready(recorded):
    assert recorded["nominal"][-1].output.state is NavState.DONE
    assert recorded["door_closed"][-1].output.state is NavState.READY
