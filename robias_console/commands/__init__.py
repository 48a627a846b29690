"""Sub-commands of ``robias``: each module here defines ``register(app: typer.Typer)``.

The command line registers every module of this package, in alphabetical order, so a new
command is a new module and nothing else. Modules whose name starts with `_` are helpers.
``robias CMD`` imports the module named CMD alone (``import`` lives in ``importing``; see
:func:`robias_console.cli.build_app`): name a command's module after the command, and keep
heavy imports (the navigator, the simulator) inside the functions that need them.
"""
