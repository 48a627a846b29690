"""Semantic checks of waypoint files: the graph, and the graph against the world.

The base map is a 10 x 6 m floor: a corridor (y 3..6 m) above a room (y 0..3 m), a door
gap at x 4..5 m in the wall between them, and a 1 x 1 m cupboard in the room.
"""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

from core import checks, interpoints, worldchecks
from core import world as world_module
from core.freespace import free_space
from core.interpoints import parse_interpoints
from core.world import parse_world

WORLD = """width 10000
height 6000
0 0 10000 0
10000 0 10000 6000
10000 6000 0 6000
0 6000 0 0
0 3000 4000 3000
5000 3000 10000 3000
7000 1000 8000 1000
8000 1000 8000 2000
8000 2000 7000 2000
7000 2000 7000 1000
position 2000 4500 0
"""
POINTS = """1 2000 4500 0 CORRIDOR 3000 HORIZONTAL
2 2000 1500 90 WALL 0 HORIZONTAL
32 4500 4500 0 WALL 6000 HORIZONTAL
33 4500 1500 0 CORNER
EDGE 1 32
EDGE 32 33 1.0 DOOR 4500 3000 HORIZONTAL
EDGE 33 2 1.2
CORNER 7000 2000 315 CONVEX
CORNER 0 0 225 CONCAVE
"""


def world():
    return parse_world(WORLD)


def diags(points: str, with_world: bool = True):
    return parse_interpoints(points, world() if with_world else None).diagnostics


def codes(points: str, with_world: bool = True) -> list[str]:
    return [d.code for d in diags(points, with_world)]


def changed(old: str, new: str) -> str:
    assert old in POINTS
    return POINTS.replace(old, new)


def test_base_map_is_clean():
    assert world().diagnostics == ()
    assert codes(POINTS) == []


# ------------------------------------------------------------------ graph


def test_reserved_number_is_an_error():
    assert "E301" in codes(POINTS + "0 3000 4500\n")
    assert "E301" in codes(POINTS + "-4 3000 4500\n")


def test_duplicate_point_is_an_error_naming_the_first_line():
    d = [d for d in diags(POINTS + "2 2500 1500\n") if d.code == "E302"]
    assert len(d) == 1 and "line 2" in d[0].message


def test_first_declaration_of_a_duplicate_point_counts():
    wp = parse_interpoints(POINTS + "2 2500 1500\n")
    assert wp.points[2].x == pytest.approx(2.0)


def test_missing_start_point_is_an_error():
    assert "E303" in codes(changed("1 2000 4500 0", "3 2000 4500 0").replace("EDGE 1 32",
                                                                            "EDGE 3 32"))


def test_edge_to_an_undeclared_point_is_an_error():
    assert "E304" in codes(POINTS + "EDGE 33 77\n")


def test_self_loop_is_an_error():
    assert "E305" in codes(POINTS + "EDGE 33 33\n")


def test_same_edge_with_another_cost_is_an_error():
    assert "E306" in codes(POINTS + "EDGE 2 33 1.1\n")


def test_repeated_identical_edge_is_a_warning():
    assert "W307" in codes(POINTS + "EDGE 2 33 1.2\n")


@pytest.mark.parametrize("cost", ["0.8", "1.6", "3"])
def test_cost_outside_the_advice_is_a_warning(cost):
    assert "W308" in codes(changed("EDGE 33 2 1.2", f"EDGE 33 2 {cost}"))


@pytest.mark.parametrize("cost", ["1.0", "1.2", "1.5"])
def test_cost_inside_the_advice_is_fine(cost):
    assert codes(changed("EDGE 33 2 1.2", f"EDGE 33 2 {cost}")) == []


def test_station_unreachable_from_the_start_is_a_warning():
    assert "W309" in codes(changed("EDGE 33 2 1.2\n", ""))


def test_point_on_no_edge_is_a_warning():
    assert codes(POINTS + "34 3000 4500 0\n").count("W310") == 1


def test_edge_longer_than_5_m_is_a_warning():
    text = changed("EDGE 1 32", "EDGE 1 32\n34 8000 4500\nEDGE 1 34")
    assert "W311" in codes(text, with_world=False)


def test_edge_shorter_than_1_m_is_a_warning():
    text = POINTS + "34 2000 5200 0\nEDGE 1 34\n"
    assert "W312" in codes(text)


def test_points_closer_than_1_m_are_a_warning():
    text = POINTS + "34 2500 4900 0\nEDGE 32 34\n"
    assert "W313" in codes(text)


def test_repeated_corner_is_a_warning():
    assert "W314" in codes(POINTS + "CORNER 7000 2000 315 CONVEX\n")


