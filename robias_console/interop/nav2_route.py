"""The waypoint graph as a Nav2 Route Server graph (GeoJSON), and back.

The Route Server's ``GeoJsonGraphFileLoader`` (``nav2_route``) reads a ``FeatureCollection``:

- every ``Point`` feature is a node: ``properties.id`` (unsigned), optional ``frame``,
  ``metadata`` and ``operations``; ``geometry.coordinates`` is ``[x, y]`` in that frame;
- every ``LineString``/``MultiLineString`` feature is a *directed* edge:
  ``properties.id``, ``startid``, ``endid`` (node ids), optional ``cost``, ``overridable``,
  ``metadata`` and ``operations``.

We write, in the ``map`` frame in metres (our world frame, the one ``robias export ros-map``
uses):

- one node per point, id = the point number, with ``metadata`` ``kind`` (start, station,
  intermediate), ``final_angle`` (rad, REP 103) and, when the point has some, the
  localization hint ``localization`` (``kind`` CORNER/CORRIDOR/WALL, ``orientation``,
  ``width`` or ``coord`` in m);
- two directed edges per undirected edge (a to b, then b to a), ids counting on after the
  largest point number, ``cost`` = length x relative cost (m), our planner's weight, with
  ``overridable: false`` so that the Route Server's scorers keep it; ``metadata`` holds
  ``length`` (m), ``relative_cost`` and, for a door, ``door`` (``x``, ``y`` in m,
  ``orientation``);
- the declared corners, which are not graph nodes, as the foreign member
  ``robias.corners`` (RFC 7946 section 6.1 allows them; the loader ignores them).

:func:`waypoints_from_route` reads such a file back into :class:`core.interpoints.Waypoints`.

Examples
--------
>>> from core.interpoints import parse_interpoints
>>> wp = parse_interpoints("1 0 0 90\\n2 4000 0\\nEDGE 1 2 1.5")
>>> g = route_from_waypoints(wp)
>>> [f["properties"]["id"] for f in g["features"]]
[1, 2, 3, 4]
>>> g["features"][2]["properties"]["cost"]
6.0
"""

from __future__ import annotations

import math
from types import MappingProxyType

from core.interpoints import (
    Corner,
    Door,
    Edge,
    Localization,
    LocalizationKind,
    Orientation,
    Point,
    Waypoints,
)

FRAME = "map"


class RouteFormatError(ValueError):
    """A GeoJSON graph that :func:`waypoints_from_route` cannot read (what and where)."""


def _kind(p: Point) -> str:
    return "start" if p.is_start else "station" if p.is_station else "intermediate"


def _localization(loc: Localization) -> dict:
    d: dict = {"kind": loc.kind.value}
    if loc.orientation is not None:
        d["orientation"] = loc.orientation.value
    if loc.width is not None:
        d["width"] = loc.width
    if loc.coord is not None:
        d["coord"] = loc.coord
    return d


def route_from_waypoints(wp: Waypoints, name: str = "robias") -> dict:
    """The Route Server GeoJSON graph of ``wp`` as a JSON-ready dict (see the module)."""
    features: list[dict] = []
    for n in sorted(wp.points):
        p = wp.points[n]
        meta: dict = {"kind": _kind(p), "final_angle": p.final_angle}
        if p.localization is not None:
            meta["localization"] = _localization(p.localization)
        features.append({"type": "Feature",
                         "geometry": {"type": "Point", "coordinates": [p.x, p.y]},
                         "properties": {"id": n, "frame": FRAME, "metadata": meta}})
    next_id = max(wp.points, default=0) + 1
    seen: set[frozenset[int]] = set()
    for e in wp.edges:
        if e.a == e.b or e.a not in wp.points or e.b not in wp.points or e.key in seen:
            continue  # as core.planner.build_graph: the first of repeated edges wins
        seen.add(e.key)
        pa, pb = wp.points[e.a], wp.points[e.b]
        length = math.hypot(pb.x - pa.x, pb.y - pa.y)
        meta = {"length": length, "relative_cost": e.cost}
        if e.door is not None:
            meta["door"] = {"x": e.door.x, "y": e.door.y,
                            "orientation": e.door.orientation.value}
        for s, t in ((pa, pb), (pb, pa)):
            features.append({
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": [[s.x, s.y], [t.x, t.y]]},
                "properties": {"id": next_id, "startid": s.number, "endid": t.number,
                               "cost": length * e.cost, "overridable": False,
                               "metadata": dict(meta)}})
            next_id += 1
    corners = [{"x": c.x, "y": c.y, "orientation": c.orientation, "convex": c.convex}
               for c in wp.corners]
    return {"type": "FeatureCollection", "name": name, "features": features,
            "robias": {"frame": FRAME, "units": "m, rad", "corners": corners}}


def _need(obj: dict, key: str, where: str):
    if not isinstance(obj, dict) or key not in obj:
        raise RouteFormatError(f"{where}: no `{key}`")
    return obj[key]


def waypoints_from_route(graph: dict) -> Waypoints:
    """Read a graph written by :func:`route_from_waypoints` back into waypoints.

    Edges are taken once per node pair (the first direction met); the relative cost comes
    from ``metadata.relative_cost`` when present, else from ``cost`` / length.

    Raises
    ------
    RouteFormatError
        When a feature lacks what the Route Server requires, or names unknown nodes.
    """
    features = _need(graph, "features", "the graph")
    points: dict[int, Point] = {}
    edges: list[Edge] = []
    seen: set[frozenset[int]] = set()
    for i, f in enumerate(features):
        where = f"feature {i}"
        geom = _need(f, "geometry", where)
        props = _need(f, "properties", where)
        kind = _need(geom, "type", where + ".geometry")
        if kind == "Point":
            n = _need(props, "id", where + ".properties")
            x, y = _need(geom, "coordinates", where + ".geometry")[:2]
            meta = props.get("metadata", {})
            loc = None
            if "localization" in meta:
                m = meta["localization"]
                loc = Localization(LocalizationKind(m["kind"]),
                                   Orientation(m["orientation"]) if "orientation" in m else None,
                                   m.get("width"), m.get("coord"))
            points[int(n)] = Point(int(n), float(x), float(y),
                                   float(meta.get("final_angle", 0.0)), loc)
    for i, f in enumerate(features):
        if f["geometry"]["type"] not in ("LineString", "MultiLineString"):
            continue
        where = f"feature {i}.properties"
        props = f["properties"]
        a, b = int(_need(props, "startid", where)), int(_need(props, "endid", where))
        for n in (a, b):
            if n not in points:
                raise RouteFormatError(f"{where}: node id {n} is not a Point of the graph")
        if frozenset((a, b)) in seen:
            continue
        seen.add(frozenset((a, b)))
        meta = props.get("metadata", {})
        length = math.hypot(points[b].x - points[a].x, points[b].y - points[a].y)
        rel = meta.get("relative_cost")
        if rel is None:
            rel = float(props.get("cost", length)) / length if length > 0 else 1.0
        door = None
        if "door" in meta:
            d = meta["door"]
            door = Door(float(d["x"]), float(d["y"]), Orientation(d["orientation"]))
        edges.append(Edge(a, b, float(rel), door))
    corners = tuple(Corner(float(c["x"]), float(c["y"]), float(c["orientation"]),
                           bool(c["convex"]))
                    for c in graph.get("robias", {}).get("corners", []))
    return Waypoints(points=MappingProxyType(points), edges=tuple(edges), corners=corners)
