"""``robias console``: bad files end with a clear message and exit code 2, before any screen."""

from __future__ import annotations

import shutil
from pathlib import Path

from typer.testing import CliRunner

from robias_console.cli import app

MAP = Path(__file__).resolve().parent.parent / "maps" / "ias"
runner = CliRunner()


def test_console_help_names_its_options():
    result = runner.invoke(app, ["console", "--help"])
    assert result.exit_code == 0
    for option in ("--map", "--scenario", "--record", "--replay", "--seed"):
        assert option in result.output


def test_a_file_that_is_not_a_recording_exits_2_with_the_reason(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_text("hello")
    result = runner.invoke(app, ["console", "--replay", str(bad)])
    assert result.exit_code == 2
    assert "not an MCAP file" in result.output


def test_a_broken_waypoint_file_opens_the_editor_naming_file_and_line(tmp_path):
    # issue 12: no longer exit 2 before any screen; the editor that can fix it opens instead
    from robias_console.commands.console import console_app

    md = tmp_path / "floor"
    shutil.copytree(MAP, md)
    (md / "interpoints.txt").write_text("1 21600 9600 180\nEDGE 1 x\n")
    console = console_app(md)
    assert console.session is None and console.DEFAULT_MODE == "repair"
    assert "interpoints.txt:2:" in console._repair.problem


def test_a_broken_world_file_still_exits_2(tmp_path):
    md = tmp_path / "floor"
    shutil.copytree(MAP, md)
    (md / "Ias.wld").write_text("width 1000\nheight x\n")
    result = runner.invoke(app, ["console", "--map", str(md)])
    assert result.exit_code == 2
    assert "Ias.wld:" in result.output and "error" in result.output


def test_an_unknown_scenario_exits_2_listing_the_known_ones():
    result = runner.invoke(app, ["console", "--scenario", "nosuch"])
    assert result.exit_code == 2
    assert "nominal" in result.output
