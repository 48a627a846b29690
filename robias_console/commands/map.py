"""``robias map``: the floor as ASCII art (or Braille), stations numbered."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import typer

from core.interpoints import Waypoints
from core.world import World
from robias_console.commands._run import MAP_OPTION
from robias_console.commands.validate import error_summary
from robias_console.mapfiles import load_map
from robias_console.mapview import Canvas, Viewport
from robias_console.textfile import FileProblem

STYLE_WALL, STYLE_HIDDEN, STYLE_EDGE, STYLE_POINT, STYLE_LABEL = range(1, 6)


def content_bounds(world: World, waypoints: Waypoints | None = None
                   ) -> tuple[float, float, float, float]:
    """The rectangle (m) holding the world's segments other than its border, and the
    waypoints; the world rectangle when there is nothing else."""
    segs = world.segments
    W, H = world.width, world.height
    eps = 1e-6

    def along(a: int, b: int, v: float) -> np.ndarray:
        return (np.abs(segs[:, a] - v) < eps) & (np.abs(segs[:, b] - v) < eps)

    border = along(0, 2, 0.0) | along(0, 2, W) | along(1, 3, 0.0) | along(1, 3, H)
    inner = segs[~border]
    xs = [inner[:, 0], inner[:, 2]]
    ys = [inner[:, 1], inner[:, 3]]
    if waypoints is not None and waypoints.points:
        xs.append(np.array([p.x for p in waypoints.points.values()]))
        ys.append(np.array([p.y for p in waypoints.points.values()]))
    x, y = np.concatenate(xs), np.concatenate(ys)
    if x.size == 0:
        return world.bounds
    return (float(max(x.min(), 0.0)), float(max(y.min(), 0.0)),
            float(min(x.max(), W)), float(min(y.max(), H)))


def draw_floor(canvas: Canvas, vp: Viewport, world: World, waypoints: Waypoints | None,
               graph: bool = False) -> None:
    """Walls (table tops and other sensor-invisible solids dotted), optionally the waypoint
    graph, then the station numbers and the start marker ``@``."""
    seen = world.laser_visible | world.sonar_visible
    canvas.segments(world.segments[~seen], vp, style=STYLE_HIDDEN,
                    char=None if canvas.braille else ":")
    canvas.segments(world.segments[seen], vp, style=STYLE_WALL)
    if waypoints is None:
        return
    pts = waypoints.points
    if graph:
        e = [(pts[x.a].x, pts[x.a].y, pts[x.b].x, pts[x.b].y) for x in waypoints.edges
             if x.a in pts and x.b in pts]
        canvas.segments(np.array(e).reshape(-1, 4), vp, style=STYLE_EDGE, char=".")
        inter = np.array([(p.x, p.y) for p in pts.values() if p.is_intermediate]).reshape(-1, 2)
        canvas.points(inter, vp, style=STYLE_POINT, char="*")
    for n in waypoints.stations:
        p = pts[n]
        canvas.text_at(p.x, p.y, str(n), vp, style=STYLE_LABEL, centred=True)
    if 1 in pts:
        canvas.text_at(pts[1].x, pts[1].y, "@", vp, style=STYLE_LABEL)


def register(app: typer.Typer) -> None:
    @app.command("map")
    def map_cmd(
        width: int = typer.Option(None, "--width", min=10, max=2000,
                                  help="Columns \\[default: the terminal's width]."),
        height: int = typer.Option(None, "--height", min=4, max=1000,
                                   help="Rows \\[default: what the floor needs, at most the "
                                   "terminal's height]."),
        braille: bool = typer.Option(False, "--braille", help="Draw with Braille dots "
                                     "(2 x 4 per character)."),
        graph: bool = typer.Option(False, "--graph", help="Also draw the waypoint graph."),
        map_dir: Path = MAP_OPTION,
    ) -> None:
        """Print the floor plan with the stations numbered (@ is the start point).

        Exit 0 with a map, 1 when the world file has errors, 2 when a file cannot be read.
        """
        try:
            files = load_map(map_dir)
        except FileProblem as exc:
            typer.echo(f"robias: error: {exc}", err=True)
            raise typer.Exit(2) from None
        problem = error_summary(files.world_path, files.world.diagnostics)
        if problem:  # the walls cannot be drawn (waypoint errors still leave a useful map)
            typer.echo(f"robias: error: {problem}", err=True)
            raise typer.Exit(1)
        term = shutil.get_terminal_size((100, 30))
        cols = width if width is not None else max(term.columns, 10)
        bounds = content_bounds(files.world, files.waypoints)
        if height is not None:
            rows = height
        else:
            rows = Viewport.rows_for(bounds, cols)
            if width is None:
                rows = min(rows, max(term.lines - 2, 4))
        vp = Viewport.fit(bounds, cols, rows)
        canvas = Canvas(cols, rows, braille=braille)
        draw_floor(canvas, vp, files.world, files.waypoints, graph=graph)
        typer.echo(canvas.render())
        typer.echo(f"{files.world_path.name} + {files.interpoints_path.name}: stations "
                   f"numbered, @ start; 1 column = {vp.scale:.3g} m")
