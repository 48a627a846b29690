"""A map folder's texts are parsed once per process (robias_console.mapfiles.parse_map)."""

from __future__ import annotations

from robias_console.mapfiles import load_map, parse_map
from robias_console.paths import default_map_dir


def test_a_map_folder_is_parsed_once_per_process_for_the_same_texts():
    a, b = load_map(default_map_dir()), load_map(default_map_dir())
    assert a.world is b.world and a.waypoints is b.waypoints
    world, _ = parse_map(a.world_text + "\n; edited", a.interpoints_text)
    assert world is not a.world and world.segments.tolist() == a.world.segments.tolist()
