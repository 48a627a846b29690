"""A recording survives its process being killed: what was flushed can still be read."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.recording.reader import RecordingError, read_recording
from robias_console.recording.target import partial_path
from robias_console.recording.writer import FLUSH_CYCLES, Recorder
from robias_console.session import Session

CHILD = textwrap.dedent("""
    import sys
    from pathlib import Path
    from robias_console.recording.writer import Recorder
    from robias_console.session import Session

    s = Session()
    r = Recorder(Path(sys.argv[1]), s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(5)
    while True:
        rec = s.step()
        if rec.output.outcome is not None:
            s.resume(False)
            s.goto(5)
        if s.cycle % 50 == 0:
            print(s.cycle, flush=True)
""")


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """A recording whose writer was SIGKILLed after at least 200 cycles: it stays under its
    temporary name ``killed.mcap.partial`` (the rename happens when the recorder closes)."""
    path = tmp_path_factory.mktemp("kill") / "killed.mcap"
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(path)], stdout=subprocess.PIPE,
                            text=True)
    try:
        for line in proc.stdout:
            if int(line) >= 200:
                break
    finally:
        proc.kill()
        proc.wait(timeout=30)
    assert not path.exists()
    return partial_path(path)


@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    path = tmp_path_factory.mktemp("full") / "full.mcap"
    s = Session()
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(5)
    for _ in range(120):
        s.step()
    r.close(s.outcomes)
    return path


def test_killed_recording_reads_up_to_the_last_flushed_chunk(killed):
    rec = read_recording(killed)
    assert not rec.complete
    assert "truncated" in rec.problem or "not closed" in rec.problem
    assert len(rec.cycles) >= 200
    assert [c.cycle for c in rec.cycles] == list(range(len(rec.cycles)))


def test_info_says_incomplete_instead_of_failing(killed):
    result = CliRunner().invoke(app, ["info", str(killed)])
    assert result.exit_code == 0, result.output
    assert "INCOMPLETE" in result.output


def test_replay_check_refuses_a_truncated_file_with_exit_2(killed):
    result = CliRunner().invoke(app, ["replay", str(killed), "--check"])
    assert result.exit_code == 2
    assert "incomplete" in result.output


def test_replay_check_partial_checks_what_is_left(killed):
    result = CliRunner().invoke(app, ["replay", str(killed), "--check", "--partial"])
    assert result.exit_code == 0, result.output
    assert "identical" in result.output


def test_a_kill_loses_at_most_the_flush_interval(tmp_path):
    s = Session()
    path = tmp_path / "open.mcap"
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(5)
    for _ in range(3 * FLUSH_CYCLES + 7):
        s.step()
    # Not closed: read what the OS has right now, as after a kill.
    rec = read_recording(r.partial_path)
    assert not rec.complete
    assert len(rec.cycles) == 3 * FLUSH_CYCLES
    r.close()


def test_a_file_cut_anywhere_reads_as_a_prefix_of_the_whole(complete, tmp_path):
    data = complete.read_bytes()
    whole = read_recording(complete)
    previous, seen = -1, set()
    session_record_end = data.find(b"robias.session") + 512
    for cut in range(0, len(data), max(1, len(data) // 40)):
        part = tmp_path / f"cut{cut}.mcap"
        part.write_bytes(data[:cut])
        try:
            rec = read_recording(part)
        except RecordingError as exc:
            # only a file cut before its session record is refused
            assert cut < session_record_end, f"cut at {cut}: {exc}"
            continue
        # a cut in the summary leaves the data section whole: read whole, but said damaged
        assert not rec.complete or rec.damage is not None, f"cut at {cut}"
        assert len(rec.cycles) >= previous
        previous = len(rec.cycles)
        seen.add(previous)
        for got, want in zip(rec.stored, whole.stored, strict=False):
            assert got == want
    assert any(0 < n < len(whole.cycles) for n in seen)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    path = tmp_path_factory.mktemp("small") / "small.mcap"
    s = Session()
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(2)
    for _ in range(30):
        s.step()
    r.close(s.outcomes)
    return path.read_bytes()


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_damaged_bytes_give_a_message_never_a_traceback(small, tmp_path, data):
    blob = bytearray(small)
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(blob) - 1))
        blob[i] = data.draw(st.integers(0, 255))
    path = tmp_path / "damaged.mcap"
    path.write_bytes(bytes(blob))
    try:
        read_recording(path)
    except RecordingError:
        pass
    result = CliRunner().invoke(app, ["replay", str(path), "--check"])
    assert result.exit_code in (0, 1, 2), result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    info = CliRunner().invoke(app, ["info", str(path)])
    assert info.exit_code in (0, 2) and (info.exception is None
                                         or isinstance(info.exception, SystemExit))
