"""The editor's mini-map: the whole floor with the points and edges of the text as it is now."""

from __future__ import annotations

import numpy as np
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from core.interpoints import Waypoints
from core.world import World
from robias_console.tui.overlays import DOOR_OPEN, EDGE, PALETTE, STATION, WALL, WAYPOINT
from robias_console.tui.raster import Canvas, Viewport


def fit_viewport(world: World, width: int, height: int) -> Viewport:
    """The viewport that shows the whole world in ``width`` x ``height`` cells."""
    w, h = max(width, 1), max(height, 1)
    scale = max(world.width / w, world.height / (2 * h)) * 1.02
    return Viewport((world.width / 2, world.height / 2), scale, w, h)


def draw_minimap(world: World, waypoints: Waypoints, width: int, height: int,
                 braille: bool = True) -> Canvas:
    """Walls (Braille dots), edges (``.``; ``=`` through a door) and point numbers, fitted to
    the size."""
    cv = Canvas(fit_viewport(world, width, height), braille=braille)
    cv.segments(world.segments, WALL)
    pts = waypoints.points
    plain, doors = [], []
    for e in waypoints.edges:
        if e.a in pts and e.b in pts:
            seg = (pts[e.a].x, pts[e.a].y, pts[e.b].x, pts[e.b].y)
            (doors if e.door is not None else plain).append(seg)
    if plain:  # characters over the Braille walls: edges stay apart from walls without colour
        cv.segments(np.array(plain), EDGE, ".", as_text=True)
    if doors:
        cv.segments(np.array(doors), DOOR_OPEN, "=", as_text=True)
    crowded = cv.vp.scale > 0.5  # m per cell: too coarse for every number
    for n, p in pts.items():
        if p.is_station or p.is_start:
            cv.text(p.x, p.y, str(n), STATION)
        elif crowded:
            cv.points(p.x, p.y, WAYPOINT, "o")
        else:
            cv.text(p.x, p.y, str(n), WAYPOINT)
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
            self._frame = cv.strips(PALETTE)
            self._key = key
        return self._frame[y] if 0 <= y < len(self._frame) else Strip.blank(self.size.width)
