"""The ``robias`` command line."""

from __future__ import annotations

import importlib
import pkgutil

import typer

from robias_console import __version__, commands

app = typer.Typer(
    name="robias",
    help="RobIAS console: navigation core, simulator, recordings and operator console "
    "for the IAS tour-guide robot.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"robias {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """RobIAS console: navigation core, simulator, recordings and operator console."""


for _info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
    if _info.name.startswith("_"):
        continue  # shared helpers of the commands, not commands
    importlib.import_module(f"{commands.__name__}.{_info.name}").register(app)


def main() -> None:
    import sys

    from robias_console.interop.address import optional_address

    app(args=optional_address(sys.argv[1:]))
