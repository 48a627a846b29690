"""What the map shows, layer by layer, on a :class:`robias_console.mapview.Canvas`.

Bottom to top: walls (line characters); the sonar box (``;``); the planned trajectory from
the robot through the remaining waypoints (``~``); the reach circle (``,``) and clearance circle
(`````) of the next waypoint; laser returns (``.``); sonar echoes (``o``); door boxes (``=``
open, ``#`` closed, above the readings that hit a shut leaf); obstacles (``%``) and people
(``P``); then the texts, which lines never overwrite: the estimated pose (``@`` with its heading
``> ^ < v / \\``, ``&`` its body when zoomed in), the true pose (``T``, in simulation, placed
by its real offset from the estimate and only when that is at least half a cell), the cursor
(``*``) when the view does not follow the robot, and the station (``[5]``) and waypoint
(``33``) numbers, each drawn whole or not at all and never touching another text.

Every layer has its own character, so the map reads the same without colour; the colours
(ANSI names, following the terminal's palette) only help. :data:`LEGEND` lists every character
the map can draw (a test holds it to that); :data:`LAYERS` are the layers the operator can
hide.

Examples
--------
>>> from core.world import parse_world
>>> from core.interpoints import parse_interpoints
>>> w = parse_world("width 4000\\nheight 2000\\n0 0 4000 0\\n0 2000 4000 2000")
>>> wp = parse_interpoints("2 1000 1000 0\\n32 3000 1000")
>>> view = RobotView(estimate=Pose(2.0, 1.0, 0.0), sonar_ok=False)
>>> cv = draw_map(w, wp, view, 20, 6, center=(2.0, 1.0), scale=0.2)
>>> print(cv.render())
--------------------
<BLANKLINE>
<BLANKLINE>
    [2]   @>   32
<BLANKLINE>
--------------------
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

from core.doors import find_door_gap
from core.geometry import Pose
from core.interpoints import Waypoints
from core.robot import CLEARANCE_RADIUS, REACH_RADIUS, ROBOT_RADIUS
from core.world import World
from robias_console.mapview import Canvas, Raster, Viewport
from robias_console.tui.view import RobotView, box_corners

# style indices into PALETTE
WALL, DOOR_OPEN, DOOR_CLOSED, SONAR_BOX, PLAN, REACH, CLEAR, LASER, SONAR = range(1, 10)
OBSTACLE, PERSON, STATION, WAYPOINT, CURRENT, TRUTH, ROBOT, CURSOR, EDGE = range(10, 19)

PALETTE: list[Style] = [Style()] * 19  # Style(), never None: Textual's NO_COLOR filter needs one
PALETTE[WALL] = Style(bold=True)
PALETTE[DOOR_OPEN] = Style(color="green")
PALETTE[DOOR_CLOSED] = Style(color="red", bold=True)
PALETTE[SONAR_BOX] = Style(color="blue", dim=True)
PALETTE[PLAN] = Style(color="red")
PALETTE[REACH] = Style(color="cyan")
PALETTE[CLEAR] = Style(color="magenta")
PALETTE[LASER] = Style(color="green")
PALETTE[SONAR] = Style(color="blue", bold=True)
PALETTE[OBSTACLE] = Style(color="yellow")
PALETTE[PERSON] = Style(color="yellow", bold=True)
PALETTE[STATION] = Style(bold=True, underline=True)
PALETTE[WAYPOINT] = Style(dim=True)
PALETTE[CURRENT] = Style(reverse=True, bold=True)
PALETTE[TRUTH] = Style(color="magenta", dim=True)
PALETTE[ROBOT] = Style(bold=True, reverse=True)
PALETTE[CURSOR] = Style(bold=True)
PALETTE[EDGE] = Style(dim=True)

LAYERS = ("laser", "sonar", "path", "circles", "labels", "truth")
"""The layers the operator can hide (keys 1..6, ``:layer NAME on|off``)."""

WALL_CHARS = "-|+/\\X"
BRAILLE_DOTS = "⣿"
LEGEND: tuple[tuple[str, str], ...] = (
    (WALL_CHARS, "wall (line characters by direction)"),
    ("=", "door, open (its box)"),
    ("#", "door, closed (its box and the leaf across the gap)"),
    (";", "sonar box (sonar readings inside it are used)"),
    ("~", "planned path through the remaining waypoints"),
    (",", "reach circle of the next waypoint"),
    ("`", "clearance circle of the next waypoint"),
    (".", "laser return"),
    ("o", "sonar echo"),
    ("%", "obstacle (box or circle)"),
    ("P", "person"),
    ("p", "person's outline (zoomed in)"),
    ("[5]", "station 5 (start and tour targets)"),
    ("33", "waypoint 33 (reverse: the current one)"),
    ("@", "robot, where it believes it is"),
    (">^<v/\\", "the robot's heading, beside @"),
    ("&", "the robot's body (zoomed in)"),
    ("T", "robot's true pose (simulation; shown when off by half a cell or more)"),
    ("*", "cursor: doors and boxes are placed here; its position is under the map"),
    (BRAILLE_DOTS, "Braille mode: walls, readings and paths as dots"),
)
"""Every character the map panel can draw, with what it means."""


@dataclass
class MapStyle:
    """Sizes the map draws that belong to the navigator (reach and clearance radius, m;
    sonar box ``(front, back, half_width)`` m), and caches of static geometry."""

    reach_radius: float = REACH_RADIUS
    clearance_radius: float = CLEARANCE_RADIUS
    sonar_box: tuple[float, float, float] = (1.7, 1.7, 1.7)
    _doors: dict = field(default_factory=dict, repr=False)
    _walls: tuple = field(default=(), repr=False)
    strips: StripCache = field(default_factory=lambda: StripCache(), repr=False)

    def walls(self, world: World, vp: Viewport, cv: Canvas) -> Raster | None:
        """The raster of the world's walls on ``cv`` in view ``vp``, computed once for as
        long as the world, the view and the canvas's size and mode stay the same."""
        key = (vp, cv.cols, cv.rows, cv.braille)
        if not self._walls or self._walls[0] is not world or self._walls[1] != key:
            self._walls = (world, key, cv.raster(world.segments, vp))
        return self._walls[2]

    def door_boxes(self, world: World, waypoints: Waypoints) -> list[tuple[tuple[float, float],
                                                                           tuple]]:
        """``[(centre, (x1, y1, x2, y2))]`` of every DOOR of ``waypoints`` that has a gap."""
        key = (id(world), id(waypoints))
        if key not in self._doors:
            out, seen = [], set()
            for e in waypoints.edges:
                d = e.door
                if d is None or (d.x, d.y) in seen:
                    continue
                seen.add((d.x, d.y))
                try:
                    out.append(((d.x, d.y), find_door_gap(world, (d.x, d.y), d.orientation)))
                except ValueError:  # a door without a gap: the checks report it, we skip it
                    continue
            self._doors = {key: out}
        return self._doors[key]


