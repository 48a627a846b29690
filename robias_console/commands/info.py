"""``robias info FILE``: summarise a recording (duration, channels, map, scenario, outcomes)."""

from __future__ import annotations

import json
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command("info")
    def info_cmd(
        file: Path = typer.Argument(..., help="An MCAP recording made by robias.",
                                    dir_okay=False),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    ) -> None:
        """Summarise a recording: duration, channels and counts, map, scenario, outcomes.

        A recording cut short (the recorder was killed) is summarised up to its last complete
        chunk and reported INCOMPLETE. Exit 0 when the file could be read, 2 when it is not a
        recording this robias can read.
        """
        from robias_console.recording.reader import RecordingError, read_recording
        from robias_console.recording.summary import format_summary, summarize

        try:
            rec = read_recording(file)
        except RecordingError as exc:
            typer.echo(f"robias: error: {exc}", err=True)
            raise typer.Exit(2) from None
        except OSError as exc:
            typer.echo(f"robias: error: {file}: cannot read: {exc.strerror or exc}", err=True)
            raise typer.Exit(2) from None
        s = summarize(rec)
        typer.echo(json.dumps(s, indent=2) if as_json else format_summary(s))
