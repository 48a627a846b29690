"""``robias export nav2-route``: the waypoint graph as a Nav2 Route Server GeoJSON graph.

Checked against the fields the Route Server's ``GeoJsonGraphFileLoader`` reads (every
``Point`` a node with ``properties.id``; every ``LineString`` a directed edge with ``id``,
``startid``, ``endid``, ``cost``, ``overridable``), planned on by a Dijkstra over the file
alone, and read back into our planner, which must make the same plans.
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import networkx as nx
import pytest
from typer.testing import CliRunner

from core.interpoints import parse_interpoints
from core.planner import plan_waypoints
from core.world import parse_world
from robias_console.cli import app
from robias_console.interop.nav2_route import RouteFormatError, waypoints_from_route

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "maps" / "ias"
runner = CliRunner()


@pytest.fixture(scope="module")
def waypoints():
    world = parse_world((MAP / "Ias.wld").read_text())
    return parse_interpoints((MAP / "interpoints.txt").read_text(), world)


@pytest.fixture(scope="module")
def graph(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("nav2") / "ias.geojson"
    r = runner.invoke(app, ["export", "nav2-route", "--out", str(out)])
    assert r.exit_code == 0, r.output
    return json.loads(out.read_text())


def nodes_and_edges(graph: dict) -> tuple[list[dict], list[dict]]:
    feats = graph["features"]
    return ([f for f in feats if f["geometry"]["type"] == "Point"],
            [f for f in feats if f["geometry"]["type"] in ("LineString", "MultiLineString")])


def test_nav2_route_has_the_fields_the_route_server_loader_reads(graph, waypoints):
    assert graph["type"] == "FeatureCollection"
    nodes, edges = nodes_and_edges(graph)
    assert len(nodes) + len(edges) == len(graph["features"])
    node_ids = [f["properties"]["id"] for f in nodes]
    assert sorted(node_ids) == sorted(waypoints.points)
    for f in nodes:
        assert f["type"] == "Feature" and f["properties"]["frame"] == "map"
        assert len(f["geometry"]["coordinates"]) == 2
    ids = set(node_ids)
    for f in edges:
        p = f["properties"]
        assert isinstance(p["id"], int) and p["id"] >= 0 and p["id"] not in ids
        ids.add(p["id"])
        assert p["startid"] in node_ids and p["endid"] in node_ids
        assert isinstance(p["cost"], float) and p["overridable"] is False
        start, end = f["geometry"]["coordinates"]
        assert start == next(n for n in nodes if n["properties"]["id"] == p["startid"]
                             )["geometry"]["coordinates"]
        assert end == next(n for n in nodes if n["properties"]["id"] == p["endid"]
                           )["geometry"]["coordinates"]


def test_nav2_route_coordinates_are_metres_in_the_map_frame(graph, waypoints):
    nodes, _ = nodes_and_edges(graph)
    start = next(f for f in nodes if f["properties"]["id"] == 1)
    assert start["geometry"]["coordinates"] == [21.6, 9.6]
    assert start["properties"]["metadata"]["final_angle"] == pytest.approx(math.pi)


def test_nav2_route_every_edge_goes_both_ways_with_our_weight(graph, waypoints):
    _, edges = nodes_and_edges(graph)
    directed = {(f["properties"]["startid"], f["properties"]["endid"]): f["properties"]
                for f in edges}
    assert len(directed) == 2 * len(waypoints.edges)
    for e in waypoints.edges:
        pa, pb = waypoints.points[e.a], waypoints.points[e.b]
        weight = math.hypot(pb.x - pa.x, pb.y - pa.y) * e.cost
        assert directed[(e.a, e.b)]["cost"] == pytest.approx(weight)
        assert directed[(e.b, e.a)]["cost"] == pytest.approx(weight)


def test_nav2_route_metadata_marks_stations_doors_and_localization_hints(graph, waypoints):
    nodes, edges = nodes_and_edges(graph)
    meta = {f["properties"]["id"]: f["properties"]["metadata"] for f in nodes}
    assert sorted(n for n, m in meta.items() if m["kind"] == "station") == waypoints.stations
    assert meta[1]["localization"] == {"kind": "CORRIDOR", "orientation": "HORIZONTAL",
                                       "width": pytest.approx(2.4)}
    doors = {(f["properties"]["startid"], f["properties"]["endid"]):
             f["properties"]["metadata"]["door"] for f in edges
             if "door" in f["properties"]["metadata"]}
    assert doors[(33, 43)] == {"x": pytest.approx(16.2), "y": pytest.approx(8.35),
                               "orientation": "HORIZONTAL"}
    assert len(doors) == 2 * sum(e.door is not None for e in waypoints.edges)


def test_nav2_route_plans_on_the_file_alone_match_our_planner(graph, waypoints):
    _, edges = nodes_and_edges(graph)
    g = nx.DiGraph()
    for f in edges:
        p = f["properties"]
        g.add_edge(p["startid"], p["endid"], weight=p["cost"])
    for a, b in itertools.permutations([1, *waypoints.stations], 2):
        ours = plan_waypoints(waypoints, a, b)
        assert nx.dijkstra_path_length(g, a, b) == pytest.approx(ours.weighted_length)


def test_nav2_route_read_back_into_our_planner_gives_the_same_plans(graph, waypoints):
    back = waypoints_from_route(graph)
    for a, b in itertools.permutations([1, *waypoints.stations], 2):
        ours, theirs = plan_waypoints(waypoints, a, b), plan_waypoints(back, a, b)
        assert theirs.points == ours.points
        assert theirs.weighted_length == pytest.approx(ours.weighted_length)
        assert theirs.doors == ours.doors


def test_nav2_route_read_back_rejects_an_edge_to_a_missing_node(graph):
    broken = json.loads(json.dumps(graph))
    edge = next(f for f in broken["features"] if f["geometry"]["type"] == "LineString")
    edge["properties"]["endid"] = 999
    with pytest.raises(RouteFormatError, match="node id 999"):
        waypoints_from_route(broken)
