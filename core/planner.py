"""Waypoint planning: Dijkstra over the waypoint graph (thesis 3.4.2).

The weight of an edge is its Euclidean length (m) times its relative cost, so that a route
through a room (cost 1.2) loses to a somewhat longer one along a corridor (cost 1.0).

Ties are broken deterministically: among the routes of least weight (equal within a relative
1e-9), the plan is the lexicographically smallest sequence of point numbers.

Examples
--------
>>> from core.interpoints import parse_interpoints
>>> wp = parse_interpoints("1 0 0\\n2 4000 0\\n32 2000 0\\nEDGE 1 32\\nEDGE 32 2 1.5")
>>> p = plan(build_graph(wp), 1, 2)
>>> p.points, round(p.weighted_length, 3), round(p.metric_length, 3)
((1, 32, 2), 5.0, 4.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx

from core.interpoints import Door, Edge, Waypoints

_REL_TOL = 1e-9


class PlanError(Exception):
    """A plan cannot be made: unknown start or target, or no route between them.

    ``reason`` is ``"unknown"`` or ``"unreachable"``; ``point`` the offending number.
    """

    def __init__(self, message: str, reason: str, point: int):
        super().__init__(message)
        self.reason = reason
        self.point = point


@dataclass(frozen=True, slots=True)
class Plan:
    """A planned waypoint sequence.

    Attributes
    ----------
    points : tuple of int
        Point numbers from start to target, both included.
    weighted_length : float
        Sum of length x relative cost over the edges (m).
    metric_length : float
        Sum of edge lengths (m).
    doors : tuple of ((int, int), Door)
        The doors crossed, in travel order, each with its edge as (from, to).
    """

    points: tuple[int, ...]
    weighted_length: float
    metric_length: float
    doors: tuple[tuple[tuple[int, int], Door], ...] = ()

    @property
    def edges(self) -> list[tuple[int, int]]:
        """The edges travelled, as (from, to) pairs."""
        return list(zip(self.points[:-1], self.points[1:], strict=True))

    def to_dict(self) -> dict:
        return {
            "points": list(self.points),
            "weighted_length": self.weighted_length,
            "metric_length": self.metric_length,
            "doors": [{"edge": list(e), "x": d.x, "y": d.y, "orientation": d.orientation.value}
                      for e, d in self.doors],
        }


def build_graph(waypoints: Waypoints) -> nx.Graph:
    """The undirected waypoint graph.

    Nodes are point numbers with attributes ``x``, ``y`` (m) and ``point``; edges carry
    ``length`` (m), ``cost``, ``weight`` (= length x cost), ``door`` (Door or None) and
    ``edge`` (the Edge). Edges naming undeclared points and self-loops are left out (the
    checks report them); of repeated edges the first wins. Nodes and edges are inserted in
    sorted order, so the graph does not depend on the order of the file's lines.
    """
    g = nx.Graph()
    for n in sorted(waypoints.points):
        p = waypoints.points[n]
        g.add_node(n, x=p.x, y=p.y, point=p)
    chosen: dict[tuple[int, int], Edge] = {}
    for e in waypoints.edges:
        if e.a == e.b or e.a not in g or e.b not in g:
            continue
        chosen.setdefault((min(e.a, e.b), max(e.a, e.b)), e)
    for (a, b), e in sorted(chosen.items()):
        pa, pb = waypoints.points[a], waypoints.points[b]
        length = math.hypot(pb.x - pa.x, pb.y - pa.y)
        g.add_edge(a, b, length=length, cost=e.cost, weight=length * e.cost, door=e.door,
                   edge=e)
    return g


def without_point_edges(graph: nx.Graph, n: int) -> nx.Graph:
    """A copy of ``graph`` in which point ``n`` keeps no edge (the point stays, isolated)."""
    g = graph.copy()
    if n in g:
        g.remove_edges_from(list(g.edges(n)))
    return g


def without_edge(graph: nx.Graph, a: int, b: int) -> nx.Graph:
    """A copy of ``graph`` without the edge ``a``-``b`` (a no-op copy if there is none)."""
    g = graph.copy()
    if g.has_edge(a, b):
        g.remove_edge(a, b)
    return g


def plan(graph: nx.Graph, start: int, target: int) -> Plan:
    """The route of least weight from ``start`` to ``target``.

    Raises
    ------
    PlanError
        When ``start`` or ``target`` is not a point of the graph, or there is no route.
    """
    for n, what in ((start, "start"), (target, "target")):
        if n not in graph:
            raise PlanError(f"{what} point {n} is not in the waypoint graph", "unknown", n)
    if start == target:
        return Plan((start,), 0.0, 0.0, ())
    # one Dijkstra from the target gives every node's distance to it; the walk from the
    # start then picks, at each step, the smallest neighbour on a route of least weight
    dist = nx.single_source_dijkstra_path_length(graph, target, weight="weight")
    if start not in dist:
        raise PlanError(f"point {target} cannot be reached from point {start}",
                        "unreachable", target)
    best = dist[start]
    seq = [start]
    on_route = {start}
    u = start
    tol = max(best, 1.0) * _REL_TOL
    adj = graph.adj
    while u != target:
        du = dist[u]
        nxt = None
        for v in sorted(adj[u]):
            dv = dist.get(v)
            if dv is not None and dv + adj[u][v]["weight"] <= du + tol and v not in on_route:
                nxt = v
                break
        if nxt is None:  # numerically impossible; fall back to networkx's own path
            seq = nx.dijkstra_path(graph, start, target, weight="weight")
            break
        seq.append(nxt)
        on_route.add(nxt)
        u = nxt
    weighted = metric = 0.0
    doors: list[tuple[tuple[int, int], Door]] = []
    for a, b in zip(seq[:-1], seq[1:], strict=True):
        data = adj[a][b]
        weighted += data["weight"]
        metric += data["length"]
        if data["door"] is not None:
            doors.append(((a, b), data["door"]))
    return Plan(tuple(seq), weighted, metric, tuple(doors))


def plan_waypoints(waypoints: Waypoints, start: int, target: int) -> Plan:
    """Convenience: :func:`plan` on :func:`build_graph` of ``waypoints``."""
    return plan(build_graph(waypoints), start, target)
