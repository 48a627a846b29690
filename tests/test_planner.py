"""Waypoint planning: Dijkstra over the waypoint graph, weight = length x relative cost."""

from __future__ import annotations

import math

import networkx as nx
import pytest

from core.interpoints import Orientation, parse_interpoints
from core.planner import (
    Plan,
    PlanError,
    build_graph,
    plan,
    plan_waypoints,
    without_edge,
    without_point_edges,
)

# The thesis' Fig. 15: from 1 to 2 either along a corridor (a detour north, cost 1.0) or
# straight through a room with chairs and tables (shorter, but cost 1.5).
COST_EXAMPLE = """
1 0 5000
2 10000 5000
32 2000 8000
33 8000 8000
34 5000 5000
EDGE 1 32
EDGE 32 33
EDGE 33 2
EDGE 1 34 1.5
EDGE 34 2 1.5
"""


def test_longer_corridor_route_is_preferred_over_a_costly_room():
    p = plan(build_graph(parse_interpoints(COST_EXAMPLE)), 1, 2)
    assert p.points == (1, 32, 33, 2)
    assert p.metric_length > 10.0  # longer than the 10 m through the room


def test_room_route_wins_when_its_cost_is_lowered():
    text = COST_EXAMPLE.replace("1.5", "1.1")
    assert plan(build_graph(parse_interpoints(text)), 1, 2).points == (1, 34, 2)


def test_weight_is_length_times_cost():
    p = plan(build_graph(parse_interpoints(COST_EXAMPLE)), 1, 34)
    assert p.weighted_length == pytest.approx(7.5)
    assert p.metric_length == pytest.approx(5.0)


def test_edges_are_undirected():
    g = build_graph(parse_interpoints(COST_EXAMPLE))
    assert plan(g, 2, 1).points == (2, 33, 32, 1)


def test_graph_nodes_carry_positions_and_edges_carry_weights():
    g = build_graph(parse_interpoints(COST_EXAMPLE))
    assert g.nodes[34]["x"] == pytest.approx(5.0)
    assert g.edges[1, 34]["weight"] == pytest.approx(7.5)
    assert g.edges[1, 34]["cost"] == 1.5


def test_doors_crossed_are_reported_in_travel_order_with_their_edge():
    text = ("1 0 0\n32 0 3000\n33 0 6000\n2 0 9000\nEDGE 1 32 1.0 DOOR 0 1500 HORIZONTAL\n"
            "EDGE 32 33\nEDGE 33 2 1.0 DOOR 0 7500 HORIZONTAL\n")
    p = plan(build_graph(parse_interpoints(text)), 2, 1)
    assert [e for e, _ in p.doors] == [(2, 33), (32, 1)]
    assert p.doors[0][1].y == pytest.approx(7.5)
    assert p.doors[0][1].orientation is Orientation.HORIZONTAL


def test_ties_give_the_lexicographically_smallest_sequence():
    # a square: 1 -> 2 through 33 or through 32, both 2 m long
    text = "1 0 0\n2 1000 1000\n33 1000 0\n32 0 1000\nEDGE 1 33\nEDGE 33 2\nEDGE 1 32\nEDGE 32 2\n"
    assert plan(build_graph(parse_interpoints(text)), 1, 2).points == (1, 32, 2)


def test_plan_does_not_depend_on_the_order_of_the_file_lines():
    lines = [x for x in COST_EXAMPLE.strip().splitlines()]
    shuffled = "\n".join(reversed(lines))
    a = plan(build_graph(parse_interpoints(COST_EXAMPLE)), 1, 2)
    b = plan(build_graph(parse_interpoints(shuffled)), 1, 2)
    assert a == b


def test_plan_to_itself_is_one_point():
    p = plan(build_graph(parse_interpoints(COST_EXAMPLE)), 2, 2)
    assert p == Plan((2,), 0.0, 0.0, ())


def test_unknown_target_is_a_plan_error():
    with pytest.raises(PlanError) as exc:
        plan(build_graph(parse_interpoints(COST_EXAMPLE)), 1, 99)
    assert exc.value.reason == "unknown" and exc.value.point == 99


def test_unknown_start_is_a_plan_error():
    with pytest.raises(PlanError, match="start point 7"):
        plan(build_graph(parse_interpoints(COST_EXAMPLE)), 7, 2)


def test_unreachable_target_is_a_plan_error():
    wp = parse_interpoints(COST_EXAMPLE + "3 20000 5000\n")
    with pytest.raises(PlanError) as exc:
        plan(build_graph(wp), 1, 3)
    assert exc.value.reason == "unreachable"


def test_without_edge_removes_it_on_a_copy():
    g = build_graph(parse_interpoints(COST_EXAMPLE))
    h = without_edge(g, 33, 32)
    assert not h.has_edge(32, 33) and g.has_edge(32, 33)
    assert plan(h, 1, 2).points == (1, 34, 2)


def test_without_point_edges_isolates_the_point_on_a_copy():
    g = build_graph(parse_interpoints(COST_EXAMPLE))
    h = without_point_edges(g, 34)
    assert 34 in h and h.degree(34) == 0
    assert g.degree(34) == 2


def test_graph_edits_of_missing_things_are_harmless_copies():
    g = build_graph(parse_interpoints(COST_EXAMPLE))
    assert nx.utils.graphs_equal(without_edge(g, 1, 2), g)
    assert without_point_edges(g, 99) is not g


def test_build_graph_skips_edges_to_undeclared_points_and_self_loops():
    wp = parse_interpoints("1 0 0\n2 1000 0\nEDGE 1 2\nEDGE 1 5\nEDGE 2 2\n")
    g = build_graph(wp)
    assert sorted(g.edges) == [(1, 2)]


def test_first_of_repeated_edges_wins():
    wp = parse_interpoints("1 0 0\n2 1000 0\nEDGE 1 2 1.2\nEDGE 2 1 1.4\n")
    assert build_graph(wp).edges[1, 2]["cost"] == 1.2


def test_plan_waypoints_is_plan_on_the_built_graph():
    wp = parse_interpoints(COST_EXAMPLE)
    assert plan_waypoints(wp, 1, 2) == plan(build_graph(wp), 1, 2)


def test_plan_dict_is_json_ready():
    d = plan(build_graph(parse_interpoints(COST_EXAMPLE)), 1, 2).to_dict()
    assert d["points"] == [1, 32, 33, 2]
    assert math.isclose(d["metric_length"], 2 * math.hypot(2, 3) + 6)