def test_corner_point_without_any_corner_in_range_is_a_warning_without_world():
    text = "\n".join(x for x in POINTS.splitlines() if not x.startswith("CORNER"))
    assert "W315" in codes(text, with_world=False)


def test_door_edge_point_off_the_door_centre_is_a_warning():
    text = changed("33 4500 1500", "33 4800 1500")
    d = [d for d in diags(text, with_world=False) if d.code == "W316"]
    assert len(d) == 1 and "point 33" in d[0].message


def test_intermediate_point_without_localization_is_a_warning():
    assert codes(changed("33 4500 1500 0 CORNER", "33 4500 1500"), with_world=False) == [
        "W317"]


def test_stations_need_no_localization():
    assert codes(changed("2 2000 1500 90 WALL 0 HORIZONTAL", "2 2000 1500 90")) == []


# ------------------------------------------------------------------ world


def test_point_outside_the_world_is_an_error():
    assert "E401" in codes(changed("2 2000 1500", "2 12000 1500"))


def test_point_inside_the_robot_radius_of_a_wall_is_an_error():
    d = [d for d in diags(changed("2 2000 1500", "2 2000 200")) if d.code == "E402"]
    assert len(d) == 1 and "0.20 m" in d[0].message


def test_point_with_little_clearance_is_a_warning():
    assert "W403" in codes(changed("2 2000 1500", "2 2000 350"))


def test_point_with_enough_clearance_is_fine():
    assert "W403" not in codes(changed("2 2000 1500", "2 2000 450"))


def test_edge_through_a_wall_is_an_error():
    text = changed("EDGE 32 33 1.0 DOOR 4500 3000 HORIZONTAL", "EDGE 32 33\nEDGE 1 2")
    d = [d for d in diags(text) if d.code == "E404"]
    assert len(d) == 1 and "0 3000 4000 3000" in d[0].message


def test_edge_through_a_table_top_is_an_error_too():
    text = WORLD.replace("position", ";@visible none\n2500 1000 2500 2000\n;@visible all\n"
                         "position")
    wp = parse_interpoints(POINTS, parse_world(text))
    assert "E404" in [d.code for d in wp.diagnostics]


def test_door_centre_not_in_a_gap_is_an_error():
    assert "E405" in codes(changed("DOOR 4500 3000", "DOOR 3500 3000"))


def test_door_with_the_wrong_orientation_is_an_error():
    assert "E405" in codes(changed("DOOR 4500 3000 HORIZONTAL", "DOOR 4500 3000 VERTICAL"))


def test_edge_not_passing_its_door_is_an_error():
    text = changed("EDGE 33 2 1.2", "EDGE 33 2 1.2 DOOR 4500 3000 HORIZONTAL")
    assert "E406" in codes(text)


def test_door_centre_off_the_middle_of_its_gap_is_a_warning():
    text = changed("32 4500 4500", "32 4300 4500").replace("33 4500 1500", "33 4300 1500")
    text = text.replace("DOOR 4500 3000", "DOOR 4300 3000")
    assert codes(text) == ["W407"]


def test_corridor_point_off_centre_is_an_error():
    d = [d for d in diags(changed("1 2000 4500", "1 2000 4300")) if d.code == "E408"]
    assert len(d) == 1 and "y = 4500" in d[0].hint


def test_corridor_width_disagreeing_with_the_walls_is_an_error():
    d = [d for d in diags(changed("CORRIDOR 3000", "CORRIDOR 2400")) if d.code == "E409"]
    assert len(d) == 1 and "CORRIDOR 3000" in d[0].hint


def test_corridor_without_walls_is_an_error():
    text = changed("CORRIDOR 3000 HORIZONTAL", "CORRIDOR 3000 VERTICAL")
    assert "E409" in codes(text)


def test_corridor_measured_across_a_door_gap_still_finds_the_walls():
    # point 32 stands above the door gap: 3 of the 5 rays hit the wall beside it
    text = changed("32 4500 4500 0 WALL 6000 HORIZONTAL", "32 4500 4500 0 CORRIDOR 3000 "
                   "HORIZONTAL")
    assert codes(text) == []


def test_wall_coordinate_with_no_wall_is_an_error():
    assert "E410" in codes(changed("WALL 6000 HORIZONTAL", "WALL 5000 HORIZONTAL"))


def test_wall_coordinate_of_the_wrong_orientation_is_an_error():
    assert "E410" in codes(changed("WALL 6000 HORIZONTAL", "WALL 6000 VERTICAL"))


def test_wall_hidden_behind_another_wall_is_an_error():
    # from the room, y = 6000 (the corridor's far wall) is behind the y = 3000 wall
    assert "E410" in codes(changed("2 2000 1500 90 WALL 0", "2 2000 1500 90 WALL 6000"))


