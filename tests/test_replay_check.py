"""`robias replay --check`: identical on a fresh recording, the first difference otherwise,
exit 2 with a clear message for files it cannot read."""

from __future__ import annotations

import json

import numpy as np
import pytest
from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan
from mcap.writer import Writer
from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.recording import channels as ch
from robias_console.recording.check import check, first_difference, resimulate
from robias_console.recording.reader import read_recording
from robias_console.recording.writer import Recorder
from robias_console.session import Session
from tests.recordinghelpers import rewrite

CYCLES = 250


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "fresh.mcap"
    s = Session()
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(5)
    for _ in range(CYCLES):
        s.step()
    r.close(s.outcomes)
    return path


def run(*args):
    return CliRunner().invoke(app, ["replay", *map(str, args)])


def test_fresh_recording_passes_the_check(fresh):
    result = check(read_recording(fresh))
    assert result.ok and result.cycles == CYCLES


def test_fresh_recording_passes_the_check_from_the_command_line(fresh):
    result = run(fresh, "--check")
    assert result.exit_code == 0, result.output
    assert f"{CYCLES} cycles identical" in result.output


def test_fresh_recording_passes_resimulation(fresh):
    result = resimulate(read_recording(fresh))
    assert result.ok and result.cycles == CYCLES


def test_one_ulp_in_one_velocity_command_is_the_first_difference(fresh, tmp_path):
    state = {}

    def bump(topic, seq, data):
        if topic == ch.TOPIC_OUTPUT and seq == 120:
            d = json.loads(data)
            state["v"] = d["command"]["v"]
            d["command"]["v"] = float(np.nextafter(d["command"]["v"], np.inf))
            return json.dumps(d).encode()
        return data

    bad = rewrite(fresh, tmp_path / "bad.mcap", message=bump)
    result = check(read_recording(bad))
    d = result.difference
    assert (d.cycle, d.channel, d.field) == (120, ch.TOPIC_OUTPUT, "command.v")
    assert d.now == state["v"] and d.recorded == float(np.nextafter(state["v"], np.inf))


def test_the_command_line_reports_the_difference_and_exits_1(fresh, tmp_path):
    def state_changed(topic, seq, data):
        if topic == ch.TOPIC_OUTPUT and seq == 7:
            d = json.loads(data)
            d["state"] = "alternative"
            return json.dumps(d).encode()
        return data

    bad = rewrite(fresh, tmp_path / "bad.mcap", message=state_changed)
    result = run(bad, "--check")
    assert result.exit_code == 1
    assert "cycle 7" in result.output and "/robias/output" in result.output
    assert "state" in result.output and "alternative" in result.output


def test_json_output_carries_the_difference(fresh, tmp_path):
    def event_text(topic, seq, data):
        if topic == ch.TOPIC_EVENT:
            d = json.loads(data)
            d["text"] = "something else"
            return json.dumps(d).encode()
        return data

    first_event_cycle = next(c.cycle for c in read_recording(fresh).cycles if c.output.events)
    bad = rewrite(fresh, tmp_path / "bad.mcap", message=event_text)
    result = run(bad, "--check", "--json")
    assert result.exit_code == 1
    out = json.loads(result.output)
    assert out["identical"] is False
    assert out["difference"]["cycle"] == first_event_cycle
    assert out["difference"]["channel"] == ch.TOPIC_EVENT
    assert out["difference"]["field"] == "[0].text"
    assert out["difference"]["recorded"] == "something else"


def test_json_output_of_an_identical_check(fresh):
    result = run(fresh, "--check", "--json")
    assert result.exit_code == 0
    out = json.loads(result.output)
    assert out["identical"] is True and out["cycles"] == CYCLES and out["difference"] is None


def test_resimulation_finds_an_altered_laser_range(fresh, tmp_path):
    scan = next(c for c in read_recording(fresh).cycles[5:] if c.frame.laser)
    scan_cycle, i = scan.cycle, int(np.flatnonzero(np.isfinite(scan.frame.laser.ranges))[50])

    def one_range(topic, seq, data):
        if topic == ch.TOPIC_LASER and seq == scan_cycle:
            m = LaserScan.FromString(data)
            m.ranges[i] = m.ranges[i] + 0.001
            return m.SerializeToString()
        return data

    bad = rewrite(fresh, tmp_path / "bad.mcap", message=one_range)
    rec = read_recording(bad)
    d = resimulate(rec).difference
    assert (d.cycle, d.channel, d.field) == (scan_cycle, ch.TOPIC_LASER, f"ranges[{i}]")


def test_a_file_that_is_not_mcap_exits_2(tmp_path):
    p = tmp_path / "notes.mcap"
    p.write_text("hello, not a recording\n")
    result = run(p, "--check")
    assert result.exit_code == 2
    assert "not an MCAP file" in result.output


def test_an_empty_file_exits_2(tmp_path):
    p = tmp_path / "empty.mcap"
    p.write_bytes(b"")
    result = run(p, "--check")
    assert result.exit_code == 2 and "not an MCAP file" in result.output


def test_a_missing_file_exits_2(tmp_path):
    result = run(tmp_path / "nope.mcap", "--check")
    assert result.exit_code == 2 and "no such file" in result.output


