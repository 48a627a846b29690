"""Replay in the console: a golden recording plays in the same map and panels."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.widgets import Input

from robias_console.recording.reader import read_recording
from robias_console.session import Session
from robias_console.tui.app import ConsoleApp
from robias_console.tui.dialogs import PathPrompt
from robias_console.tui.replay import ReplayPlayer
from tests.consolehelpers import sync, wait_until

GOLDEN = Path(__file__).resolve().parent.parent / "recordings" / "nominal_leg.mcap"


@sync
async def test_replay_plays_a_golden_recording_to_its_outcome():
    app = ConsoleApp(None, replay_path=GOLDEN)
    async with app.run_test(size=(80, 24)) as pilot:
        assert app.mode == "replay" and app.player.position == 0
        while app.player.speed != float("inf"):
            await pilot.press("plus")
        assert await wait_until(pilot, lambda: app.player.at_end)
        await pilot.pause(0.2)
        recording = app.player.recording
        last = recording.cycles[-1]
        assert app.map.view.cycle == last.cycle
        assert app.map.view.estimate == last.output.estimate
        assert app.map.view.outcome == recording.outcomes[0]
        assert any('"Here we are."' in line for line in app.log_view.lines_written)


@sync
async def test_replay_pauses_steps_and_seeks():
    app = ConsoleApp(None, replay_path=GOLDEN)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("space")
        assert app.player.paused
        pos = app.player.position
        await pilot.press("full_stop", "full_stop", "full_stop")
        assert app.player.position == pos + 3
        await pilot.press("comma")
        assert app.player.position == pos + 2
        await pilot.press("colon", *"seek 12.5", "enter")
        assert app.map.view.time == pytest.approx(12.5)
        await pilot.press("end")
        assert app.player.at_end
        await pilot.press("home")
        assert app.player.position == 0


@sync
async def test_replay_sends_nothing_to_the_robot():
    session = Session()
    app = ConsoleApp(session, start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("o")
        assert isinstance(app.screen, PathPrompt)
        app.screen.query_one(Input).value = str(GOLDEN)
        await pilot.press("enter")
        await pilot.pause()
        assert app.mode == "replay"
        cycle = session.cycle
        await pilot.press("g")
        await pilot.press("d", "b")
        await pilot.pause(0.3)
        assert session.cycle == cycle and session._queue == []
        await pilot.press("escape")
        assert app.mode == "live" and app.map.world is session.world


def test_a_seek_shows_the_same_view_as_playing_up_to_there():
    player = ReplayPlayer(read_recording(GOLDEN))
    player.step(200)
    played = player.view()
    player.seek(0.0)
    player.seek(player.cycles[200].frame.time)
    seeked = player.view()
    assert (seeked.cycle, seeked.estimate, seeked.fix) == (played.cycle, played.estimate,
                                                           played.fix)
    assert (seeked.laser_xy == played.laser_xy).all()


@sync
async def test_a_file_that_is_not_a_recording_is_reported(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_text("not mcap")
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        assert not app.open_replay(bad)
        await pilot.pause()
        assert app.mode == "live"
        assert any("cannot replay" in line for line in app.log_view.lines_written)
