"""Properties of the IAS second floor shipped in maps/ias/ (DESIGN 4.3)."""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import pytest

from core.interpoints import Waypoints, parse_interpoints
from core.planner import PlanError, build_graph, plan, without_edge, without_point_edges
from core.world import World, parse_world

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "maps" / "ias"
PRINTED = Path(__file__).resolve().parent / "data" / "printed_lines.txt"


def _content(line: str) -> str:
    return " ".join(line.split(";", 1)[0].split())


def _printed() -> list[tuple[str, str]]:
    section, out = None, []
    for raw in PRINTED.read_text().splitlines():
        if not raw.strip() or raw.startswith("#"):
            continue
        m = re.fullmatch(r"\[(.+)\]", raw.strip())
        if m:
            section = m.group(1)
            continue
        out.append((section, _content(raw)))
    return out


@cache
def world() -> World:
    return parse_world((MAP / "Ias.wld").read_text())


@cache
def waypoints() -> Waypoints:
    return parse_interpoints((MAP / "interpoints.txt").read_text(), world())


@pytest.mark.parametrize(("name", "line"), _printed(), ids=lambda v: v)
def test_every_printed_line_is_in_the_map(name, line):
    lines = {_content(x) for x in (MAP / name).read_text().splitlines()}
    assert line in lines


def test_printed_lines_file_covers_all_four_listings():
    names = [n for n, _ in _printed()]
    assert names.count("Ias.wld") >= 30 and names.count("interpoints.txt") >= 65


def test_world_file_is_clean():
    assert world().diagnostics == ()


def test_world_size_and_start_pose_are_the_thesis_ones():
    w = world()
    assert (w.width, w.height) == pytest.approx((37.2, 30.0))
    assert (w.start.x, w.start.y) == pytest.approx((21.6, 9.6))
    assert abs(abs(w.start.theta) - 3.14159265) < 1e-6


def test_waypoint_file_validates_without_errors_or_warnings():
    assert waypoints().diagnostics == ()


def test_every_station_is_reachable_from_the_start():
    g = build_graph(waypoints())
    for s in waypoints().stations:
        assert plan(g, 1, s).points[-1] == s


def test_stations_are_two_to_ten():
    assert waypoints().stations == list(range(2, 11))


def test_plan_to_station_nine_is_the_corridor_and_east_door_route():
    p = plan(build_graph(waypoints()), 1, 9)
    assert p.points == (1, 32, 33, 34, 42, 41, 40, 46, 9)
    assert [e for e, _ in p.doors] == [(34, 42)]


def test_closed_east_door_of_prozesslabor_leaves_the_west_door():
    g = without_edge(build_graph(waypoints()), 34, 42)
    p = plan(g, 1, 9)
    assert (37, 38) in p.edges
    assert [(d.x, d.y) for _, d in p.doors] == [pytest.approx((1.8, 8.35))]


def test_closed_west_door_of_prozesslabor_leaves_the_east_door():
    g = without_edge(build_graph(waypoints()), 38, 37)
    p = plan(g, 1, 4)
    assert (34, 42) in p.edges


def test_prozesslabor_stations_survive_either_door_closed():
    g = build_graph(waypoints())
    for door_edge in ((34, 42), (38, 37)):
        closed = without_edge(g, *door_edge)
        for s in (4, 5, 6, 7, 8, 9):
            assert plan(closed, 1, s).points[-1] == s


def test_pc_labor_has_a_single_door():
    g = without_point_edges(build_graph(waypoints()), 43)
    with pytest.raises(PlanError, match="cannot be reached"):
        plan(g, 1, 2)


def test_every_door_is_in_a_gap_of_the_y_8400_wall():
    doors = [e.door for e in waypoints().edges if e.door is not None]
    assert sorted((d.x, d.y) for d in doors) == pytest.approx(
        [(1.8, 8.35), (12.6, 8.35), (16.2, 8.35)])


def test_far_face_of_the_partition_is_no_wall_for_point_44():
    # DESIGN 4.3: point 44 (west of the partition) sees its face at 14350, not 14450
    text = (MAP / "interpoints.txt").read_text().replace("44 12600 5700 0 WALL 14350",
                                                         "44 12600 5700 0 WALL 14450")
    d = [d for d in parse_interpoints(text, world()).diagnostics if d.code == "E410"]
    assert len(d) == 1 and "14350" in d[0].hint


def test_near_face_of_the_partition_for_point_3_is_14450():
    text = (MAP / "interpoints.txt").read_text().replace("3 16300 2500 90 WALL 14450",
                                                         "3 16300 2500 90 WALL 14350")
    assert "E410" in [d.code for d in parse_interpoints(text, world()).diagnostics]
