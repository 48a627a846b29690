"""Our floor as an ARIA map and back: world + stations <-> ``.map`` (MobileSim, ARNL).

Export (:func:`aria_from_map`):

- every world segment a sensor sees becomes a ``LINES`` entry; the segments no sensor sees
  (``;@visible none``: table tops, which only the map keeps the robot from) become
  ``Cairn: ForbiddenLine`` objects, which ARNL never crosses and MobileSim does not draw;
- point 1 becomes ``Cairn: RobotHome`` with its heading: where AMRISim places the robot
  (``main.cc``: the first ``RobotHome``, else the first ``Dock``);
- each station becomes ``Cairn: GoalWithHeading`` when its final angle is written, else
  ``Cairn: Goal``; the label is the station's number, or the name kept by an import;
- ``LineMinPos``/``LineMaxPos``/``NumLines`` describe the lines; ``MinPos``/``MaxPos`` the
  world rectangle; there is no ``NumPoints`` (we have no laser points, ARIA's bounds then come
  from the lines, and ARIA refuses a count of 0). Headings are written in ARIA's range
  (-180, 180].

Import (:func:`map_from_aria`) is the inverse, with the extensions below kept in comments
(Saphira and our parsers ignore them) so that an export gives the same map back:

- ``;@aria offset DX DY`` in the world: ARIA coordinates + offset = world coordinates
  (mm). ARIA maps are centred anywhere; our worlds start at 0 0 (DESIGN 4.1);
- a world segment whose line ends in ``;@aria border`` was added by the import to close
  the world's border rectangle and is not exported;
- a point whose line ends in ``;@aria "LABEL"`` is exported as a goal with that label.

Examples
--------
>>> from robias_console.interop.aria_file import parse_aria
>>> m = parse_aria('2D-Map\\nCairn: GoalWithHeading 500 500 90 "" ICON "hall"\\n'
...                'LINES\\n-1000 0 1000 0\\nDATA\\n')
>>> imported = map_from_aria(m, "hall.map")
>>> [ln for ln in imported.interpoints_text.splitlines() if ln[:1].isdigit()]
['2 1500 500 90 ;@aria "hall"']
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from core.interpoints import FIRST_INTERMEDIATE, FIRST_STATION, LAST_STATION, parse_interpoints
from core.world import parse_world
from robias_console.interop.aria_file import AriaMap, Cairn
from robias_console.mapfiles import MapFiles

_OFFSET = re.compile(r"^\s*;@aria\s+offset\s+(\S+)\s+(\S+)\s*$", re.IGNORECASE)
_BORDER = re.compile(r";@aria\s+border\b", re.IGNORECASE)
_LABEL = re.compile(r';@aria\s+"([^"]*)"')
_GOALS = ("Goal", "GoalWithHeading")


def _mm(v: float) -> int:
    """Metres to whole millimetres (ARIA's LINES are integers)."""
    return int(round(v * 1000.0))


def _aria_degrees(rad: float) -> float:
    """An angle in radians as ARIA's degrees in (-180, 180], rounded to 1e-6."""
    d = round(math.degrees(rad), 6) % 360.0
    d = d - 360.0 if d > 180.0 else d
    return d + 0.0  # no -0.0


def _offset(world_text: str) -> tuple[float, float]:
    for raw in world_text.splitlines():
        m = _OFFSET.match(raw)
        if m:
            try:
                return float(m.group(1)), float(m.group(2))
            except ValueError:
                return 0.0, 0.0
    return 0.0, 0.0


def aria_from_map(files: MapFiles) -> AriaMap:
    """The world and waypoints of a map folder as an ARIA map (see the module docstring).

    Examples
    --------
    >>> from robias_console.mapfiles import load_map
    >>> m = aria_from_map(load_map(None))              # the IAS floor
    >>> [c for c in m.cairns if c.type == "RobotHome"][0].theta
    180.0
    """
    world, wp = files.world, files.waypoints
    dx, dy = _offset(files.world_text)
    rows = files.world_text.splitlines()
    lines: list[tuple[int, int, int, int]] = []
    forbidden: list[Cairn] = []
    for seg, seen_l, seen_s, src in zip(world.segments, world.laser_visible,
                                        world.sonar_visible, world.lines, strict=True):
        if 0 < src <= len(rows) and _BORDER.search(rows[src - 1]):
            continue
        x1, y1, x2, y2 = (_mm(seg[0]) - round(dx), _mm(seg[1]) - round(dy),
                          _mm(seg[2]) - round(dx), _mm(seg[3]) - round(dy))
        if seen_l or seen_s:
            lines.append((x1, y1, x2, y2))
        else:
            forbidden.append(Cairn("ForbiddenLine", x1, y1, 0.0, "", "ICON", "",
                                   (x1, y1, x2, y2)))
    itext = files.interpoints_text.splitlines()
    cairns: list[Cairn] = []
    home = wp.points.get(1)
    if home is not None:
        cairns.append(Cairn("RobotHome", _mm(home.x) - dx, _mm(home.y) - dy,
                            _aria_degrees(home.final_angle), "", "ICON", "Home"))
    elif world.start is not None:
        s = world.start
        cairns.append(Cairn("RobotHome", _mm(s.x) - dx, _mm(s.y) - dy,
                            _aria_degrees(s.theta), "", "ICON", "Home"))
    for n in sorted(wp.points):
        p = wp.points[n]
        raw = itext[p.line - 1] if 0 < p.line <= len(itext) else ""
        tag = _LABEL.search(raw)
        if not (p.is_station or tag):
            continue
        label = tag.group(1) if tag else str(n)
        heading = (p.line, "angle") in wp.spans
        cairns.append(Cairn("GoalWithHeading" if heading else "Goal", _mm(p.x) - dx,
                            _mm(p.y) - dy, _aria_degrees(p.final_angle) if heading else 0.0,
                            "", "ICON", label))
    cairns += forbidden
    boxes: dict[str, tuple[int, int]] = {
        "MinPos": (-round(dx), -round(dy)),
        "MaxPos": (_mm(world.width) - round(dx), _mm(world.height) - round(dy)),
    }
    if lines:
        xs = [v for ln in lines for v in (ln[0], ln[2])]
        ys = [v for ln in lines for v in (ln[1], ln[3])]
        boxes["LineMinPos"] = (min(xs), min(ys))
        boxes["LineMaxPos"] = (max(xs), max(ys))
    return AriaMap("2D-Map", boxes, None, len(lines), tuple(cairns), tuple(lines), (), ())


# --------------------------------------------------------------------------- import


class AriaImportError(ValueError):
    """An ARIA map that parses but cannot become a world (e.g. nothing in it)."""


@dataclass(frozen=True)
class ImportedMap:
    """What an import writes: the world and waypoint texts, and notes for the user."""

    world_text: str
    interpoints_text: str
    notes: tuple[str, ...]


def _fmt(v: float) -> str:
    """mm for our files: whole when it is, else up to 3 decimals."""
    r = round(v, 3)
    return str(int(r)) if float(r).is_integer() else f"{r:.3f}".rstrip("0")


def _our_degrees(theta: float) -> str:
    """ARIA degrees (any range) as our 0..360 (DESIGN 4.2: final angles 0..360)."""
    return _fmt(round(theta, 6) % 360.0)


def _station_numbers(goals: list[Cairn]) -> tuple[list[int], list[str]]:
    """Point numbers for the goals: a goal labelled with a free station number keeps it;
    the others take the free station numbers in file order, then intermediate numbers."""
    notes: list[str] = []
    taken: dict[int, int] = {}
    for i, g in enumerate(goals):
        if re.fullmatch(r"\d+", g.label) and FIRST_STATION <= int(g.label) <= LAST_STATION \
                and int(g.label) not in taken:
            taken[int(g.label)] = i
    numbers = [0] * len(goals)
    for n, i in taken.items():
        numbers[i] = n
    free = (n for n in range(FIRST_STATION, LAST_STATION + 1) if n not in taken)
    extra = FIRST_INTERMEDIATE
    for i in range(len(goals)):
        if numbers[i]:
            continue
        n = next(free, None)
        if n is None:
            n, extra = extra, extra + 1
            notes.append(f"goal {goals[i].label!r} (line {goals[i].line}) became intermediate "
                         f"point {n}: only {LAST_STATION - FIRST_STATION + 1} stations exist")
        numbers[i] = n
    return numbers, notes


def map_from_aria(m: AriaMap, name: str) -> ImportedMap:
    """An ARIA map as an ``Ias.wld``-style world and a starter ``interpoints.txt``.

    The world holds the map's LINES (verbatim inside a ``push`` of the offset), its
    ForbiddenLines as segments no sensor sees (``;@visible none``: the navigator plans
    around them, the simulator's robot cannot cross them either), the border rectangle
    where the lines do not close it, and the home as ``position``. The waypoint file holds
    point 1 (the first ``RobotHome``, else the first ``Dock``, as AMRISim chooses) and the
    goals as stations, with no edges: the graph is the user's to complete.

    Raises
    ------
    AriaImportError
        When the map has no LINES and no DATA (nothing to make a world of), a ForbiddenLine
        lacks its end points, or the files made of it would not pass their own parsers.
    """
    bounds = m.data_bounds()
    if bounds is None or not (m.lines or m.points):
        raise AriaImportError(f"{name}: the map has no LINES and no DATA: nothing to import")
    x0, y0, x1, y1 = bounds
    width, height = x1 - x0, y1 - y0
    if width <= 0 or height <= 0:
        raise AriaImportError(f"{name}: the map's extent is {_fmt(width)} x {_fmt(height)} "
                              "mm: a world needs a positive width and height")
    dx, dy = -x0, -y0
    notes: list[str] = []
    home = next((c for c in m.cairns if c.type == "RobotHome"), None)
    if home is None:
        home = next((c for c in m.cairns if c.type == "Dock"), None)
        if home is not None:
            notes.append(f"no RobotHome: point 1 is the Dock of line {home.line}, as AMRISim "
                         "places the robot")
    goals = [c for c in m.cairns if c.type in _GOALS]
    forbidden = [c for c in m.cairns if c.type == "ForbiddenLine"]
    for c in forbidden:
        if c.fromto is None:
            raise AriaImportError(f"{name}:{c.line}: a ForbiddenLine needs its from/to points "
                                  "`X1 Y1 X2 Y2` after the label")
    used = {id(c) for c in [home, *goals, *forbidden] if c is not None}
    skipped: dict[str, int] = {}
    for c in m.cairns:
        if id(c) not in used:
            skipped[c.type] = skipped.get(c.type, 0) + 1
    if skipped:
        notes.append("not imported (no counterpart in our files): " + ", ".join(
            f"{n} {t}" for t, n in sorted(skipped.items())))
    if m.points:
        notes.append(f"{len(m.points)} DATA points read (they set the extent) but not made "
                     "walls: the world is made of the LINES")
    w = [f";;; World imported from the ARIA map {name} by `robias import aria`.",
         ";;; ARIA coordinates + offset = world coordinates (mm); `robias export aria` "
         "subtracts it.",
         f";@aria offset {_fmt(dx)} {_fmt(dy)}",
         f"width {_fmt(width)}",
         f"height {_fmt(height)}",
         ""]
    body = [f";; LINES of {name}, in ARIA coordinates", f"push {_fmt(dx)} {_fmt(dy)} 0"]
    body += [f"{a} {b} {c} {d}" for a, b, c, d in m.lines]
    body.append("pop")
    if forbidden:
        body += ["", ";; ForbiddenLines: in the map, invisible to the sensors", ";@visible none",
                 f"push {_fmt(dx)} {_fmt(dy)} 0"]
        body += [" ".join(_fmt(v) for v in c.fromto) for c in forbidden if c.fromto]
        body += ["pop", ";@visible all"]
    if home is not None:
        body += ["", f"position {_fmt(home.x + dx)} {_fmt(home.y + dy)} "
                 f"{_our_degrees(home.theta)}"]
    border = [f"0 0 {_fmt(width)} 0 ;@aria border", f"{_fmt(width)} 0 {_fmt(width)} "
              f"{_fmt(height)} ;@aria border", f"{_fmt(width)} {_fmt(height)} 0 "
              f"{_fmt(height)} ;@aria border", f"0 {_fmt(height)} 0 0 ;@aria border"]
    closed = not any(d.code == "W113" for d in parse_world("\n".join(w + body)).diagnostics)
    if not closed:
        w += [";; The world's border rectangle (not in the ARIA map)", *border, ""]
    world_text = "\n".join(w + body) + "\n"

    numbers, more = _station_numbers(goals)
    notes += more
    ip = [f";;; Waypoints imported from the ARIA map {name} by `robias import aria`: the",
          ";;; robot's home (point 1) and the goals (stations). Complete the graph: "
          "intermediate",
          ";;; points (32 and above), EDGE lines and localization info, in the console's "
          "editor",
          ";;; (`robias console`, key e); `robias validate` checks it.",
          ""]
    if home is not None:
        ip.append(f"1 {_fmt(home.x + dx)} {_fmt(home.y + dy)} {_our_degrees(home.theta)}"
                  f" ; ARIA {home.type}")
    else:
        notes.append("the map has no RobotHome and no Dock: write point 1 (the start) yourself")
    for n, g in sorted(zip(numbers, goals, strict=True), key=lambda t: t[0]):
        angle = f" {_our_degrees(g.theta)}" if g.type == "GoalWithHeading" else ""
        tag = f' ;@aria "{g.label}"' if g.label != str(n) else ""
        ip.append(f"{n} {_fmt(g.x + dx)} {_fmt(g.y + dy)}{angle}{tag}")
    interpoints_text = "\n".join(ip) + "\n"
    # what we write must read back; a map beyond what our files allow (say a world larger
    # than the world language accepts) is said so, with the first problem
    syntax = [d for d in parse_interpoints(interpoints_text).diagnostics
              if d.code.startswith("E2")]  # the graph's own errors are the user's to fix
    for what, diags in (("world", parse_world(world_text).diagnostics),
                        ("waypoint file", syntax)):
        errors = [d for d in diags if d.is_error]
        if errors:
            raise AriaImportError(f"{name}: the {what} made of it would have "
                                  f"{len(errors)} error(s), the first: {errors[0].message}")
    return ImportedMap(world_text, interpoints_text, tuple(notes))