def _heading_char(theta: float) -> str:
    octant = int(round((theta % (2 * math.pi)) / (math.pi / 4))) % 8
    return ">/^\\<\\v/"[octant]


def _box_segments(x1, y1, x2, y2) -> np.ndarray:
    return np.array([[x1, y1, x2, y1], [x2, y1, x2, y2], [x2, y2, x1, y2], [x1, y2, x1, y1]])


def _doors(cv: Canvas, vp: Viewport, world: World, waypoints: Waypoints, view: RobotView,
           style: MapStyle) -> None:
    shut, opened = [], []  # one draw call per kind (each call costs a pass over the grid)
    for centre, (x1, y1, x2, y2) in style.door_boxes(world, waypoints):
        is_open = _door_state(view.doors, centre)
        box = _box_segments(x1, y1, x2, y2)
        if is_open is False:  # the box and the leaf across the gap
            leaf = ([x1, (y1 + y2) / 2, x2, (y1 + y2) / 2] if x2 - x1 >= y2 - y1
                    else [(x1 + x2) / 2, y1, (x1 + x2) / 2, y2])
            shut.append(np.vstack((box, [leaf])))
        else:
            opened.append(box)
    if opened:
        cv.segments(np.vstack(opened), vp, DOOR_OPEN, "=")
    if shut:
        cv.segments(np.vstack(shut), vp, DOOR_CLOSED, "#")


def _door_state(doors: dict, centre: tuple[float, float]) -> bool | None:
    if not doors:
        return None
    if centre in doors:
        return bool(doors[centre])
    for (x, y), v in doors.items():
        if abs(x - centre[0]) < 2e-3 and abs(y - centre[1]) < 2e-3:
            return bool(v)
    return None


