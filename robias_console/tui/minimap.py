"""The editor's mini-map: the whole floor with the points and edges of the text as it is now."""

from __future__ import annotations

import numpy as np
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from core.interpoints import Waypoints
from core.world import World
from robias_console.mapview import Canvas, Viewport
from robias_console.tui.overlays import (
    DOOR_OPEN,
    EDGE,
    PALETTE,
    STATION,
    WALL,
    WAYPOINT,
    canvas_strips,
)


def draw_minimap(world: World, waypoints: Waypoints, width: int, height: int,
                 braille: bool = True) -> Canvas:
    """Walls (Braille dots), edges (``.``; ``=`` through a door) and point numbers, fitted to
    the size."""
    vp = Viewport.fit(world.bounds, width, height)
    cv = Canvas(vp.cols, vp.rows, braille=braille)
    pts = waypoints.points
    crowded = vp.scale > 0.5  # m per cell: too coarse for every number
    for n, p in pts.items():
        if p.is_station or p.is_start or not crowded:
            cv.text_at(p.x, p.y, str(n), vp, STATION if (p.is_station or p.is_start)
                       else WAYPOINT)
    cv.segments(world.segments, vp, WALL)
    plain, doors = [], []
    for e in waypoints.edges:
        if e.a in pts and e.b in pts:
            seg = (pts[e.a].x, pts[e.a].y, pts[e.b].x, pts[e.b].y)
            (doors if e.door is not None else plain).append(seg)
    # Edges as characters over the Braille walls, so that they stay apart from the walls
    # without colour: the canvas draws characters while its ``braille`` flag is off.
    cv.braille = False
    if plain:
        cv.segments(np.array(plain), vp, EDGE, ".")
    if doors:
        cv.segments(np.array(doors), vp, DOOR_OPEN, "=")
    if crowded:
        cv.points(np.array([(p.x, p.y) for p in pts.values() if p.is_intermediate]
                           ).reshape(-1, 2), vp, WAYPOINT, "o")
    cv.braille = braille
    return cv


class MiniMap(Widget):
    """Redraws when ``waypoints`` (reactive) changes or the widget is resized."""

    waypoints: reactive[Waypoints] = reactive(Waypoints, always_update=True)

    def __init__(self, world: World, *, braille: bool = True, id: str | None = None):
        super().__init__(id=id)
        self.world = world
        self.braille = braille
        self._key: tuple | None = None
        self._frame: list[Strip] = []

    def watch_waypoints(self) -> None:
        self.refresh()

    def render_line(self, y: int) -> Strip:
        key = (id(self.waypoints), self.size.width, self.size.height)
        if key != self._key:
            cv = draw_minimap(self.world, self.waypoints, self.size.width, self.size.height,
                              self.braille)
            self._frame = canvas_strips(cv, PALETTE)
            self._key = key
        return self._frame[y] if 0 <= y < len(self._frame) else Strip.blank(self.size.width)
