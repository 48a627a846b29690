"""Alternative intermediate point finding (thesis 3.4.5, DESIGN 6 component 5).

The rules, as pure functions on the waypoint graph:

* an obstacle on a point that is neither the target nor behind a door -> skip to the next point
  (also behind a door the robot has already come through);
* an obstacle on a point reached through a door (a) -> remove all edges of that point;
* a closed door (b) -> remove only the DOOR edge (the thesis removed all edges of the point
  behind the door, which also forbade reaching it through the room's other door);
* a way blocked (c) -> remove only the edge from the last reached point to the planned next one;
* the target occupied (d) -> reached when already very close, else an error.

Then replan from the last point reached, on the edited copy of the graph.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import networkx as nx

from core.events import Reason
from core.planner import PlanError, without_edge, without_point_edges
from core.planner import plan as plan_route


class Situation(StrEnum):
    POINT_OCCUPIED = "point occupied"
    DOOR_CLOSED = "door closed"
    WAY_BLOCKED = "way blocked"


@dataclass(frozen=True, slots=True)
class Decision:
    """What to do next.

    Exactly one of: ``skip_to`` (an index into the current sequence), ``sequence`` (a new
    sequence of points from ``last`` to the target, on ``graph``), ``reached`` (the target is
    taken as reached), or ``error`` (a :class:`core.events.Reason`; no alternative exists).
    """

    graph: nx.Graph
    rule: str
    skip_to: int | None = None
    sequence: tuple[int, ...] | None = None
    reached: bool = False
    error: Reason | None = None


def _edge_has_door(graph: nx.Graph, a: int, b: int) -> bool:
    return graph.has_edge(a, b) and graph.edges[a, b].get("door") is not None


def find_alternative(
    graph: nx.Graph,
    situation: Situation,
    sequence: tuple[int, ...],
    index: int,
    *,
    distance_to_target: float = float("inf"),
    close_enough: float = 0.3,
    through_door: bool = False,
) -> Decision:
    """Apply the thesis' rules to a blocked situation.

    Parameters
    ----------
    graph : networkx.Graph
        The graph in use for this GoTo (never modified: edits return copies).
    situation : Situation
    sequence : tuple of int
        The planned points, ``sequence[0]`` the point the plan started from.
    index : int
        Index in ``sequence`` of the point being driven to; ``sequence[index - 1]`` is the last
        point reached.
    distance_to_target : float
        Metres from the robot to the target, for rule (d).
    through_door : bool
        The robot has already come through the door before the occupied point: skipping it
        (b.2) no longer sends the robot at the door from the side, unless a door follows it.

    Examples
    --------
    >>> g = nx.Graph()
    >>> for a, b, w in [(1, 2, 1.0), (2, 3, 1.0), (1, 3, 5.0)]:
    ...     g.add_edge(a, b, length=w, cost=1.0, weight=w, door=None)
    >>> d = find_alternative(g, Situation.WAY_BLOCKED, (1, 2, 3), 1)
    >>> d.rule, d.sequence
    ('c: remove the edge 1-2', (1, 3))
    """
    last, nxt = sequence[index - 1], sequence[index]
    target = sequence[-1]
    if situation is Situation.POINT_OCCUPIED:
        if nxt == target:
            if distance_to_target <= close_enough:
                return Decision(graph, "d: target occupied, already there", reached=True)
            return Decision(graph, "d: target occupied", error=Reason.TARGET_BLOCKED)
        if (through_door or not _edge_has_door(graph, last, nxt)) and not _edge_has_door(
                graph, nxt, sequence[index + 1]):
            through = " (through its door already)" if _edge_has_door(graph, last, nxt) else ""
            return Decision(graph, f"b.2: skip the occupied point {nxt}{through}",
                            skip_to=index + 1)
        edited = without_point_edges(graph, nxt)
        rule = f"a: remove all edges of the occupied door point {nxt}"
        failure = Reason.WAY_BLOCKED
    elif situation is Situation.DOOR_CLOSED:
        edited = without_edge(graph, last, nxt)
        rule = f"b: remove the door edge {last}-{nxt}"
        failure = Reason.DOOR_CLOSED
    else:
        edited = without_edge(graph, last, nxt)
        rule = f"c: remove the edge {last}-{nxt}"
        failure = Reason.WAY_BLOCKED
    try:
        route = plan_route(edited, last, target)
    except PlanError:
        return Decision(edited, rule, error=failure)
    return Decision(edited, rule, sequence=tuple(route.points))
