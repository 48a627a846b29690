"""``robias replay FILE``: play a recording back as text, or check it against today's code."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from core.frames import CYCLE_S

if TYPE_CHECKING:  # the reader is imported when a recording is read
    from robias_console.recording.reader import Recording


def _fail(message: str, as_json: bool, file: Path) -> None:
    if as_json:
        typer.echo(json.dumps({"file": str(file), "error": message}, indent=2))
    typer.echo(f"robias: error: {message}", err=True)
    raise typer.Exit(2)


def _timeline(rec: Recording) -> list[str]:
    """Commands (named for who sent them), state changes, events, fixes and outcomes, one
    line each."""
    from robias_console.recording.foxglove import args_text

    lines, state = [], None
    for c in rec.cycles:
        t = f"[{c.cycle * CYCLE_S:7.1f} s]"
        for cmd in c.commands:
            lines.append(f"{t} {cmd.source:<9} {cmd.kind} {args_text(cmd.args)}".rstrip())
        out = c.output
        if out.state != state:
            lines.append(f"{t} state     {out.state.value}"
                         + (f" (target {out.target})" if out.target is not None else ""))
            state = out.state
        for e in out.events:
            lines.append(f"{t} event     [{e.kind}] {e.text}")
        if out.fix is not None and not any(e.kind == "fix" for e in out.events):
            lines.append(f"{t} fix       point {out.fix.point} by {out.fix.method}, "
                         f"{out.fix.correction_m:.3f} m")
        if out.outcome is not None:
            o = out.outcome
            lines.append(f"{t} outcome   {o.result.value} {o.reason.value} (station "
                         f"{o.station}): \"{o.message}\"")
    return lines


def register(app: typer.Typer) -> None:
    @app.command("replay")
    def replay_cmd(
        file: Path = typer.Argument(..., help="An MCAP recording made by robias.",
                                    dir_okay=False),
        check: bool = typer.Option(False, "--check", help="Feed the recorded inputs to "
                                   "today's navigator and compare every output exactly."),
        resimulate: bool = typer.Option(False, "--resimulate", help="Also re-run the "
                                        "simulator from the recorded scenario and seed and "
                                        "compare the sensor frames (implies --check)."),
        partial: bool = typer.Option(False, "--partial", help="Check an incomplete "
                                     "(truncated) recording up to its last complete chunk "
                                     "instead of refusing it."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    ) -> None:
        """Play FILE back as a timeline, or check it (--check, --resimulate).

        The check exits 0 when every output of every cycle is identical, 1 at the first
        difference (cycle, channel, field, recorded vs now), 2 when the file is not a
        recording this robias can read: not MCAP, truncated (unless --partial), of an unknown
        format version, or without a complete cycle.
        """
        from robias_console.recording.check import ReplayError
        from robias_console.recording.check import check as run_check
        from robias_console.recording.check import resimulate as run_resim
        from robias_console.recording.reader import RecordingError, read_recording

        try:
            # the check compares the recorded outputs as bytes: they are decoded if they differ
            rec = read_recording(file, lazy=check or resimulate)
        except RecordingError as exc:
            _fail(str(exc), as_json, file)
        except OSError as exc:
            _fail(f"{file}: cannot read: {exc.strerror or exc}", as_json, file)
        if not rec.inputs:
            _fail(f"{file}: no complete cycle recorded"
                  + ("" if rec.complete else f" (the recording is incomplete: {rec.problem})")
                  + ": nothing to replay", as_json, file)
        if rec.damage:
            typer.echo(f"robias: warning: {file}: damaged after its data section "
                       f"({rec.damage}); replayed from the data section", err=True)
        if not (check or resimulate):
            if as_json:
                typer.echo(json.dumps({"file": str(file), "complete": rec.complete,
                                       "timeline": _timeline(rec)}, indent=2))
            else:
                for line in _timeline(rec):
                    typer.echo(line)
                if not rec.complete:
                    typer.echo(f"(recording incomplete: {rec.problem})")
            return
        if not rec.complete and not partial:
            _fail(f"{file}: the recording is incomplete ({rec.problem}); "
                  f"{len(rec.inputs)} cycles are readable: check them with --partial",
                  as_json, file)
        t0 = time.perf_counter()
        try:
            result = run_resim(rec) if resimulate else run_check(rec)
        except ReplayError as exc:
            _fail(str(exc), as_json, file)
        wall = time.perf_counter() - t0
        sim_s = result.cycles * CYCLE_S
        speed = sim_s / wall if wall > 0 else float("inf")
        if as_json:
            typer.echo(json.dumps({
                "file": str(file), "mode": result.mode, "identical": result.ok,
                "cycles": result.cycles, "total": result.total, "complete": rec.complete,
                "difference": None if result.ok else result.difference.to_dict(),
                "wall_s": round(wall, 4), "x_real_time": round(speed, 1),
            }, indent=2))
        elif result.ok:
            typer.echo(f"replay {result.mode}: {result.cycles} cycles identical "
                       f"({sim_s:.1f} s simulated in {wall:.2f} s, {speed:.0f}x real time)")
        else:
            d = result.difference
            typer.echo(f"replay {result.mode}: DIFFERENT at cycle {d.cycle} "
                       f"({d.cycle * CYCLE_S:.1f} s): {d.describe()}")
        raise typer.Exit(0 if result.ok else 1)