def test_corner_nowhere_in_the_world_is_an_error():
    d = [d for d in diags(changed("CORNER 7000 2000", "CORNER 7500 2000")) if d.code == "E411"]
    assert len(d) == 1 and "no two walls" in d[0].message


def test_corner_with_the_wrong_orientation_is_an_error():
    assert "E411" in codes(changed("CORNER 7000 2000 315", "CORNER 7000 2000 45"))


def test_convex_corner_declared_concave_is_an_error():
    # the same two walls, but the solid said to be on the room's side
    d = [d for d in diags(changed("CORNER 7000 2000 315 CONVEX", "CORNER 7000 2000 135 CONCAVE"))
         if d.code == "E411"]
    assert len(d) == 1 and "CONVEX" in d[0].hint


def test_concave_room_corner_is_accepted():
    assert codes(POINTS + "CORNER 10000 0 315 CONCAVE\n") == []


def test_corner_point_seeing_no_declared_corner_is_a_warning():
    text = "\n".join(x for x in POINTS.splitlines() if not x.startswith("CORNER 7000"))
    text = text.replace("CORNER 0 0 225 CONCAVE", "CORNER 0 6000 135 CONCAVE")
    assert "W412" in codes(text)


def test_start_point_away_from_the_world_position_is_a_warning():
    assert "W413" in codes(changed("1 2000 4500 0", "1 2000 4500 90"))


def test_point_inside_furniture_is_an_error():
    # the middle of the cupboard is 0.5 m from its sides: clearance alone would pass it
    text = POINTS.replace("EDGE 33 2 1.2", "EDGE 33 2 1.2\n34 7500 1500 0\nEDGE 33 34")
    assert "E414" in codes(text)


def test_edge_through_a_declared_door_without_door_is_a_warning():
    text = POINTS + "34 4500 3900 0\n35 4500 2100 0\nEDGE 32 34\nEDGE 34 35\nEDGE 35 33\n"
    assert "W415" in codes(text)


def test_world_checks_are_skipped_without_a_world():
    assert codes(changed("2 2000 1500", "2 2000 200"), with_world=False) == []


def test_semantic_diagnostics_point_at_the_offending_token():
    d = next(d for d in diags(changed("CORRIDOR 3000", "CORRIDOR 2400")) if d.code == "E409")
    line = changed("CORRIDOR 3000", "CORRIDOR 2400").splitlines()[0]
    assert line[d.col - 1:d.end_col - 1] == "2400"


def test_free_space_separates_closed_rooms():
    fs = free_space(world())
    assert fs.label_at(2.0, 4.5) == fs.label_at(2.0, 1.5)  # through the door
    assert fs.label_at(7.5, 1.5) != fs.label_at(2.0, 1.5)  # inside the cupboard
    assert fs.label_at(-1.0, 1.0) == -1


def test_a_world_of_absurd_size_is_checked_without_exhausting_memory():
    w = parse_world("width 9999999999999999999999\nheight 30000\n0 0 1000 0\n")
    assert parse_interpoints(POINTS, w).diagnostics


# ------------------------------------------------------------------ the code tables


def _documented(module) -> set[str]:
    return set(re.findall(r"^([EW]\d{3})  ", module.__doc__, flags=re.MULTILINE))


def _emitted(module) -> set[str]:
    return set(re.findall(r'"([EW]\d{3})"', inspect.getsource(module)))


def test_every_emitted_code_is_documented_and_every_documented_code_is_emitted():
    for module in (world_module, interpoints, checks, worldchecks):
        assert _emitted(module) == _documented(module), module.__name__


def test_codes_are_1xx_world_2xx_syntax_3xx_graph_4xx_against_the_world():
    areas = {world_module: "1", interpoints: "2", checks: "34", worldchecks: "4"}
    for module, digits in areas.items():
        for code in _documented(module):
            assert code[1] in digits, code


def test_every_documented_code_has_a_test():
    here = Path(__file__).resolve().parent
    text = "".join((here / f).read_text() for f in (
        "test_world.py", "test_interpoints.py", "test_checks.py"))
    for module in (world_module, interpoints, checks, worldchecks):
        for code in _documented(module):
            assert f'"{code}"' in text, code


def test_absurd_coordinates_are_checked_without_overflow():
    w = parse_world("width 1e300\nheight 5\n0 0 1e300 5\n")
    wp = parse_interpoints("1 1 1\n2 1e299 2 0\n32 1e299 900 0\nEDGE 1 2\n", w)
    assert "W313" in [d.code for d in wp.diagnostics]
