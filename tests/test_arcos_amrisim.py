"""Against a real AMRISim process (the continuation of MobileSim) on loopback: GoTo on the
IAS floor over the Pioneer protocol, final error against AMRISim's own true pose, the
recording's replay check, and AMRISim killed mid-GoTo. Skipped, with the reason, when
AMRISim is not built (``../shared/tools/build-amrisim.sh``; ``.ci/run`` builds it)."""

from __future__ import annotations

import json
import threading
import time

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


def _goto(tmp_path, station: int, record=None) -> dict:
    with amrisim.start(tmp_path / f"amrisim{station}") as sim:
        args = ["goto", str(station), "--robot", sim.address, "--json", "--max-time", "300"]
        if record is not None:
            args += ["--record", str(record)]
        r = CliRunner().invoke(app, args)
    assert r.exit_code in (0, 1), r.output
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def goto5(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("goto5")
    rec = tmp / "goto5.mcap"
    return _goto(tmp, 5, rec), rec


def test_goto_5_reaches_the_station_by_amrisims_true_pose(goto5):
    result, _ = goto5
    assert result["outcome"] == "OK", result
    assert result["truth"] is True
    assert result["final_error_m"] <= MAX_POS_M
    assert result["final_heading_error_deg"] <= MAX_DEG


def test_goto_2_reaches_the_station_by_amrisims_true_pose(tmp_path):
    result = _goto(tmp_path, 2)
    assert result["outcome"] == "OK", result
    assert result["final_error_m"] <= MAX_POS_M
    assert result["final_heading_error_deg"] <= MAX_DEG


def test_a_recording_of_an_amrisim_run_passes_the_replay_check(goto5):
    _, rec = goto5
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
