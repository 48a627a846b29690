"""``robias tour N N N ...``: visit stations in order, as the tour guide would."""

from __future__ import annotations

import json
from pathlib import Path

import typer
from rich import box
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from robias_console.commands._run import (
    FORCE_OPTION,
    FOXGLOVE_OPTION,
    JSON_OPTION,
    MAP_OPTION,
    MAX_TIME_OPTION,
    NO_LOC_OPTION,
    RECORD_OPTION,
    ROBOT_OPTION,
    SCENARIO_OPTION,
    SEED_OPTION,
    fail,
    finite_between,
    fmt,
    headless_run,
    open_session,
)
from robias_console.legs import LegResult, run_leg

ON_ERROR = ("stop", "resume", "skip")
MAX_RESUME_AFTER_S = 3600.0
MAX_RESUMES = 1000


def table(results: list[LegResult]) -> Table:
    t = Table(title="Tour", box=box.SIMPLE_HEAD, pad_edge=False,
              caption="error: final distance (m) / heading; path: driven / planned (m)")
    for col in ("stn", "result", "reason", "sim s", "error", "path", "bumps", "fixes", "res."):
        left = col in ("result", "reason")
        t.add_column(col, justify="left" if left else "right", no_wrap=True)
    for r in results:
        t.add_row(str(r.station), r.outcome, r.reason, f"{r.sim_time_s:.0f}",
                  f"{fmt(r.final_error_m, '.3f')}/{fmt(r.final_heading_error_deg, '.1f', '°')}",
                  f"{r.path_length_m:.1f}/{r.planned_length_m:.1f}",
                  str(r.bumper_contacts), str(r.localizations["count"]), str(r.resumes))
    return t


def register(app: typer.Typer) -> None:
    @app.command("tour")
    def tour_cmd(
        stations: list[int] = typer.Argument(..., help="Stations to visit, in order."),
        map_dir: Path = MAP_OPTION,
        scenario: str = SCENARIO_OPTION,
        seed: int = SEED_OPTION,
        as_json: bool = JSON_OPTION,
        record: Path = RECORD_OPTION,
        foxglove: str = FOXGLOVE_OPTION,
        no_localization: bool = NO_LOC_OPTION,
        max_time: float = MAX_TIME_OPTION,
        robot: str = ROBOT_OPTION,
        on_error: str = typer.Option("stop", "--on-error",
                                     help="After an ERROR: stop the tour, resume "
                                     "(Resume(true) after --resume-after), or skip to the "
                                     "next station."),
        resume_after: float = typer.Option(30.0, "--resume-after",
                                           callback=finite_between(0.0, MAX_RESUME_AFTER_S),
                                           help="Simulated seconds to wait before Resume "
                                           "(0 .. 3600)."),
        max_resumes: int = typer.Option(3, "--max-resumes", min=0, max=MAX_RESUMES,
                                        help="Resume(true) at most this often per leg "
                                        "(0 .. 1000)."),
        force: bool = FORCE_OPTION,
    ) -> None:
        """Visit STATIONS in order, headless in the simulator (or on --robot), with a table.

        Exit 0 when every leg ended OK, 1 when one ended in ERROR, 2 for bad usage or files,
        3 when no robot answers at --robot. Ctrl-C, SIGTERM and SIGHUP stop the run (and a
        driven robot) and close the recording: exit 130, 143, 129.
        """
        if on_error not in ON_ERROR:
            fail(f"--on-error must be one of {', '.join(ON_ERROR)}, not {on_error!r}")
        session = open_session(map_dir, scenario, seed, no_localization, robot)
        results: list[LegResult] = []
        err = Console(stderr=True)
        with headless_run(session, record, force, foxglove), \
                Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                         TextColumn("{task.completed}/{task.total} legs"),
                         TextColumn("sim {task.fields[sim]:.0f} s"), TimeElapsedColumn(),
                         console=err, transient=True, disable=not err.is_terminal) as bar:
            task = bar.add_task("tour", total=len(stations), sim=0.0)

            def tick(rec) -> None:
                if rec.cycle % 50 == 0:
                    bar.update(task, sim=session.time)

            for station in stations:
                bar.update(task, description=f"GoTo({station})")
                r = run_leg(session, station, max_time_s=max_time, on_error=on_error,
                            resume_after_s=resume_after, max_resumes=max_resumes,
                            on_cycle=tick)
                results.append(r)
                bar.advance(task)
                if not r.ok and on_error != "skip":
                    break
        if as_json:
            typer.echo(json.dumps([r.to_dict() for r in results], indent=2))
        else:
            Console().print(table(results))
            if results and not results[0].truth:
                typer.echo("(a real robot: no true pose, so no final errors)")
            for r in results:
                if not r.ok:
                    typer.echo(f"GoTo({r.station}): {r.outcome} ({r.reason}) -- \"{r.message}\"")
        ok = len(results) == len(stations) and all(r.ok for r in results)
        raise typer.Exit(0 if ok else 1)
