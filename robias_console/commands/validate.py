"""``robias validate [FILE ...]``: check world and waypoint files, print every problem.

Each problem is printed as ``PATH:LINE:COL: severity[CODE]: message`` with an indented
hint line, followed by a summary line per file. Exit 0 when there is no error (warnings
allowed), 1 when there is one, 2 when a file is missing or unreadable.

The helper :func:`error_summary` is shared by ``plan`` and ``map``.
"""

from __future__ import annotations

import json
from pathlib import Path

import typer

from core.diagnostics import Diagnostic
from core.interpoints import parse_interpoints
from core.world import World, parse_world
from robias_console.commands._run import MAP_OPTION
from robias_console.paths import default_map_dir, interpoints_file, world_file
from robias_console.textfile import FileProblem, read_text


def is_world_path(path: Path) -> bool:
    return path.suffix.lower() == ".wld"


def error_summary(path: Path, diagnostics) -> str | None:
    """``PATH has N errors: run `robias validate` to see them``, or None without errors."""
    n = sum(d.is_error for d in diagnostics)
    if not n:
        return None
    return f"{path} has {n} error{'s' if n != 1 else ''}: run `robias validate` to see them"


def _world_beside(path: Path) -> tuple[World | None, str | None]:
    """The world of the folder holding ``path``, for the semantic checks, and a note when
    there is none."""
    wpath = world_file(path.parent if str(path.parent) else Path("."))
    if not wpath.is_file():
        return None, f"note: no world file beside {path}: checked without the world"
    try:
        return parse_world(read_text(wpath)), None
    except FileProblem as exc:
        return None, f"note: {exc}: checked without the world"


def validate_file(path: Path, world: World | None = None,
                  use_world_beside: bool = True) -> tuple[list[Diagnostic], str | None]:
    """Diagnostics of one file (a ``.wld`` world, or else a waypoint file) and an optional
    note; raises :class:`FileProblem` when it cannot be read."""
    text = read_text(path)
    if is_world_path(path):
        return list(parse_world(text).diagnostics), None
    note = None
    if world is None and use_world_beside:
        world, note = _world_beside(path)
    return list(parse_interpoints(text, world).diagnostics), note


def display_path(path: Path) -> str:
    """``path`` relative to the working folder when it lies inside it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return str(path)


def _summary(path: str, diags: list[Diagnostic]) -> str:
    ne = sum(d.is_error for d in diags)
    nw = len(diags) - ne
    return (f"{path}: {ne} error{'s' if ne != 1 else ''}, "
            f"{nw} warning{'s' if nw != 1 else ''}")


def register(app: typer.Typer) -> None:
    @app.command("validate")
    def validate_cmd(
        files: list[Path] = typer.Argument(
            None, help="Files to check: *.wld is a world, anything else a waypoint file "
            "\\[default: the map's world and interpoints.txt].", show_default=False),
        map_dir: Path = MAP_OPTION,
        as_json: bool = typer.Option(False, "--json", help="Print the diagnostics as a JSON "
                                     "list."),
    ) -> None:
        """Check world and waypoint files and print every problem with a hint.

        A waypoint file is checked against the world file of its folder. Exit 0 without
        errors (warnings allowed), 1 with errors, 2 when a file cannot be read.
        """
        if files:
            targets = list(files)
        else:
            md = map_dir if map_dir is not None else default_map_dir()
            if not md.is_dir():
                typer.echo(f"robias: error: {md}: no such map folder", err=True)
                raise typer.Exit(2)
            targets = [Path(display_path(world_file(md))),
                       Path(display_path(interpoints_file(md)))]
        results: list[tuple[str, list[Diagnostic]]] = []
        notes: list[str] = []
        try:
            for path in targets:
                diags, note = validate_file(path)
                results.append((str(path), diags))
                if note:
                    notes.append(note)
        except FileProblem as exc:
            typer.echo(f"robias: error: {exc}", err=True)
            raise typer.Exit(2) from None
        if as_json:
            out = [{"path": p, **d.to_dict()} for p, ds in results for d in ds]
            typer.echo(json.dumps(out, indent=2))
        else:
            for note in notes:
                typer.echo(note, err=True)
            for p, ds in results:
                for d in ds:
                    typer.echo(d.format(p))
            for p, ds in results:
                typer.echo(_summary(p, ds))
        failed = any(d.is_error for _, ds in results for d in ds)
        raise typer.Exit(1 if failed else 0)