def _obstacles(cv: Canvas, vp: Viewport, view: RobotView) -> None:
    for ob in view.obstacles:
        geom = ob.geometry
        if ob.kind == "box":
            x1, y1, x2, y2 = geom
            cv.segments(_box_segments(x1, y1, x2, y2), vp, OBSTACLE, "%")
            cv.points([((x1 + x2) / 2, (y1 + y2) / 2)], vp, OBSTACLE, "%")
        else:
            x, y, r = geom
            cv.circle(x, y, r, vp, OBSTACLE, "%")
            cv.points([(x, y)], vp, OBSTACLE, "%")


def _people(cv: Canvas, vp: Viewport, view: RobotView) -> None:
    if not view.people:
        return
    p = np.asarray(view.people, dtype=float).reshape(-1, 3)
    for x, y, r in p:
        if vp.scale < 0.12:
            cv.circle(x, y, r, vp, PERSON, "p")
        cv.text_at(x, y, "P", vp, PERSON)


def _plan(cv: Canvas, vp: Viewport, waypoints: Waypoints, view: RobotView,
          style: MapStyle, hidden: frozenset[str] = frozenset()) -> None:
    seq = list(view.sequence)
    if not seq:
        return
    if view.waypoint in seq:
        seq = seq[seq.index(view.waypoint):]
    pts = [waypoints.points[n] for n in seq if n in waypoints.points]
    if not pts:
        return
    xy = [(p.x, p.y) for p in pts]
    if view.estimate is not None:
        xy.insert(0, (view.estimate.x, view.estimate.y))
    if "path" not in hidden:
        cv.polyline(np.array(xy), vp, PLAN, char="~")
    if "circles" not in hidden:
        nxt = pts[0]
        cv.circle(nxt.x, nxt.y, style.reach_radius, vp, REACH, ",")
        cv.circle(nxt.x, nxt.y, style.clearance_radius, vp, CLEAR, "`")


def point_label(n: int, station: bool) -> str:
    """``[5]`` for a station (or the start), ``33`` for a waypoint.

    >>> point_label(5, True), point_label(33, False)
    ('[5]', '33')
    """
    return f"[{n}]" if station else str(n)


def _labels(cv: Canvas, vp: Viewport, waypoints: Waypoints, view: RobotView) -> None:
    current = view.waypoint
    for n, p in waypoints.points.items():
        station = p.is_station or p.is_start
        st = CURRENT if n == current else (STATION if station else WAYPOINT)
        cv.label_at(p.x, p.y, point_label(n, station), vp, st)


def _robot(cv: Canvas, vp: Viewport, pose: Pose) -> tuple[int, int]:
    """The estimate: ``@`` and its heading beside it (``&`` outline when zoomed in)."""
    if vp.scale < 0.1:
        cv.circle(pose.x, pose.y, ROBOT_RADIUS, vp, ROBOT, "&")  # the contact circle
    c, r = vp.cell_of(pose.x, pose.y)
    cv.text(c, r, "@", ROBOT)
    dc = math.cos(pose.theta)
    dr = -math.sin(pose.theta)
    step_c = int(round(dc * 1.0))
    step_r = int(round(dr * 0.8))
    if step_c == 0 and step_r == 0:
        step_c = 1 if dc >= 0 else -1
    cv.text(c + step_c, r + step_r, _heading_char(pose.theta), ROBOT)
    return c, r


def truth_cell(est: Pose | None, truth: Pose, vp: Viewport) -> tuple[int, int] | None:
    """Where ``T`` goes: the estimate's cell moved by the true offset in cells (rounded), or
    ``None`` when the offset is under half a cell both ways (nothing to see at this zoom).

    >>> vp = Viewport(20, 10, 5.0, 5.0, 0.25)
    >>> truth_cell(Pose(5.0, 5.0, 0), Pose(5.02, 5.0, 0), vp) is None
    True
    >>> truth_cell(Pose(5.0, 5.0, 0), Pose(5.5, 5.0, 0), vp)
    (12, 5)
    """
    if est is None:
        return vp.cell_of(truth.x, truth.y)
    dc = (truth.x - est.x) / vp.scale
    dr = -(truth.y - est.y) / vp.row_scale
    if abs(dc) < 0.5 and abs(dr) < 0.5:
        return None
    c, r = vp.cell_of(est.x, est.y)
    return c + int(round(dc)), r + int(round(dr))