def test_an_mcap_file_from_another_program_exits_2(tmp_path):
    p = tmp_path / "other.mcap"
    with open(p, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("x", "jsonschema", b"{}")
        cid = w.register_channel("/x", "json", sid)
        w.add_message(cid, 0, b"{}", 0)
        w.finish()
    result = run(p, "--check")
    assert result.exit_code == 2 and "not a RobIAS recording" in result.output


def test_an_unknown_format_version_exits_2(fresh, tmp_path):
    def future(name, d):
        if name == ch.META_SESSION:
            d["format_version"] = "99"
        return d

    p = rewrite(fresh, tmp_path / "future.mcap", metadata=future)
    result = run(p, "--check")
    assert result.exit_code == 2
    assert "format version 99" in result.output


def test_a_command_of_an_unknown_kind_exits_2_naming_it(fresh, tmp_path):
    def teleport(topic, seq, data):
        if topic == ch.TOPIC_COMMAND:
            d = json.loads(data)
            d["kind"] = "teleport"
            return json.dumps(d).encode()
        return data

    p = rewrite(fresh, tmp_path / "teleport.mcap", message=teleport)
    result = run(p, "--check")
    assert result.exit_code == 2
    assert "malformed recording" in result.output and "'teleport'" in result.output


def test_a_truncated_file_exits_2(fresh, tmp_path):
    p = tmp_path / "half.mcap"
    data = fresh.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    result = run(p, "--check")
    assert result.exit_code == 2 and "incomplete" in result.output


def test_info_summarises_duration_channels_map_scenario_and_outcomes(fresh):
    result = CliRunner().invoke(app, ["info", str(fresh), "--json"])
    assert result.exit_code == 0, result.output
    s = json.loads(result.output)
    assert s["complete"] and s["cycles"] == CYCLES
    assert s["duration_s"] == pytest.approx((CYCLES - 1) * 0.1)
    assert s["channels"][ch.TOPIC_FRAME] == {"schema": "robias.SensorFrame", "messages": CYCLES}
    assert s["channels"][ch.TOPIC_LASER]["schema"] == "foxglove.LaserScan"
    assert s["map"]["world"]["lines"] > 100 and s["seed"] is not None
    assert s["commands"] == [{"cycle": 0, "kind": "goto", "args": {"station": 5}}]


def test_first_difference_tells_minus_zero_from_zero():
    assert first_difference({"v": 0.0}, {"v": -0.0}) == ("v", 0.0, -0.0)
    assert first_difference([1, 2], [1, 2, 3]) == ("[2]", "<absent>", 3)


def test_a_recording_started_mid_session_is_refused_with_exit_2(tmp_path):
    s = Session()
    s.goto(5)
    for _ in range(30):
        s.step()
    path = tmp_path / "late.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    for _ in range(30):
        s.step()
    r.close()
    result = run(path, "--check")
    assert result.exit_code == 2
    assert "starts at cycle 30" in result.output


def test_replay_without_options_prints_the_timeline(fresh):
    result = run(fresh)
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert lines[0].startswith("[    0.0 s] operator  goto station=5")
    assert any(" state " in line for line in lines)


def test_resimulation_replays_an_operator_door_command(tmp_path):
    s = Session()
    path = tmp_path / "door.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(2)
    for i in range(80):
        if i == 20:
            s.set_door((16.2, 8.35), False)
        s.step()
    r.close(s.outcomes)
    rec = read_recording(path)
    assert [c.kind for cy in rec.cycles for c in cy.commands] == ["goto", "door"]
    assert rec.cycles[-1].truth.doors[(16.2, 8.35)] is False
    assert resimulate(rec).ok


def test_goto_record_writes_a_recording_that_passes_the_check(tmp_path):
    path = tmp_path / "goto.mcap"
    result = CliRunner().invoke(app, ["goto", "2", "--record", str(path)])
    assert result.exit_code in (0, 1), result.output
    rec = read_recording(path)
    assert rec.complete and rec.outcomes and rec.outcomes[-1].station == 2
    assert check(rec).ok


def test_a_robot_without_ground_truth_records_and_checks(tmp_path):
    """A real robot has no simulator truth: its records carry ``truth=None``."""
    import dataclasses

    s = Session()
    path = tmp_path / "robot.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(lambda rec: r.write(dataclasses.replace(rec, truth=None)))
    s.goto(2)
    for _ in range(60):
        s.step()
    r.close()
    rec = read_recording(path)
    assert all(c.truth is None for c in rec.cycles)
    assert rec.channel_counts[ch.TOPIC_TRUTH] == rec.channel_counts[ch.TOPIC_TRUTH_POSE] == 0
    assert check(rec).ok


def test_reloaded_waypoints_are_redrawn_recorded_and_replayed(tmp_path):
    from core.interpoints import parse_interpoints

    s = Session()
    path = tmp_path / "reload.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.step()
    text = s.meta.interpoints_text + "\n; edited in the console\n"
    s.reload_waypoints(parse_interpoints(text, s.world), text)
    s.goto(2)
    for _ in range(40):
        s.step()
    r.close()
    rec = read_recording(path)
    assert rec.channel_counts[ch.TOPIC_WAYPOINTS] == 2
    cmds = [c for cy in rec.cycles for c in cy.commands]
    assert cmds[0].kind == "waypoints" and cmds[0].args["text"] == text
    assert check(rec).ok
    assert "operator  waypoints text=(" in run(path).output
