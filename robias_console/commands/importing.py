"""``robias import aria MAP.map``: an ARIA map as a world file and a starter waypoint file.

Exit 0 when both files were written, 1 when the map cannot be read (every problem as
``PATH:LINE:COL: error: ...``), 2 when a file cannot be read or written. Formats and
choices: ``docs/interop.md``.
"""

from __future__ import annotations

from pathlib import Path

import typer

from robias_console.commands._run import fail
from robias_console.interop.output import OutputProblem, describe, write_atomic
from robias_console.textfile import FileProblem, read_text

import_app = typer.Typer(name="import", no_args_is_help=True,
                         help="Make a map folder from a map of another tool (ARIA .map).")


@import_app.command("aria")
def import_aria(
    file: Path = typer.Argument(..., help="The ARIA .map file (Mapper3, MobileSim, ARNL).",
                                dir_okay=False),
    out: Path = typer.Option(None, "--out", help="Map folder to write \\[default: the map's "
                             "name, in the current folder].", file_okay=False),
    force: bool = typer.Option(False, "--force", help="Overwrite the files of an existing "
                               "folder (its interpoints.txt may hold your work)."),
) -> None:
    """Import an ARIA map: its LINES, home, goals and forbidden lines become NAME.wld and
    a starter interpoints.txt (home = point 1, goals = stations), which are then validated.

    Complete the waypoint graph in the console's editor: `robias console --map DIR`, key e.
    """
    from robias_console.commands.validate import validate_file
    from robias_console.interop.aria import AriaImportError, map_from_aria
    from robias_console.interop.aria_file import AriaSyntaxError, parse_aria

    try:
        text = read_text(file)
    except FileProblem as exc:
        fail(str(exc), 2)
    try:
        imported = map_from_aria(parse_aria(text), file.name)
    except AriaSyntaxError as exc:
        for p in exc.problems:
            typer.echo(p.format(str(file)), err=True)
        fail(f"{file}: not an ARIA map this robias can read "
             f"({len(exc.problems)} problem{'s' if len(exc.problems) > 1 else ''})", 1)
    except AriaImportError as exc:
        fail(str(exc), 1)
    folder = out if out is not None else Path(file.stem)
    wld, ipt = folder / f"{file.stem}.wld", folder / "interpoints.txt"
    if not force:
        for f in (wld, ipt):
            if f.exists():
                fail(f"{f} exists: pass --force to overwrite it, or choose another --out", 2)
    stale = sorted(p for p in folder.glob("*.wld") if p != wld) if folder.is_dir() else []
    if stale:
        fail(f"{folder} already holds {stale[0].name}: a map folder has one world file", 2)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for path, body in ((wld, imported.world_text), (ipt, imported.interpoints_text)):
            typer.echo(describe(path, write_atomic(path, body.encode("utf-8"))))
    except (OutputProblem, OSError) as exc:
        fail(str(exc), 2)
    for note in imported.notes:
        typer.echo(f"note: {note}")
    for path in (wld, ipt):
        diags, _ = validate_file(path)
        errors = sum(d.is_error for d in diags)
        typer.echo(f"{path}: {errors} error{'s' if errors != 1 else ''}, "
                   f"{len(diags) - errors} warning{'s' if len(diags) - errors != 1 else ''}"
                   f" (robias validate {path})")


def register(app: typer.Typer) -> None:
    app.add_typer(import_app)
