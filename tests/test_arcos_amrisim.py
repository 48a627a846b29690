"""Against a real AMRISim process (the continuation of MobileSim) on loopback: GoTo on the
IAS floor over the Pioneer protocol, final error against AMRISim's own true pose (GoTo 5
and GoTo 2 on two AMRISims at once: each runs in real time), the recording's replay check,
and AMRISim killed mid-GoTo. Skipped, with the reason, when AMRISim is not built
(``../shared/tools/build-amrisim.sh``; ``.ci/run`` builds it)."""

from __future__ import annotations

import contextlib
import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from core import tourguide
from core.events import Reason, Result
from robias_console.arcos import ArcosRobot, amrisim
from robias_console.cli import app
from robias_console.session import Session

pytestmark = pytest.mark.skipif(amrisim.unavailable() is not None,
                                reason=str(amrisim.unavailable()))

MAX_POS_M, MAX_DEG = 0.10, 5.0


ROBIAS = str(Path(sys.executable).parent / "robias")


@pytest.fixture(scope="module")
def gotos(tmp_path_factory):
    """``robias goto 5 --record`` and ``robias goto 2``, each on an AMRISim of its own, run
    at the same time: AMRISim runs in real time, so both take as long as the longer one."""
    tmp = tmp_path_factory.mktemp("amrisim")
    rec = tmp / "goto5.mcap"
    with contextlib.ExitStack() as stack:
        procs = {}
        for station in (5, 2):
            sim = stack.enter_context(amrisim.start(tmp / f"amrisim{station}"))
            args = [ROBIAS, "goto", str(station), "--robot", sim.address, "--json",
                    "--max-time", "300"]
            if station == 5:
                args += ["--record", str(rec)]
            proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
            stack.callback(proc.kill)  # only if it is still running (a failed wait)
            procs[station] = proc
        out = {}
        for station, proc in procs.items():
            stdout, stderr = proc.communicate(timeout=420)
            assert proc.returncode in (0, 1), stderr
            out[station] = json.loads(stdout)
    return out, rec


def test_goto_5_reaches_the_station_by_amrisims_true_pose(gotos):
    result = gotos[0][5]
    assert result["outcome"] == "OK", result
    assert result["truth"] is True
    assert result["final_error_m"] <= MAX_POS_M
    assert result["final_heading_error_deg"] <= MAX_DEG


def test_goto_2_reaches_the_station_by_amrisims_true_pose(gotos):
    result = gotos[0][2]
    assert result["outcome"] == "OK", result
    assert result["final_error_m"] <= MAX_POS_M
    assert result["final_heading_error_deg"] <= MAX_DEG


def test_a_recording_of_an_amrisim_run_passes_the_replay_check(gotos):
    _, rec = gotos
    r = CliRunner().invoke(app, ["replay", str(rec), "--check"])
    assert r.exit_code == 0, r.output


def test_amrisim_killed_mid_goto_ends_in_error_robot_lost_within_2_s(tmp_path):
    with amrisim.start(tmp_path / "kill") as sim:
        session = Session(robot=ArcosRobot(sim.address))
        killed_at: list[float] = []

        def kill_soon() -> None:
            time.sleep(4.0)
            killed_at.append(time.monotonic())
            sim.kill()

        threading.Thread(target=kill_soon, daemon=True).start()
        try:
            outcome = tourguide.goto(session, 5, max_cycles=3000)
            ended = time.monotonic()
        finally:
            session.close()
    assert killed_at, "the GoTo ended before AMRISim was killed"
    assert (outcome.result, outcome.reason) == (Result.ERROR, Reason.LOST)
    assert outcome.message.startswith("robot lost")
    assert ended - killed_at[0] < 2.0


def test_goto_on_amrisims_robot_without_a_laser_is_error_sensor_missing(tmp_path):
    with amrisim.start(tmp_path / "nolaser", model="p3dx-sh-nolaser") as sim:
        r = CliRunner().invoke(app, ["goto", "5", "--robot", sim.address, "--json"])
    assert r.exit_code == 1, r.output
    result = json.loads(r.stdout)
    assert (result["outcome"], result["reason"]) == ("ERROR", "sensor missing")
