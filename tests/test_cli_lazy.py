"""``robias CMD`` imports the module of CMD alone (robias_console.cli.build_app)."""

from __future__ import annotations

import subprocess
import sys

import typer

from robias_console.cli import build_app, command_modules


def _commands(app: typer.Typer) -> set[str]:
    return set(typer.main.get_group(app).commands)


def test_a_named_command_builds_an_app_of_that_command_alone():
    assert _commands(build_app("guide")) == {"guide"}


def test_the_import_command_is_found_in_its_module_importing():
    assert _commands(build_app("import")) == {"import"}


def test_an_unknown_word_builds_the_whole_app_so_that_errors_list_every_command():
    whole = _commands(build_app(None))
    assert _commands(build_app("nosuch")) == whole
    assert {"goto", "tour", "guide", "campaign", "import"} <= whole
    assert len(whole) == len(command_modules())


def test_the_guide_command_starts_without_loading_the_navigator_or_the_simulator():
    code = ("import sys; from robias_console.cli import build_app; build_app('guide'); "
            "print(sorted(m for m in ('core.navigator', 'sim.simulator', 'numba') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]"


def test_the_module_attribute_app_holds_every_command():
    from robias_console import cli

    assert _commands(cli.app) == _commands(build_app(None))
