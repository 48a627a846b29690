"""The session loop: operator commands at cycle boundaries, recorded with their cycle."""

from __future__ import annotations

import pytest

from core.interpoints import parse_interpoints
from robias_console.session import Session, SessionError
from tests.navhelpers import MAP


def test_commands_are_applied_and_recorded_at_the_next_cycle():
    session = Session(MAP)
    session.run_for(0.5)
    session.goto(2)
    rec = session.step()
    assert [(rec.cycle, c.kind, c.args) for c in rec.commands] == [(5, "goto", {"station": 2})]
    assert rec.output.target == 2


def test_the_same_inputs_give_bit_identical_cycles():
    def run():
        s = Session(MAP, MAP / "scenarios" / "people.toml")
        s.goto(4)
        return [(r.frame.odometry, r.output.command, r.output.estimate, r.truth.pose)
                for r in (s.step() for _ in range(300))]

    assert run() == run()


def test_an_obstacle_dropped_by_the_operator_is_in_the_world_and_recorded():
    session = Session(MAP)
    oid = session.add_obstacle(box=(19.0, 9.0, 19.3, 9.3))
    assert oid in session.sim.obstacles
    rec = session.step()
    assert [c.kind for c in rec.commands] == ["obstacle"]
    session.remove_obstacle(oid)
    assert oid not in session.sim.obstacles
    assert [c.kind for c in session.step().commands] == ["remove_obstacle"]


def test_removing_an_unknown_obstacle_is_a_clear_error():
    with pytest.raises(ValueError, match="no obstacle 7"):
        Session(MAP).remove_obstacle(7)


def test_edited_waypoints_load_into_the_idle_navigator_and_change_the_plan():
    session = Session(MAP)
    text = session.meta.interpoints_text.replace("EDGE 34 42 1.0 DOOR 12600 8350 HORIZONTAL\n",
                                                  "")
    session.reload_waypoints(parse_interpoints(text, session.world), text)
    session.goto(9)
    rec = session.step()
    assert [c.kind for c in rec.commands] == ["waypoints", "goto"]
    plan = next(e for e in rec.output.events if e.kind == "plan")
    assert plan.data["sequence"] == [1, 32, 33, 34, 35, 36, 37, 38, 7, 39, 40, 46, 9]


def test_waypoints_are_not_reloaded_while_a_goto_runs():
    session = Session(MAP)
    session.goto(2)
    session.run_for(1.0)
    text = session.meta.interpoints_text
    with pytest.raises(ValueError, match="busy"):
        session.reload_waypoints(parse_interpoints(text, session.world), text)


def test_a_map_folder_without_files_is_a_session_error(tmp_path):
    with pytest.raises(SessionError, match="cannot read"):
        Session(tmp_path)


def test_a_session_with_operator_world_and_waypoint_changes_replays_identically(tmp_path):
    from robias_console.recording.check import check, resimulate
    from robias_console.recording.reader import read_recording
    from robias_console.recording.writer import Recorder

    session = Session(MAP)
    path = tmp_path / "ops.mcap"
    recorder = Recorder(path, session.meta)
    session.add_listener(recorder.write)
    session.run_for(0.5)
    oid = session.add_obstacle(box=(19.0, 9.0, 19.3, 9.3))
    session.run_for(0.5)
    session.remove_obstacle(oid)
    text = session.meta.interpoints_text.replace("EDGE 1 32\n", "EDGE 1 32 1.1\n")
    session.reload_waypoints(parse_interpoints(text, session.world), text)
    session.goto(2)
    session.run_until_outcome(120.0)
    recorder.close(session.outcomes)
    recording = read_recording(path)
    assert check(recording).ok
    assert resimulate(recording).ok
