"""``robias goto N``: drive the simulated robot from the scenario's start to station N."""

from __future__ import annotations

import json
from pathlib import Path

import typer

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
    fmt,
    headless_run,
    open_session,
)
from robias_console.legs import LegResult, run_leg


def summary(r: LegResult) -> str:
    lines = [
        f"GoTo({r.station}): {r.outcome} ({r.reason}) -- \"{r.message}\"",
        f"  simulated time   {r.sim_time_s:.1f} s   (wall {r.wall_time_s:.2f} s, "
        f"{r.sim_time_s / max(r.wall_time_s, 1e-9):.0f}x real time)",
        f"  final error      {fmt(r.final_error_m, '.3f', ' m')}, "
        f"{fmt(r.final_heading_error_deg, '.2f', ' deg')}"
        + ("" if r.truth else "   (a real robot: no true pose, no final error)"),
        f"  path driven      {r.path_length_m:.2f} m (planned {r.planned_length_m:.2f} m)",
        f"  bumper contacts  {r.bumper_contacts} ({r.forward_contacts} driving forward)",
        f"  localizations    {r.localizations['count']} "
        f"(mean correction {r.localizations['mean_correction_m']:.3f} m)",
    ]
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    @app.command("goto")
    def goto_cmd(
        station: int = typer.Argument(..., help="Station number (2..31 in interpoints.txt)."),
        map_dir: Path = MAP_OPTION,
        scenario: str = SCENARIO_OPTION,
        seed: int = SEED_OPTION,
        as_json: bool = JSON_OPTION,
        record: Path = RECORD_OPTION,
        foxglove: str = FOXGLOVE_OPTION,
        no_localization: bool = NO_LOC_OPTION,
        max_time: float = MAX_TIME_OPTION,
        force: bool = FORCE_OPTION,
        robot: str = ROBOT_OPTION,
    ) -> None:
        """Run GoTo(STATION) headless in the simulator (or on --robot) and report how it went.

        Exit 0 for OK, 1 for ERROR (also "robot lost" when a robot's link drops), 2 for bad
        usage or bad files, 3 when no robot answers at --robot. Ctrl-C, SIGTERM and SIGHUP
        stop the run (and a driven robot) and close the recording: exit 130, 143, 129.
        """
        session = open_session(map_dir, scenario, seed, no_localization, robot)
        with headless_run(session, record, force, foxglove):
            result = run_leg(session, station, max_time_s=max_time)
        if as_json:
            typer.echo(json.dumps(result.to_dict(), indent=2))
        else:
            typer.echo(summary(result))
            for e in result.events:
                if e["kind"] in ("error", "doorclosed", "alternative", "badfix", "lost"):
                    typer.echo(f"  [{e['cycle'] / 10:7.1f} s] {e['text']}")
        raise typer.Exit(0 if result.ok else 1)
