"""The one cycle record: typed commands with their source, and a session made again from its
metadata (what the replay check runs)."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import given
from hypothesis import strategies as st
from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.record import (
    AddObstacle,
    GoTo,
    LoadWaypoints,
    RemoveObstacle,
    Resume,
    SetDoor,
    Stop,
    command_from_message,
)
from robias_console.recording import codec
from robias_console.recording.golden import RECORDINGS
from robias_console.recording.reader import read_recording
from robias_console.recording.writer import Recorder
from robias_console.session import Session, SessionError
from tests.navhelpers import MAP

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
sources = st.sampled_from(["operator", "guide"]) | st.text(min_size=1, max_size=8)
commands = st.one_of(
    st.builds(GoTo, st.integers(-5, 99), source=sources),
    st.builds(Resume, st.booleans(), source=sources),
    st.builds(Stop, source=sources),
    st.builds(SetDoor, finite, finite, st.booleans(), source=sources),
    st.builds(AddObstacle, box=st.tuples(finite, finite, finite, finite),
              visible_to=st.sampled_from([(), ("laser",), ("sonar",), ("laser", "sonar")]),
              name=st.text(max_size=8), source=sources),
    st.builds(AddObstacle, circle=st.tuples(finite, finite, finite), name=st.text(max_size=8),
              source=sources),
    st.builds(RemoveObstacle, st.integers(0, 10**6), source=sources),
    st.builds(LoadWaypoints, st.text(max_size=40), source=sources),
)
json_values = st.recursive(st.none() | st.booleans() | st.integers() | finite | st.text(max_size=5),
                           lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(st.text(max_size=6), inner, max_size=4),
                           max_leaves=10)


@given(commands)
def test_a_recorded_command_reads_back_as_the_same_typed_command(cmd):
    data = codec.message_bytes(codec.encode_command(7, cmd))
    assert codec.decode_command(codec.loads_message(data)) == cmd


@given(st.sampled_from(["goto", "resume", "stop", "door", "obstacle", "remove_obstacle",
                        "waypoints"]),
       st.dictionaries(st.sampled_from(["station", "proceed", "x", "y", "open", "box", "circle",
                                        "visible_to", "name", "id", "text"]), json_values,
                       max_size=5))
def test_command_arguments_of_any_shape_give_a_command_or_a_value_error(kind, args):
    try:
        cmd = command_from_message(kind, args)
    except ValueError as exc:
        assert kind in str(exc) or "obstacle" in str(exc)
    else:
        assert cmd.kind == kind


def test_an_unknown_command_kind_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown command kind 'teleport'; expected one of goto"):
        command_from_message("teleport", {})


def test_an_obstacle_needs_exactly_one_shape():
    with pytest.raises(ValueError, match="exactly one of box"):
        AddObstacle(box=(0.0, 0.0, 1.0, 1.0), circle=(0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="exactly one of box"):
        AddObstacle()


def test_commands_of_recordings_made_before_sources_read_as_operator_commands():
    rec = read_recording(RECORDINGS / "way_blocked_resume.mcap")
    cmds = [c for cy in rec.cycles for c in cy.commands]
    assert [type(c) for c in cmds] == [GoTo, RemoveObstacle, Resume]
    assert {c.source for c in cmds} == {"operator"}


def test_a_stop_from_the_guide_is_recorded_and_replays_identically(tmp_path):
    from robias_console.recording.check import check

    s = Session(MAP)
    path = tmp_path / "stop.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(5)
    s.run_for(3.0)
    s.stop(source="guide")
    stopped = s.step()
    s.run_for(0.5)
    r.close(s.outcomes)
    assert stopped.output.outcome.reason.value == "stopped by operator"
    rec = read_recording(path)
    assert [c for c in rec.cycles[stopped.cycle].commands] == [Stop(source="guide")]
    assert check(rec).ok


def test_the_timeline_names_who_sent_each_command(tmp_path):
    s = Session(MAP)
    path = tmp_path / "guide.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(2, source="guide")
    s.step()
    s.resume(False)
    s.step()
    r.close()
    lines = CliRunner().invoke(app, ["replay", str(path)]).output.splitlines()
    assert lines[0] == "[    0.0 s] guide     goto station=2"
    assert "[    0.1 s] operator  resume proceed=False" in lines


def _exact(rec) -> bytes:
    """A cycle record's frame, commands, outputs and truth as the recording's bytes."""
    parts = [codec.encode_frame(rec.frame), codec.encode_outputs(rec.cycle, rec.output),
             [codec.encode_command(rec.cycle, c) for c in rec.commands],
             codec.encode_truth(rec.truth), [float(r) for r in rec.frame.laser.ranges]
             if rec.frame.laser is not None else None]
    return b"|".join(codec.message_bytes({"p": p}) for p in parts)


def test_a_session_made_from_its_metadata_runs_bit_identically():
    first = Session(MAP, MAP / "scenarios" / "people.toml")
    first.goto(4)
    original = [first.step() for _ in range(120)]
    again = Session.from_meta(first.meta)
    again.goto(4)
    assert [_exact(again.step()) for _ in range(120)] == [_exact(r) for r in original]


def test_a_session_without_a_simulator_steps_the_frames_it_is_handed():
    first = Session(MAP)
    first.goto(2)
    original = [first.step() for _ in range(40)]
    again = Session.from_meta(first.meta, simulate=False)
    again.goto(2)
    outputs = [again.step(r.frame).output for r in original]
    assert again.sim is None and again.truth() is None
    assert [codec.encode_outputs(i, o) for i, o in enumerate(outputs)] == \
        [codec.encode_outputs(r.cycle, r.output) for r in original]


def test_a_session_without_a_simulator_refuses_to_step_without_a_frame():
    s = Session.from_meta(Session(MAP).meta, simulate=False)
    with pytest.raises(ValueError, match="no simulator: hand step"):
        s.step()


def test_metadata_whose_world_no_longer_parses_is_a_session_error_with_the_line():
    broken = dataclasses.replace(Session(MAP).meta, world_text="width 1000\nheight 1000\n0 0 x 5\n")
    with pytest.raises(SessionError, match=r"recorded world.wld no longer parses: world.wld:3:5:"):
        Session.from_meta(broken)
