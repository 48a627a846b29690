"""The session and the command line driving an ARCOS robot (a scripted Pioneer on a
pseudo-terminal): the errors a GoTo ends with, and the exit codes."""

from __future__ import annotations

import os
import socket
import time

import pytest
from typer.testing import CliRunner

from core import tourguide
from core.events import Reason, Result
from core.navigator import NavConfig
from robias_console.arcos import ArcosRobot
from robias_console.cli import app
from robias_console.session import Session
from tests.arcoshelpers import ScriptedPioneer


@pytest.fixture
def pty_pair():
    master, slave = os.openpty()
    yield master, os.ttyname(slave)
    os.close(slave)


def test_goto_on_a_robot_without_a_laser_is_error_sensor_missing(pty_pair):
    master, path = pty_pair
    p = ScriptedPioneer(master, name="AMRISim", laser=False)
    p.start()
    session = Session(robot=ArcosRobot(path, connect_timeout=3.0, laser_wait=0.5))
    try:
        outcome = tourguide.goto(session, 5, max_cycles=50)
    finally:
        session.close()
        p.stop()
    assert (outcome.result, outcome.reason) == (Result.ERROR, Reason.SENSOR_MISSING)


def test_a_link_dropped_mid_goto_ends_in_error_robot_lost_and_nothing_more_runs(pty_pair):
    master, path = pty_pair
    p = ScriptedPioneer(master, name="AMRISim", laser=True, simstat=True, drop_after_sips=25)
    p.start()
    session = Session(config=NavConfig(localization=False),
                      robot=ArcosRobot(path, connect_timeout=3.0, lost_after=1.0))
    try:
        outcome = tourguide.goto(session, 5, max_cycles=200)
        dropped_for = time.monotonic()
        again = tourguide.goto(session, 2, max_cycles=200)  # returns at once, never hangs
        dropped_for = time.monotonic() - dropped_for
    finally:
        session.close()
        p.stop()
    assert p.dropped.is_set()
    assert (outcome.result, outcome.reason) == (Result.ERROR, Reason.LOST)
    assert outcome.message.startswith("robot lost")
    assert again.reason is Reason.LOST and dropped_for < 0.5
    assert session.outcomes[-1].message.startswith("robot lost")


def _closed_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_goto_with_no_robot_at_the_address_exits_3_with_the_address():
    port = _closed_port()
    r = CliRunner().invoke(app, ["goto", "5", "--robot", f"tcp:127.0.0.1:{port}"])
    assert r.exit_code == 3
    assert f"no robot at tcp:127.0.0.1:{port}" in r.output
    assert "Traceback" not in r.output


def test_tour_with_a_malformed_robot_address_exits_2():
    r = CliRunner().invoke(app, ["tour", "2", "3", "--robot", "pioneer.local"])
    assert r.exit_code == 2
    assert "expected tcp:HOST:PORT or a serial device" in r.output


def test_a_robot_with_a_scenario_is_refused_before_connecting():
    r = CliRunner().invoke(app, ["goto", "5", "--robot", "tcp:127.0.0.1:9", "--scenario",
                                 "nominal"])
    assert r.exit_code == 2 and "leave out --scenario" in r.output


def test_sigterm_mid_goto_stops_the_motors_and_closes_the_link(pty_pair, tmp_path):
    import signal
    import subprocess
    import sys

    from robias_console.arcos import commands as cmd

    master, path = pty_pair
    p = ScriptedPioneer(master, name="AMRISim", laser=True, simstat=True)
    p.start()
    rec = tmp_path / "run.mcap"
    cli = "from robias_console.cli import main; main()"
    proc = subprocess.Popen([sys.executable, "-c", cli, "goto", "5", "--robot", path,
                             "--no-localization", "--record", str(rec)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        while p.sips_sent < 15 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        assert p.sips_sent >= 15, proc.poll()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
        p.stop()
    assert proc.returncode == 143, err  # 128 + SIGTERM
    assert "the robot was stopped" in err
    ids = p.ids()
    assert ids[-3:] == [cmd.STOP, cmd.ENABLE, cmd.CLOSE]
    assert p.received[-5] == (cmd.VEL, bytes([cmd.ARGINT, 0, 0]))
    assert rec.stat().st_size > 0


def test_goto_on_a_real_robot_says_there_is_no_true_pose(pty_pair):
    master, path = pty_pair
    p = ScriptedPioneer(master, name="RobIAS", subclass="p2pb")  # a robot, not a simulator
    p.start()
    try:
        r = CliRunner().invoke(app, ["goto", "5", "--robot", path])
    finally:
        p.stop()
    assert r.exit_code == 1  # a Pioneer's SICK is not on the ARCOS link: sensor missing
    assert "ERROR (sensor missing)" in r.output
    assert "(a real robot: no true pose, no final error)" in r.output
