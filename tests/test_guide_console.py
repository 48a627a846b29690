"""``robias console --listen``: the console serves the tour-guide socket on its own loop."""

from __future__ import annotations

import asyncio
import os
import re
import stat
from pathlib import Path

import pytest
from typer.testing import CliRunner

from robias_console.cli import app as cli
from robias_console.guide.client import GuideClient
from robias_console.guide.console import ConsoleGuide, ListeningConsoleApp
from robias_console.session import Session
from tests.consolehelpers import sync

HALL = Path(__file__).parent / "data" / "guide_hall"


@pytest.fixture
def guide(tmp_path) -> ConsoleGuide:
    return ConsoleGuide.bind(tmp_path / "run" / "guide.sock")


def _in_thread(fn, *args):
    """A blocking client call, off the app's loop (the loop must go on stepping)."""
    return asyncio.to_thread(fn, *args)


def _client_goto(path: Path, station: int) -> dict:
    with GuideClient(path, timeout_s=60) as c:
        return c.goto(station)


@sync
async def test_a_goto_from_the_client_runs_in_the_console_and_is_logged_as_the_tour_guide(guide):
    app = ListeningConsoleApp(Session(HALL), guide=guide)
    async with app.run_test(size=(80, 24)) as pilot:
        app.driver.speed = float("inf")
        answer = await _in_thread(_client_goto, guide.path, 3)
        await pilot.pause(0.1)
        assert answer["outcome"] == "OK" and answer["station"] == 3
        lines = app.log_view.lines_written
        asked = [i for i, line in enumerate(lines)
                 if re.fullmatch(r"\s*[\d.]+ guide: GoTo 3", line)]  # said once, as applied
        told = [i for i, line in enumerate(lines)
                if "tour guide: answered OK (reached) to goto" in line]
        assert len(asked) == 1 and told and asked[0] < told[0]
        assert app.map.view.estimate.x == pytest.approx(5.0, abs=0.3)  # the robot moved


@sync
async def test_the_operator_keeps_the_keys_while_the_guide_waits(guide):
    app = ListeningConsoleApp(Session(HALL), guide=guide, start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        call = asyncio.ensure_future(_in_thread(_client_goto, guide.path, 4))
        await pilot.pause(0.3)
        assert not call.done()  # paused by the operator: the guide's GoTo waits
        await pilot.press("space")  # the operator lets it run
        app.driver.speed = float("inf")
        answer = await asyncio.wait_for(call, 60)
        assert answer["outcome"] == "OK" and answer["station"] == 4


@sync
async def test_the_console_removes_its_socket_when_it_quits(guide):
    app = ListeningConsoleApp(Session(HALL), guide=guide)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause(0.1)
        assert stat.S_IMODE(os.lstat(guide.path).st_mode) == 0o600
    assert not guide.path.exists()


def test_console_listen_with_a_replay_only_console_is_bad_usage(tmp_path):
    rec = Path(__file__).parent.parent / "recordings"
    some = sorted(rec.glob("*.mcap"))[0]
    r = CliRunner().invoke(cli, ["console", "--replay", str(some), "--listen",
                                 "--socket", str(tmp_path / "g.sock")])
    assert r.exit_code == 2 and "--listen needs a live session" in r.stderr
