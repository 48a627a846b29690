"""Alternative intermediate point finding: each rule of thesis 3.4.5 on small graphs."""

import networkx as nx
import pytest

from core.alternatives import Situation, find_alternative
from core.events import Reason
from core.interpoints import Door, Orientation

DOOR = Door(2.0, 1.0, Orientation.HORIZONTAL)


def graph(edges):
    g = nx.Graph()
    for a, b, length, door in edges:
        g.add_edge(a, b, length=length, cost=1.0, weight=length, door=door)
    return g


@pytest.fixture
def rooms():
    """1 - 2 - 3 - 4 corridor; 3 =door= 5 - 6 (room); 2 =door= 7 - 6 (second door)."""
    return graph([(1, 2, 1.0, None), (2, 3, 1.0, None), (3, 4, 1.0, None),
                  (3, 5, 1.0, DOOR), (5, 6, 1.0, None), (2, 7, 3.0, DOOR), (7, 6, 1.0, None)])


def test_occupied_intermediate_point_is_skipped(rooms):
    d = find_alternative(rooms, Situation.POINT_OCCUPIED, (1, 2, 3, 4), 2)
    assert d.skip_to == 3
    assert d.error is None and d.sequence is None


def test_occupied_point_behind_a_door_loses_all_its_edges(rooms):
    d = find_alternative(rooms, Situation.POINT_OCCUPIED, (1, 2, 3, 5, 6), 3)
    assert d.graph.degree(5) == 0
    assert d.sequence == (3, 2, 7, 6)


def test_occupied_point_before_a_door_loses_all_its_edges(rooms):
    d = find_alternative(rooms, Situation.POINT_OCCUPIED, (1, 2, 3, 5, 6), 2)
    assert d.graph.degree(3) == 0
    assert d.sequence == (2, 7, 6)


def test_closed_door_removes_only_the_door_edge(rooms):
    d = find_alternative(rooms, Situation.DOOR_CLOSED, (1, 2, 3, 5, 6), 3)
    assert not d.graph.has_edge(3, 5)
    assert d.graph.has_edge(5, 6)  # the point behind the door stays reachable
    assert d.sequence == (3, 2, 7, 6)


def test_closed_door_without_other_way_is_door_closed_error():
    g = graph([(1, 2, 1.0, None), (2, 3, 1.0, DOOR)])
    d = find_alternative(g, Situation.DOOR_CLOSED, (1, 2, 3), 2)
    assert d.error is Reason.DOOR_CLOSED


def test_way_blocked_removes_only_the_edge_being_driven(rooms):
    d = find_alternative(rooms, Situation.WAY_BLOCKED, (1, 2, 3, 5, 6), 2)
    assert not d.graph.has_edge(2, 3)
    assert d.graph.degree(3) == 2  # 3 keeps its other edges
    assert d.sequence == (2, 7, 6)


def test_way_blocked_without_other_way_is_way_blocked_error():
    g = graph([(1, 2, 1.0, None), (2, 3, 1.0, None)])
    d = find_alternative(g, Situation.WAY_BLOCKED, (1, 2, 3), 1)
    assert d.error is Reason.WAY_BLOCKED


def test_occupied_target_is_an_error_when_far():
    g = graph([(1, 2, 1.0, None)])
    d = find_alternative(g, Situation.POINT_OCCUPIED, (1, 2), 1, distance_to_target=1.0)
    assert d.error is Reason.TARGET_BLOCKED


def test_occupied_target_counts_as_reached_when_very_close():
    g = graph([(1, 2, 1.0, None)])
    d = find_alternative(g, Situation.POINT_OCCUPIED, (1, 2), 1, distance_to_target=0.1)
    assert d.reached


def test_edits_never_touch_the_loaded_graph(rooms):
    before = sorted(rooms.edges)
    find_alternative(rooms, Situation.WAY_BLOCKED, (1, 2, 3, 5, 6), 2)
    find_alternative(rooms, Situation.DOOR_CLOSED, (1, 2, 3, 5, 6), 3)
    find_alternative(rooms, Situation.POINT_OCCUPIED, (1, 2, 3, 5, 6), 3)
    assert sorted(rooms.edges) == before
