"""Snapshots of the console's main screen and editor at 80x24 and 160x48.

Deterministic: the simulation is paused and advanced by a fixed number of cycles before the
picture is taken. Update with ``pytest tests/test_console_snapshots.py --snapshot-update``
after checking the new pictures by eye.
"""

from __future__ import annotations

import shutil

import pytest

from robias_console.paths import default_map_dir
from robias_console.session import Session
from robias_console.tui.app import ConsoleApp

SIZES = [(80, 24), (160, 48)]


def _main_app() -> ConsoleApp:
    app = ConsoleApp(Session(), start_paused=True)
    return app


async def _on_the_way_to_5(pilot) -> None:
    app = pilot.app
    app.goto(5)
    app.run_cycles(120)  # 12 s of simulated time: in the corridor, heading west
    await pilot.pause()


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_main_screen(snap_compare, size):
    assert snap_compare(_main_app(), terminal_size=size, run_before=_on_the_way_to_5)


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_editor_with_a_broken_line(snap_compare, size, tmp_path):
    md = tmp_path / "ias"
    shutil.copytree(default_map_dir(), md)
    app = ConsoleApp(Session(md), start_paused=True)

    async def broken(pilot) -> None:
        await pilot.press("e")
        area = pilot.app.screen.query_one("#editor-text")
        area.cursor_blink = False
        area.move_cursor((34, 0))
        await pilot.press(*"EDGE 1 3x", "enter")
        await pilot.pause()

    assert snap_compare(app, terminal_size=size, run_before=broken)


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_main_screen_without_colour(snap_compare, size, monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    assert snap_compare(_main_app(), terminal_size=size, run_before=_on_the_way_to_5)
