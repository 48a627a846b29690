"""The ``robias`` command line.

``robias CMD ...`` builds the application of CMD alone and imports CMD's module alone
(:func:`build_app`), so that a light command (``robias guide``, ``robias info``) does not
load the navigator, the simulator and their compiled kernels; help, an unknown word and
:data:`app` (for the tests) hold every command.
"""

from __future__ import annotations

import importlib
import pkgutil

import typer

from robias_console import __version__, commands

HELP = ("RobIAS console: navigation core, simulator, recordings and operator console "
        "for the IAS tour-guide robot.")

MODULE_OF = {"import": "importing"}
"""The command whose module is not named as it is (``import`` is a Python keyword)."""


def _version(value: bool) -> None:
    if value:
        typer.echo(f"robias {__version__}")
        raise typer.Exit()


def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """RobIAS console: navigation core, simulator, recordings and operator console."""


def command_modules() -> list[str]:
    """The modules of :mod:`robias_console.commands` that are commands (not ``_`` helpers),
    in alphabetical order, without importing them."""
    return sorted(m.name for m in pkgutil.iter_modules(commands.__path__)
                  if not m.name.startswith("_"))


def build_app(only: str | None = None) -> typer.Typer:
    """The ``robias`` application with every command, or with the command ``only`` alone
    (its module alone is imported: ``robias guide`` does not load the navigator).

    Returns the whole application when ``only`` is not a command of a module of that name
    (or of :data:`MODULE_OF`), so that help and errors list every command.
    """
    names = command_modules()
    module = MODULE_OF.get(only, only) if only is not None else None
    if module in names:
        one = _app([module])
        if only in typer.main.get_group(one).commands:
            return one
    return _app(names)


def _app(modules: list[str]) -> typer.Typer:
    app = typer.Typer(name="robias", help=HELP, no_args_is_help=True, add_completion=False,
                      pretty_exceptions_enable=False)
    app.callback()(_root)
    for name in modules:
        importlib.import_module(f"{commands.__name__}.{name}").register(app)
    return app


def _command_of(args: list[str]) -> str | None:
    """The command named by ``args`` (the first word that is not an option; the root takes
    no option with a value), or None."""
    return next((a for a in args if not a.startswith("-")), None)


def __getattr__(name: str):
    """``app``: the whole application (every command), built on first use."""
    if name == "app":
        globals()["app"] = whole = build_app()
        return whole
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def main() -> None:
    import sys

    from robias_console.interop.address import optional_address

    args = optional_address(sys.argv[1:])
    build_app(_command_of(args))(args=args)