def draw_map(world: World, waypoints: Waypoints, view: RobotView, width: int, height: int, *,
             center: tuple[float, float], scale: float, braille: bool = False,
             style: MapStyle | None = None, cursor: bool = False,
             hidden: frozenset[str] = frozenset()) -> Canvas:
    """Draw every layer of the map for ``view`` into a new canvas of ``width`` x ``height``;
    the layers named in ``hidden`` (of :data:`LAYERS`) are left out."""
    style = style or MapStyle()
    w, h = max(width, 1), max(height, 1)
    vp = Viewport(w, h, float(center[0]), float(center[1]), float(scale))
    cv = Canvas(w, h, braille=braille)
    # Text first: mapview's lines and dots never overwrite text. The robot, the truth and the
    # cursor first; labels then go only where they fit whole beside them.
    est = view.estimate
    if est is not None:
        _robot(cv, vp, est)
    if view.truth is not None and "truth" not in hidden:
        cell = truth_cell(est, view.truth, vp)
        if cell is not None and not cv.text_held(*cell):
            cv.text(cell[0], cell[1], "T", TRUTH)
    if cursor and not cv.text_held(*vp.cell_of(center[0], center[1])):
        cv.text_at(center[0], center[1], "*", vp, CURSOR)  # under the robot: the robot shows
    _people(cv, vp, view)
    if "labels" not in hidden:
        _labels(cv, vp, waypoints, view)
    # then lines and points bottom to top: each paints over what is under it
    cv.paint(style.walls(world, vp, cv), WALL)  # walls: rasterised once per view
    if est is not None and view.sonar_ok and "sonar" not in hidden:
        front, back, half = style.sonar_box
        cv.polyline(box_corners(est, front, back, half), vp, SONAR_BOX, closed=True, char=";")
    _plan(cv, vp, waypoints, view, style, hidden)
    if len(view.laser_xy) and "laser" not in hidden:
        cv.points(view.laser_xy, vp, LASER, ".")
    if len(view.sonar_xy) and "sonar" not in hidden:
        cv.points(view.sonar_xy, vp, SONAR, "o")
    _doors(cv, vp, world, waypoints, view, style)  # above the readings: a shut leaf shows
    _obstacles(cv, vp, view)
    return cv


def render_map(world: World, waypoints: Waypoints, view: RobotView, width: int, height: int, *,
               center: tuple[float, float], scale: float, braille: bool = False,
               style: MapStyle | None = None, cursor: bool = False,
               hidden: frozenset[str] = frozenset()) -> list[Strip]:
    """:func:`draw_map` as Textual strips (the map panel's frame)."""
    if width <= 0 or height <= 0:
        return []
    cv = draw_map(world, waypoints, view, width, height, center=center, scale=scale,
                  braille=braille, style=style, cursor=cursor, hidden=hidden)
    return canvas_strips(cv, PALETTE, (style or MapStyle()).strips)


class StripCache:
    """The strips of the last frame by row content: a row that has not changed since (most
    rows: the walls and labels stay, the robot and its readings move) is not rebuilt.

    Holds the rows of one frame (and of one palette): memory stays one frame's.
    """

    def __init__(self) -> None:
        self._palette: list[Style] | None = None
        self._rows: dict[tuple[str, bytes], Strip] = {}

    def strips(self, cv: Canvas, palette: list[Style]) -> list[Strip]:
        """:func:`canvas_strips` of ``cv``, reusing the strips of unchanged rows."""
        if palette is not self._palette:
            self._palette, self._rows = palette, {}
        old, new, out = self._rows, {}, []
        texts = cv.lines()
        for r, text in enumerate(texts):
            key = (text, cv.styles[r].tobytes())
            strip = old.get(key) or new.get(key)
            if strip is None:
                strip = Strip([Segment(t, palette[st]) for t, st in cv.runs(r, text)], cv.cols)
            new[key] = strip
            out.append(strip)
        self._rows = new
        return out


def canvas_strips(cv: Canvas, palette: list[Style], cache: StripCache | None = None
                  ) -> list[Strip]:
    """A canvas as Textual strips, one segment per run of one style (reusing the strips of
    the rows ``cache`` holds, when given)."""
    if cache is not None:
        return cache.strips(cv, palette)
    return [Strip([Segment(text, palette[st]) for text, st in runs], cv.cols)
            for runs in cv.all_runs()]
