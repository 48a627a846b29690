"""``robias export aria|ros-map|nav2-route``: the floor in the formats other tools read.

- ``aria``: an ARIA ``.map`` (MobileSim/AMRISim, Mapper3, ARNL), lines and goals;
- ``ros-map``: a ``map_server`` occupancy map, PGM image + YAML;
- ``nav2-route``: the waypoint graph as a Nav2 Route Server GeoJSON graph.

Exit 0 when the files were written, 1 when the map has errors, 2 when a file cannot be
read or written. Formats and choices: ``docs/interop.md``.
"""

from __future__ import annotations

from pathlib import Path

import typer

from robias_console.commands._run import MAP_OPTION, fail
from robias_console.commands.validate import error_summary
from robias_console.interop.output import OutputProblem, describe, write_atomic
from robias_console.mapfiles import MapFiles, load_map
from robias_console.textfile import FileProblem

export_app = typer.Typer(
    name="export", no_args_is_help=True,
    help="Write the floor as an ARIA map, a ROS occupancy map or a Nav2 route graph.")


def _load(map_dir: Path | None, need_waypoints: bool) -> MapFiles:
    try:
        files = load_map(map_dir)
    except FileProblem as exc:
        fail(str(exc), 2)
    problem = error_summary(files.world_path, files.world.diagnostics)
    if not problem and need_waypoints:
        problem = error_summary(files.interpoints_path, files.waypoints.diagnostics)
    if problem:
        fail(problem, 1)
    return files


def _write(path: Path, data: bytes) -> None:
    try:
        size = write_atomic(path, data)
    except OutputProblem as exc:
        fail(str(exc), 2)
    typer.echo(describe(path, size))


@export_app.command("aria")
def export_aria(
    out: Path = typer.Option(None, "--out", help="The .map file to write \\[default: the "
                             "world's name with .map, in the current folder].", dir_okay=False),
    map_dir: Path = MAP_OPTION,
) -> None:
    """Write the world and stations as an ARIA .map that MobileSim/AMRISim loads.

    Walls become LINES, sensor-invisible solids (table tops) ForbiddenLines, point 1 the
    RobotHome where the simulator puts the robot, stations Goal/GoalWithHeading objects.
    """
    from robias_console.interop.aria import aria_from_map
    from robias_console.interop.aria_file import format_aria

    files = _load(map_dir, need_waypoints=True)
    path = out if out is not None else Path(files.world_path.stem + ".map")
    _write(path, format_aria(aria_from_map(files)).encode("ascii", "replace"))


@export_app.command("ros-map")
def export_ros_map(
    resolution: float = typer.Option(0.05, "--resolution", min=0.005, max=10.0,
                                     help="Metres per cell."),
    out: Path = typer.Option(Path("."), "--out", help="Folder to write NAME.pgm and "
                             "NAME.yaml into.", file_okay=False),
    map_dir: Path = MAP_OPTION,
) -> None:
    """Write the world as a ROS occupancy map (PGM P5 + YAML) for map_server/nav2_map_server.

    Walls and table tops are occupied (black), the rest of the world free (white); origin
    [0, 0, 0] is the world's lower-left corner, the image's first row its top.
    """
    from robias_console.interop.ros_map import occupancy, pgm_bytes, yaml_text

    files = _load(map_dir, need_waypoints=False)
    if not out.is_dir():
        fail(f"{out}: no such folder", 2)
    stem = files.world_path.stem
    grid = occupancy(files.world, resolution)
    _write(out / f"{stem}.pgm", pgm_bytes(grid, f"{files.world_path.name} at {resolution} m"))
    _write(out / f"{stem}.yaml", yaml_text(f"{stem}.pgm", resolution).encode("ascii"))


@export_app.command("nav2-route")
def export_nav2_route(
    out: Path = typer.Option(None, "--out", help="The GeoJSON file to write \\[default: "
                             "the world's name with .geojson, in the current folder].",
                             dir_okay=False),
    map_dir: Path = MAP_OPTION,
) -> None:
    """Write the waypoint graph as a Nav2 Route Server GeoJSON graph (map frame, metres).

    Points become nodes (id = point number; kind, final angle and localization hint in
    their metadata), each edge two directed edges whose cost is our planner's weight
    (length x relative cost, not overridable), doors in the edges' metadata.
    """
    import json

    from robias_console.interop.nav2_route import route_from_waypoints

    files = _load(map_dir, need_waypoints=True)
    path = out if out is not None else Path(files.world_path.stem + ".geojson")
    graph = route_from_waypoints(files.waypoints, name=files.world_path.stem)
    _write(path, (json.dumps(graph, indent=1) + "\n").encode("utf-8"))


def register(app: typer.Typer) -> None:
    app.add_typer(export_app)
