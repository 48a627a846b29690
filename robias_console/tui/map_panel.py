"""The map panel: the floor, the robot, its readings and its plan, drawn from a cached frame.

The panel holds the viewing state (centre, scale, follow, Braille) and the last
:class:`~robias_console.tui.view.RobotView`; :func:`robias_console.tui.overlays.draw_map`
turns them into styled lines. The frame is recomputed only when something it shows changed
(a new view, a pan or zoom, a resize), so Textual's many ``render_line`` calls cost nothing,
and on each line only the span of cells that differs from what the terminal shows is
refreshed: a robot at rest, a paused simulation or a small change send next to nothing over a
slow SSH link.
The cursor is the centre of the panel (a ``*``): doors and obstacles are placed there; its
position in metres is in the panel's bottom border. ``hidden`` names the layers left out.
"""

from __future__ import annotations

import math

import numpy as np
from textual.binding import Binding
from textual.geometry import Region
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from core.interpoints import Waypoints
from core.robot import CLEARANCE_RADIUS, REACH_RADIUS
from core.world import World
from robias_console.tui.overlays import PALETTE, MapStyle, canvas_strips, draw_map
from robias_console.tui.view import RobotView

ZOOM_STEP = 1.4  # factor of one zoom key press
MIN_SCALE = 0.02   # m per cell
MAX_SCALE = 2.0


class MapPanel(Widget, can_focus=True):
    """The floor map: pans with the arrows; the console's ``z``/``x`` zoom it (by
    :data:`ZOOM_STEP`), ``f`` makes it follow the robot (centred on it, then moved again
    when it leaves the middle half of the panel), ``m`` draws it in Braille."""

    PAN = Binding.Group("Pan")
    BINDINGS = [
        Binding("up", "pan(0, 1)", "Pan up", key_display="arrows", group=PAN, show=False),
        Binding("down", "pan(0, -1)", "Pan down", key_display="arrows", group=PAN, show=False),
        Binding("left", "pan(-1, 0)", "Pan left", key_display="arrows", group=PAN, show=False),
        Binding("right", "pan(1, 0)", "Pan right", key_display="arrows", group=PAN,
                show=False),
    ]

    view: reactive[RobotView] = reactive(RobotView, always_update=True, repaint=False)
    center: reactive[tuple[float, float]] = reactive((0.0, 0.0), repaint=False)
    scale: reactive[float] = reactive(0.25, repaint=False)
    follow: reactive[bool] = reactive(True, repaint=False)
    braille: reactive[bool] = reactive(False, repaint=False)
    hidden: reactive[frozenset[str]] = reactive(frozenset(), repaint=False)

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
        self._cells: np.ndarray | None = None  # the frame's (codes, styles) grids
        self._shown: np.ndarray | None = None  # the same, as the terminal has it
        self._redraw_due = False
        self.frames_drawn = 0
        self.lines_sent = 0  # lines handed to the terminal (a measure of bandwidth)
        self.set_reactive(MapPanel.center, (world.width / 2, world.height / 2))

    # -- state ---------------------------------------------------------------------------
    def set_waypoints(self, waypoints: Waypoints) -> None:
        self.waypoints = waypoints
        self._frame_key = None
        self._redraw_soon()

    def watch_view(self, view: RobotView) -> None:
        est = view.estimate
        if self.follow and est is not None and not self._in_middle(est.x, est.y):
            self.center = (est.x, est.y)
        self._redraw_soon()

    def _in_middle(self, x: float, y: float) -> bool:
        """Whether ``(x, y)`` is in the middle half of the panel: following moves the map in
        steps, when the robot leaves it, not every cycle (which would redraw every line)."""
        w, h = max(self.size.width, 1), max(self.size.height, 1)
        cx, cy = self.center
        return abs(x - cx) <= w * self.scale / 4 and abs(y - cy) <= h * 2 * self.scale / 4

    def watch_follow(self, follow: bool) -> None:
        if follow and self.view.estimate is not None:
            self.center = (self.view.estimate.x, self.view.estimate.y)
        self._show_subtitle()
        self._redraw_soon()

    def _watch_center(self) -> None:
        self._show_subtitle()
        self._redraw_soon()

    def _watch_scale(self) -> None:
        self._redraw_soon()

    def _watch_braille(self) -> None:
        self._redraw_soon()

    def _watch_hidden(self) -> None:
        self._show_subtitle()
        self._redraw_soon()

    def _show_subtitle(self) -> None:
        """The bottom border: the cursor's position, and the layers hidden."""
        hidden = ", ".join(sorted(self.hidden))
        subtitle = "  ".join(t for t in (
            self.cursor_label(), f"hidden: {hidden}" if hidden else "") if t)
        if self.border_subtitle != subtitle:  # setting it repaints the whole map
            self.border_subtitle = subtitle

    def toggle_layer(self, name: str, on: bool | None = None) -> bool:
        """Show (``on``), hide (``not on``) or switch (``None``) layer ``name``; returns
        whether it is shown now."""
        shown = name in self.hidden if on is None else bool(on)
        self.hidden = self.hidden - {name} if shown else self.hidden | {name}
        return shown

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
               id(self.world), self.follow, self.hidden)
        if key != self._frame_key:
            if w <= 0 or h <= 0:
                self._frame, self._cells = [], None
            else:
                cv = draw_map(self.world, self.waypoints, self.view, w, h, center=self.center,
                              scale=self.scale, braille=self.braille, style=self.style,
                              cursor=not self.follow, hidden=self.hidden)
                self._frame = canvas_strips(cv, PALETTE, self.style.strips)
                self._cells = np.stack([cv.codes, cv.styles.astype(np.uint32)])
            self._frame_key = key
            self.frames_drawn += 1
        return self._frame

    def _redraw_soon(self) -> None:
        """Redraw once after the changes of this message (a view, a pan, a zoom...)."""
        if not self._redraw_due:
            self._redraw_due = True
            self.call_next(self._redraw)

    def _redraw(self) -> None:
        """Refresh, on each line, the span of cells that differs from what is shown."""
        self._redraw_due = False
        self.frame()
        new, old = self._cells, self._shown
        if new is None:
            return
        if old is None or old.shape != new.shape:
            self.refresh()
            self.lines_sent += new.shape[1]
        else:
            diff = (new != old).any(axis=0)
            for row in np.flatnonzero(diff.any(axis=1)).tolist():
                cols = np.flatnonzero(diff[row])
                a, b = int(cols[0]), int(cols[-1]) + 1
                self.refresh(Region(a, row, b - a, 1))
                self.lines_sent += 1
        self._shown = new

    def on_resize(self) -> None:
        self._redraw_soon()

    def render_line(self, y: int) -> Strip:
        frame = self.frame()
        if 0 <= y < len(frame):
            return frame[y]
        return Strip.blank(self.size.width)

    def cursor_label(self) -> str:
        """``"cursor 16.20, 8.60 m"`` (the point under ``*``), or ``""`` while following."""
        if self.follow:
            return ""
        x, y = self.cursor
        return f"cursor {x:.2f}, {y:.2f} m"

    def scale_label(self) -> str:
        """``"1 cell = 0.25 m"``."""
        return f"1 cell = {self.scale:.2g} m" if math.isfinite(self.scale) else ""
