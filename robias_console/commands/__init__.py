"""Sub-commands of ``robias``: each module here defines ``register(app: typer.Typer)``.

The command line registers every module of this package, in alphabetical order, so a new
command is a new module and nothing else. Modules whose name starts with `_` are helpers.
"""
