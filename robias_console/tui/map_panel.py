"""The map panel: the floor, the robot, its readings and its plan, drawn from a cached frame.

The panel holds the viewing state (centre, scale, follow, Braille) and the last
:class:`~robias_console.tui.view.RobotView`; :func:`robias_console.tui.overlays.render_map`
turns them into styled lines. The frame is recomputed only when something it shows changed
(a new view, a pan or zoom, a resize), so Textual's many ``render_line`` calls cost nothing.
The cursor is the centre of the panel (a ``+``): doors and obstacles are placed there.
"""

from __future__ import annotations

import math

from textual.binding import Binding
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from core.interpoints import Waypoints
from core.robot import CLEARANCE_RADIUS, REACH_RADIUS
from core.world import World
from robias_console.tui.overlays import MapStyle, render_map
from robias_console.tui.view import RobotView

ZOOM_STEP = 1.4  # factor of one zoom key press
MIN_SCALE = 0.02   # m per cell
MAX_SCALE = 2.0


class MapPanel(Widget, can_focus=True):
    """The floor map: pans with the arrows; the console's ``z``/``x`` zoom it (by
    :data:`ZOOM_STEP`), ``f`` makes it follow the robot, ``m`` draws it in Braille."""

    BINDINGS = [
        Binding("up", "pan(0, 1)", "Pan", show=False),
        Binding("down", "pan(0, -1)", "Pan", show=False),
        Binding("left", "pan(-1, 0)", "Pan", show=False),
        Binding("right", "pan(1, 0)", "Pan", show=False),
    ]

    view: reactive[RobotView] = reactive(RobotView, always_update=True)
    center: reactive[tuple[float, float]] = reactive((0.0, 0.0))
    scale: reactive[float] = reactive(0.25)
    follow: reactive[bool] = reactive(True)
    braille: reactive[bool] = reactive(False)

    def __init__(self, world: World, waypoints: Waypoints, *, reach_radius: float = REACH_RADIUS,
                 clearance_radius: float = CLEARANCE_RADIUS,
                 sonar_box: tuple[float, float, float] = (2.0, 1.0, 1.0), id: str | None = None,
                 classes: str | None = None):
        super().__init__(id=id, classes=classes)
        self.world = world
        self.waypoints = waypoints
        self.style = MapStyle(reach_radius=reach_radius, clearance_radius=clearance_radius,
                              sonar_box=sonar_box)
        self._frame: list[Strip] = []
        self._frame_key: tuple | None = None
        self.frames_drawn = 0
        self.set_reactive(MapPanel.center, (world.width / 2, world.height / 2))

    # -- state ---------------------------------------------------------------------------
    def set_waypoints(self, waypoints: Waypoints) -> None:
        self.waypoints = waypoints
        self._frame_key = None
        self.refresh()

    def watch_view(self, view: RobotView) -> None:
        if self.follow and view.estimate is not None:
            self.center = (view.estimate.x, view.estimate.y)
        self.refresh()

    def watch_follow(self, follow: bool) -> None:
        if follow and self.view.estimate is not None:
            self.center = (self.view.estimate.x, self.view.estimate.y)
        self.refresh()

    def _watch_center(self) -> None:
        self.refresh()

    def _watch_scale(self) -> None:
        self.refresh()

    def _watch_braille(self) -> None:
        self.refresh()

    @property
    def cursor(self) -> tuple[float, float]:
        """The world point (m) under the ``+`` in the middle of the panel."""
        return self.center

    def fit(self) -> None:
        """Zoom so that the whole world fits the panel."""
        w, h = max(self.size.width, 10), max(self.size.height, 5)
        self.follow = False
        self.center = (self.world.width / 2, self.world.height / 2)
        self.scale = min(max(self.world.width / w, self.world.height / (2 * h)) * 1.02, MAX_SCALE)

    # -- actions -------------------------------------------------------------------------
    def action_pan(self, dx: int, dy: int) -> None:
        self.follow = False
        step_x = max(self.size.width, 10) * self.scale / 4
        step_y = max(self.size.height, 5) * 2 * self.scale / 4
        cx, cy = self.center
        self.center = (cx + dx * step_x, cy + dy * step_y)

    def zoom(self, factor: float) -> None:
        self.scale = min(max(self.scale * factor, MIN_SCALE), MAX_SCALE)

    # -- drawing -------------------------------------------------------------------------
    def frame(self) -> list[Strip]:
        """The current frame (recomputed when anything drawn changed)."""
        w, h = self.size.width, self.size.height
        key = (id(self.view), w, h, self.center, self.scale, self.braille, id(self.waypoints),
               id(self.world), self.follow)
        if key != self._frame_key:
            self._frame = render_map(self.world, self.waypoints, self.view, w, h,
                                     center=self.center, scale=self.scale,
                                     braille=self.braille, style=self.style,
                                     cursor=not self.follow)
            self._frame_key = key
            self.frames_drawn += 1
        return self._frame

    def render_line(self, y: int) -> Strip:
        frame = self.frame()
        if 0 <= y < len(frame):
            return frame[y]
        return Strip.blank(self.size.width)

    def scale_label(self) -> str:
        """``"1 cell = 0.25 m"``."""
        return f"1 cell = {self.scale:.2g} m" if math.isfinite(self.scale) else ""
