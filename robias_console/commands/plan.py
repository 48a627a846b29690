"""``robias plan START TARGET``: the waypoint sequence the navigator would plan.

Exit 0 with a plan, 1 when the target is unknown or unreachable (or the world or waypoint file has
errors), 2 when the map's files cannot be read.
"""

from __future__ import annotations

import json
from pathlib import Path

import typer

from core.planner import Plan, PlanError, build_graph, plan
from robias_console.commands._run import MAP_OPTION
from robias_console.commands.validate import error_summary
from robias_console.mapfiles import load_map
from robias_console.textfile import FileProblem


def _mm(v: float) -> str:
    return f"{v * 1000:.0f}" if abs(v) < 1e9 else f"{v * 1000:.4g}"


def format_plan(p: Plan, start: int, target: int) -> str:
    """The plan as a few lines of text."""
    doors = ", ".join(f"{a}-{b} at ({_mm(d.x)}, {_mm(d.y)}) {d.orientation.value}"
                      for (a, b), d in p.doors) or "none"
    return "\n".join([
        f"plan {start} -> {target}: {' '.join(str(n) for n in p.points)}",
        f"  weighted length  {p.weighted_length:.2f} m",
        f"  metric length    {p.metric_length:.2f} m",
        f"  doors crossed    {doors}",
    ])


def register(app: typer.Typer) -> None:
    @app.command("plan")
    def plan_cmd(
        start: int = typer.Argument(..., help="Start point number (1 is the start position)."),
        target: int = typer.Argument(..., help="Target point number (a station 2..31)."),
        map_dir: Path = MAP_OPTION,
        as_json: bool = typer.Option(False, "--json", help="Print the plan as a JSON object."),
    ) -> None:
        """Plan the waypoint sequence from START to TARGET (Dijkstra, length x cost)."""
        try:
            files = load_map(map_dir)
        except FileProblem as exc:
            typer.echo(f"robias: error: {exc}", err=True)
            raise typer.Exit(2) from None
        wp = files.waypoints
        for path, diags in ((files.world_path, files.world.diagnostics),
                            (files.interpoints_path, wp.diagnostics)):
            problem = error_summary(path, diags)
            if problem:
                typer.echo(f"robias: error: {problem}", err=True)
                raise typer.Exit(1)
        try:
            p = plan(build_graph(wp), start, target)
        except PlanError as exc:
            stations = wp.stations
            extra = (f" (the stations are {', '.join(map(str, stations))})"
                     if exc.reason == "unknown" and stations else "")
            if as_json:
                typer.echo(json.dumps({"error": str(exc), "reason": exc.reason,
                                       "point": exc.point}, indent=2))
            typer.echo(f"robias: error: {exc}{extra}", err=True)
            raise typer.Exit(1) from None
        if as_json:
            typer.echo(json.dumps({"start": start, "target": target, **p.to_dict()}, indent=2))
        else:
            typer.echo(format_plan(p, start, target))
