"""A map folder's world and waypoint files, read and parsed (no checks beyond parsing)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from core.interpoints import Waypoints, parse_interpoints
from core.world import World, parse_world
from robias_console.paths import default_map_dir, interpoints_file, world_file
from robias_console.textfile import FileProblem, read_text


@dataclass(frozen=True)
class MapFiles:
    """A map folder's files: their paths, texts and parsed contents."""

    world_path: Path
    interpoints_path: Path
    world_text: str
    interpoints_text: str
    world: World
    waypoints: Waypoints


def load_map(map_dir: Path | None) -> MapFiles:
    """Read and parse the world and waypoint files of ``map_dir`` (default: the IAS floor).

    Raises
    ------
    FileProblem
        When the folder or either file cannot be read.
    """
    md = map_dir if map_dir is not None else default_map_dir()
    if not md.is_dir():
        if md.exists():
            import os

            from robias_console.textfile import kind_of

            what = "a file" if md.is_file() else kind_of(os.stat(md).st_mode)
            raise FileProblem(f"{md}: is {what}, not a map folder (expected a folder with "
                              "a .wld file and interpoints.txt)")
        raise FileProblem(f"{md}: no such map folder")
    wpath, ipath = world_file(md), interpoints_file(md)
    wtext, itext = read_text(wpath), read_text(ipath)
    world, waypoints = parse_map(wtext, itext)
    return MapFiles(wpath, ipath, wtext, itext, world, waypoints)


@lru_cache(maxsize=4)
def parse_map(world_text: str, interpoints_text: str) -> tuple[World, Waypoints]:
    """The world and the waypoints (checked against it) of these texts; parsed once per
    process for the same texts (both models are immutable), so that a campaign worker
    parses the map once, not once per run, and still sees a file that changed."""
    world = parse_world(world_text)
    return world, parse_interpoints(interpoints_text, world)
