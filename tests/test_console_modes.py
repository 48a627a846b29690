"""The console's modes: live and replay are screens with their own keys; the footer shows the
keys active now; the command line runs the same actions as the keys."""

from __future__ import annotations

from pathlib import Path

import pytest

from robias_console.session import Session
from robias_console.tui.app import ConsoleApp
from robias_console.tui.command_parser import command_action, parse_command
from robias_console.tui.live_screen import LiveScreen
from robias_console.tui.replay_screen import ReplayScreen
from tests.consolehelpers import sync

GOLDEN = Path(__file__).resolve().parent.parent / "recordings" / "nominal_leg.mcap"


@sync
async def test_the_footer_shows_the_replay_keys_in_replay_and_the_live_keys_back_live():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, LiveScreen)
        live_keys = {k for k, _ in app.screen.footer.keys}
        assert "g" in live_keys and ",/." not in live_keys
        app.open_replay(GOLDEN)
        await pilot.pause()
        assert isinstance(app.screen, ReplayScreen)
        replay_keys = {k for k, _ in app.screen.footer.keys}
        assert {",/.", "[/]", "esc"} <= replay_keys and "g" not in replay_keys
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, LiveScreen)


@sync
async def test_the_footer_follows_a_binding_that_the_screen_gains():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        screen = app.screen
        screen._bindings.bind("y", "help", "Why not")
        screen.refresh_bindings()
        await pilot.pause()
        assert ("y", "Why not") in screen.footer.keys


@sync
async def test_a_key_and_its_command_line_command_do_the_same():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        s0 = app.map.scale
        await pilot.press("z")
        by_key = app.map.scale
        await pilot.press("x")
        assert app.map.scale == pytest.approx(s0)
        app.execute(parse_command("zoom in"))
        assert app.map.scale == by_key
        await pilot.press("f")
        follow = app.map.follow
        app.execute(parse_command("follow"))
        assert app.map.follow is not follow


@sync
async def test_replay_commands_in_the_live_mode_are_refused_with_a_reason():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        app.execute(parse_command("seek 10"))
        assert "works in a replay" in app.log_view.lines_written[-1]


COMMANDS = ["goto 5", "resume continue", "pause", "run", "toggle", "speed 5", "speed max",
            "speed +", "speed -", "door open", "door close 12600 8350", "obstacle", "remove",
            "record on", "record", "open x.mcap", "seek 3", "step 2", "zoom in", "zoom out",
            "zoom fit", "follow", "braille", "edit", "quit", "help"]


@pytest.mark.parametrize("line", COMMANDS)
def test_every_command_names_an_action_of_a_screen(line):
    from textual.actions import parse

    _ns, name, params = parse(command_action(parse_command(line)))
    screens = [cls for cls in (LiveScreen, ReplayScreen) if hasattr(cls, f"action_{name}")]
    assert screens, f"{line!r}: no screen has action_{name}"
