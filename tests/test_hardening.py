"""Hostile inputs are clear errors, signals leave complete recordings, no file is destroyed.

One test (or a few) per numbered point of issue 13, each against its own file in
``tests/data/hardening/``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from mcap.writer import Writer
from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.recording import channels as ch
from robias_console.recording.integrity import check_integrity
from robias_console.recording.reader import RecordingError, read_recording
from robias_console.recording.target import partial_path
from robias_console.recording.writer import Recorder
from robias_console.session import Session
from robias_console.textfile import FileProblem, read_text

DATA = Path(__file__).parent / "data" / "hardening"
IAS = Path(__file__).resolve().parent.parent / "maps" / "ias"
GOLDEN = Path(__file__).resolve().parent.parent / "recordings" / "nominal_leg.mcap"
CHILD = [sys.executable, "-c", "from robias_console.cli import main; main()"]


def run(*args: str):
    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    assert "Traceback" not in result.output
    return result


@pytest.fixture
def map_copy(tmp_path):
    """A copy of the IAS map folder the test may write into."""
    dst = tmp_path / "M"
    shutil.copytree(IAS, dst)
    return dst


# -- 1. a recording never destroys a file --------------------------------------------------

def test_record_onto_the_world_file_is_refused_and_the_world_kept(map_copy):
    before = (map_copy / "Ias.wld").read_bytes()
    r = run("goto", "2", "--map", map_copy, "--record", map_copy / "Ias.wld", "--force")
    assert r.exit_code == 2
    assert "a file of the map" in r.output
    assert (map_copy / "Ias.wld").read_bytes() == before
    assert not list(map_copy.glob("*.partial"))


def test_record_onto_the_scenario_it_runs_is_refused(tmp_path):
    scenario = tmp_path / "s.toml"
    shutil.copy(DATA / "signal_tour.toml", scenario)
    r = run("goto", "2", "--scenario", scenario, "--record", scenario, "--force")
    assert r.exit_code == 2
    assert scenario.read_bytes() == (DATA / "signal_tour.toml").read_bytes()


def test_record_onto_an_existing_file_needs_force(tmp_path):
    notes = tmp_path / "notes.txt"
    shutil.copy(DATA / "user_notes.txt", notes)
    r = run("goto", "2", "--record", notes)
    assert r.exit_code == 2
    assert "--force" in r.output
    assert notes.read_bytes() == (DATA / "user_notes.txt").read_bytes()
    r = run("goto", "2", "--record", notes, "--force")
    assert r.exit_code == 0, r.output
    assert read_recording(notes).complete


def test_a_recording_is_written_under_a_temporary_name_until_closed(tmp_path):
    target = tmp_path / "run.mcap"
    s = Session()
    rec = Recorder(target, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(rec.write)
    s.run_for(0.5)
    assert not target.exists() and rec.partial_path == partial_path(target)
    rec.close()
    assert target.exists() and not rec.partial_path.exists()


def test_a_run_killed_with_force_keeps_the_old_file(tmp_path):
    notes = tmp_path / "notes.txt"
    shutil.copy(DATA / "user_notes.txt", notes)
    proc = subprocess.Popen([*CHILD, "tour", "2", "3", "4", "--record", str(notes), "--force"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not partial_path(notes).exists() and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        proc.kill()
        proc.wait(timeout=30)
    assert notes.read_bytes() == (DATA / "user_notes.txt").read_bytes()
    assert partial_path(notes).exists()


def test_a_stale_partial_file_is_not_overwritten(tmp_path):
    target = tmp_path / "run.mcap"
    partial_path(target).write_bytes(b"an earlier unfinished recording")
    s = Session()
    rec = Recorder(target, s.meta)
    assert rec.partial_path == partial_path(target, 2)
    rec.close()
    assert partial_path(target).read_bytes() == b"an earlier unfinished recording"


# -- 2. integers of more than 4,300 digits ------------------------------------------------

@pytest.mark.parametrize(("command", "code"), [
    (["validate"], 1), (["plan", "1", "2"], 1), (["goto", "2"], 2),
    (["map"], 0),  # documented: waypoint errors still leave a useful map of the walls
])
def test_a_5000_digit_point_number_is_an_error_not_a_traceback(command, code):
    folder = DATA / "huge_int_map"
    args = [*command, folder / "interpoints.txt"] if command == ["validate"] else \
        [*command, "--map", folder]
    r = run(*args)
    assert r.exit_code == code
    if command == ["validate"]:
        assert "E216" in r.output and "more than 9 digits" in r.output


# -- 3. FIFOs, devices, huge files ---------------------------------------------------------

def _with_timeout(fn, seconds: float, fifo: Path | None = None):
    """``fn()`` in a thread; fails the test if it does not return within ``seconds``."""
    box: dict = {}
    t = threading.Thread(target=lambda: box.setdefault("r", fn()), daemon=True)
    t.start()
    t.join(seconds)
    if t.is_alive() and fifo is not None:  # release a reader blocked on the FIFO
        fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
        os.close(fd)
        t.join(5)
    assert "r" in box, f"still running after {seconds} s"
    return box["r"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_as_scenario_map_or_waypoint_file_is_an_error_at_once(tmp_path, map_copy):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    r = _with_timeout(lambda: run("goto", "2", "--scenario", fifo), 20, fifo)
    assert r.exit_code == 2 and "FIFO" in r.output
    (map_copy / "interpoints.txt").unlink()
    os.mkfifo(map_copy / "interpoints.txt")
    for args in (["plan", "1", "2", "--map", map_copy], ["validate", "--map", map_copy]):
        r = _with_timeout(lambda a=args: run(*a), 20, map_copy / "interpoints.txt")
        assert r.exit_code == 2 and "FIFO" in r.output


def test_dev_zero_as_a_scenario_is_refused_before_reading():
    r = run("goto", "2", "--scenario", "/dev/zero")
    assert r.exit_code == 2
    assert "character device" in r.output


def test_a_10_mb_map_file_is_refused_with_the_limit(map_copy):
    with open(map_copy / "Ias.wld", "ab") as f:
        f.truncate(10_000_000)
    with pytest.raises(FileProblem, match=r"10.0 MB; .* at most 1.0 MB"):
        read_text(map_copy / "Ias.wld")
    assert run("plan", "1", "2", "--map", map_copy).exit_code == 2


# -- 4. options: finite, in range; --max-time bounds the whole leg ------------------------

@pytest.mark.parametrize("args", [
    ["goto", "2", "--max-time", "inf"], ["goto", "2", "--max-time", "1e308"],
    ["goto", "2", "--max-time", "nan"], ["tour", "2", "--resume-after", "inf"],
    ["tour", "2", "--max-resumes", "1000000000"], ["goto", "2", "--seed", "9" * 30],
])
def test_out_of_range_options_are_usage_errors(args):
    r = run(*args)
    assert r.exit_code == 2
    assert "Invalid value" in r.output


def test_max_time_bounds_a_leg_that_resumes():
    r = run("tour", "5", "--scenario", DATA / "resume_forever.toml", "--on-error", "resume",
            "--resume-after", "1", "--max-resumes", "1000", "--max-time", "60")
    assert r.exit_code == 1
    assert "did not end within 60 s" in r.output


# -- 5. scenarios that cannot be ------------------------------------------------------------

@pytest.mark.parametrize(("name", "key"), [
    ("laser_period_huge", "sensors.laser_period"), ("deep_nesting", "line 1: `x`"),
    ("start_in_wall", "overlaps a wall"), ("start_outside", "outside the world"),
    ("obstacle_over_start", "covers the robot"), ("obstacle_covers_world", "inside the world"),
    ("coords_1e308", "obstacles[0].circle[0]"),
])
def test_impossible_scenarios_are_exit_2_with_file_and_key(name, key):
    path = DATA / f"{name}.toml"
    proc = subprocess.run([*CHILD, "goto", "2", "--scenario", str(path)], capture_output=True,
                          text=True, timeout=120) if name == "coords_1e308" else None
    if proc is not None:  # a real process: numpy warnings would show on its stderr
        assert proc.returncode == 2
        assert "Warning" not in proc.stderr and "Traceback" not in proc.stderr
        output = proc.stderr
    else:
        r = run("goto", "2", "--scenario", path)
        assert r.exit_code == 2
        output = r.output
    assert str(path) in output and key in output


# -- 6. signals --------------------------------------------------------------------------

@pytest.mark.parametrize("sig", ["SIGTERM", "SIGHUP"])
def test_a_signal_during_tour_record_leaves_a_complete_recording(tmp_path, sig):
    import signal

    out = tmp_path / "tour.mcap"
    proc = subprocess.Popen([*CHILD, "tour", "2", "3", "4", "5", "--scenario",
                             str(DATA / "signal_tour.toml"), "--record", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        part = partial_path(out)
        while (not part.exists() or part.stat().st_size < 100_000) and \
                time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(getattr(signal, sig))
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 128 + getattr(signal, sig), err
    assert f"interrupted by {sig}" in err
    rec = read_recording(out)
    assert rec.complete and len(rec.cycles) > 0
    assert run("replay", out, "--check").exit_code == 0


CONSOLE_CHILD = """
import sys
from pathlib import Path
from robias_console.session import Session
from robias_console.signals import run_app
from robias_console.tui.app import ConsoleApp
app = ConsoleApp(Session(), record_path=Path(sys.argv[1]))
print("stopped by", run_app(app, headless=True), flush=True)
"""


def test_sigterm_in_the_console_closes_its_recording(tmp_path):
    import signal

    out = tmp_path / "console.mcap"
    proc = subprocess.Popen([sys.executable, "-c", CONSOLE_CHILD, str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        part = partial_path(out)
        while (not part.exists() or part.stat().st_size < 40_000) and \
                time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(signal.SIGTERM)
        stdout, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert f"stopped by {int(signal.SIGTERM)}" in stdout, err
    assert read_recording(out).complete


# -- 7. damage after the data section ------------------------------------------------------

@pytest.fixture(scope="module")
def golden_bytes():
    return GOLDEN.read_bytes()


def _damaged(tmp_path, data: bytes) -> Path:
    p = tmp_path / "damaged.mcap"
    p.write_bytes(data)
    return p


def test_a_bit_flip_in_the_summary_is_reported_and_the_data_replays(tmp_path, golden_bytes):
    i = check_integrity(GOLDEN)
    blob = bytearray(golden_bytes)
    blob[(i.data_end + len(blob)) // 2] ^= 0x10
    p = _damaged(tmp_path, bytes(blob))
    assert "summary section" in check_integrity(p).damage
    r = run("info", p)
    assert r.exit_code == 0 and "DAMAGED" in r.output
    rec = read_recording(p)
    assert rec.complete and len(rec.cycles) == len(read_recording(GOLDEN).cycles)
    assert run("replay", p, "--check").exit_code == 0


def test_junk_appended_and_a_doubled_file_are_reported(tmp_path, golden_bytes):
    assert "junk" in read_recording(_damaged(tmp_path, golden_bytes + b"junk")).damage
    doubled = read_recording(_damaged(tmp_path, golden_bytes * 2))
    assert "doubled" in doubled.damage


def test_a_flip_in_the_data_section_makes_the_recording_incomplete(tmp_path, golden_bytes):
    blob = bytearray(golden_bytes)
    # the end record (outcomes) lies after the last chunk, outside any chunk CRC
    at = golden_bytes.find(b"robias.end") + 40
    blob[at] ^= 0x01
    p = _damaged(tmp_path, bytes(blob))
    rec = read_recording(p)
    assert not rec.complete and "the data section" in rec.problem
    r = run("replay", p, "--check")
    assert r.exit_code == 2 and "incomplete" in r.output


# -- 8. what a file really is ----------------------------------------------------------------

@pytest.fixture(scope="module")
def no_cycle(tmp_path_factory):
    path = tmp_path_factory.mktemp("empty") / "empty.mcap"
    s = Session()
    Recorder(path, s.meta).close()
    return path


def test_console_replay_of_a_recording_without_a_cycle_is_exit_2(no_cycle):
    r = run("console", "--replay", no_cycle)
    assert r.exit_code == 2 and "no complete cycle" in r.output
    assert run("replay", no_cycle).exit_code == 2


@pytest.mark.parametrize("device", ["/dev/null", "/dev/zero"])
def test_info_and_replay_name_a_device_for_what_it_is(device):
    for cmd in ("info", "replay"):
        r = run(cmd, device)
        assert r.exit_code == 2 and "character device" in r.output


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_info_names_a_fifo(tmp_path):
    fifo = tmp_path / "rec.mcap"
    os.mkfifo(fifo)
    r = _with_timeout(lambda: run("info", fifo), 20, fifo)
    assert r.exit_code == 2 and "FIFO" in r.output


def test_a_5000_digit_format_version_is_named_as_such(tmp_path):
    path = tmp_path / "v.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile=ch.PROFILE, library="test")
        w.add_metadata(ch.META_SESSION, {"format_version": "9" * 5000})
        w.finish()
    with pytest.raises(RecordingError, match="a number of 5000 digits"):
        read_recording(path)
    assert run("info", path).exit_code == 2


def test_a_scenario_with_a_byte_order_mark_reads_like_without():
    s = Session(scenario_path=DATA / "bom.toml")
    assert s.scenario.name == "saved by a Windows editor" and s.seed == 3


def test_a_signal_waits_for_the_end_of_a_critical_section():
    import signal

    from robias_console.signals import Interrupted, interrupts_as_exceptions

    done = []
    with interrupts_as_exceptions() as guard, pytest.raises(Interrupted) as caught:
        with guard.critical():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)  # the handler has run by now: it must not have raised
            done.append("the cycle was written whole")
    assert done and caught.value.signum == signal.SIGTERM


def test_a_signal_during_a_headless_cycle_waits_for_the_cycle_to_end():
    import signal

    import typer

    from robias_console.commands._run import headless_run

    session = Session()
    session.goto(2)
    seen: list[int] = []

    def signal_once(rec) -> None:  # the signal comes in the middle of cycle 5
        if rec.cycle == 5:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)  # the handler has run by now: it must not have raised

    session.add_listener(signal_once)
    session.add_listener(lambda rec: seen.append(rec.cycle))
    with pytest.raises(typer.Exit) as caught, headless_run(session, None):
        session.run_until_outcome(60.0)
    assert caught.value.exit_code == 128 + signal.SIGTERM
    assert seen == list(range(6))  # cycle 5 reached every listener, and none came after


@pytest.mark.parametrize(("command", "code"), [(["goto", "2"], 2), (["plan", "1", "2"], 1),
                                               (["map"], 1)])
def test_a_world_of_1e300_mm_is_an_error_not_a_traceback(command, code):
    folder = DATA / "huge_world_map"
    r = run(*command, "--map", folder)
    assert r.exit_code == code
    v = run("validate", folder / "Ias.wld")
    assert v.exit_code == 1 and "E116" in v.output and "E117" in v.output


def test_console_record_onto_an_existing_file_is_refused_before_the_ui_starts(tmp_path):
    notes = tmp_path / "notes.txt"
    shutil.copy(DATA / "user_notes.txt", notes)
    r = run("console", "--record", notes)
    assert r.exit_code == 2 and "--force" in r.output
    assert notes.read_bytes() == (DATA / "user_notes.txt").read_bytes()


def test_info_json_names_the_damage(tmp_path, golden_bytes):
    import json

    r = run("info", _damaged(tmp_path, golden_bytes + b"junk"), "--json")
    s = json.loads(r.output)
    assert r.exit_code == 0 and s["complete"] and "junk" in s["damage"]
    assert json.loads(run("info", GOLDEN, "--json").output)["damage"] is None
