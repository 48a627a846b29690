"""The ARIA map file (``.map``) of MobileRobots: Mapper3, MobileSim/AMRISim, ARNL.

Read and written as ARIA's ``ArMap`` documents it (AriaCoda ``src/ArMap.cpp``, the ABNF in
its class comment) and as ``ArMapScan``/``ArMapObject`` read and write it::

    2D-Map                                   ; or 2D-Map-Ex, 2D-Map-Ex2 ...
    MinPos: -11676 -4389                     ; bounding box of DATA (mm)
    MaxPos: 5164 26511
    NumPoints: 23181
    LineMinPos: -11682 -4183                 ; bounding box of LINES (mm)
    LineMaxPos: 5213 26519
    NumLines: 243
    Cairn: RobotHome 5090 3580 54 "" ICON "Home"
    Cairn: GoalWithHeading 2471 -2473 90 "" ICON "room4"
    Cairn: ForbiddenLine -8721 26096 0 "" ICON "" -8721 26096 3707 26136
    LINES
    3680 25836 3677 24307                    ; x1 y1 x2 y2, whole millimetres
    DATA
    -5157 8727                               ; x y, whole millimetres

(No comments exist in the format; the ``;`` above are this docstring's.) Blank lines are
ignored. A Cairn is ``Cairn: TYPE X Y THETA "DESC" ICON "LABEL" [X1 Y1 X2 Y2]`` with X, Y
in mm and THETA in degrees; the optional four numbers are the from/to points of line and
area objects. Other metadata lines (``MapInfo:``, ``Resolution:``, ``CustomInfo:`` ...) are
kept as text but not interpreted; sections of other sensors (``2D-Map-Ex``'s
``SENSOR_LINES``/``SENSOR_DATA``) are skipped.

This module only reads and writes the file; :mod:`robias_console.interop.aria` converts
between it and our world and waypoint files.

Examples
--------
>>> m = parse_aria('2D-Map\\nCairn: RobotHome 0 0 90 "" ICON "Home"\\nLINES\\n0 0 1000 0\\nDATA\\n')
>>> m.lines, m.cairns[0].type, m.cairns[0].theta
(((0, 0, 1000, 0),), 'RobotHome', 90.0)
>>> again = parse_aria(format_aria(m))
>>> (again.lines, again.cairns) == (m.lines, m.cairns)
True
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

INTROS = ("2D-Map", "2D-Map-Ex", "2D-Map-Ex2", "2D-Map-Ex3", "2D-Map-Ex4")
_INT = re.compile(r"^[+-]?\d+$")
_FLOAT = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
_CAIRN_TOKEN = re.compile(r'"[^"]*"|\S+')
_KEY = re.compile(r"^([A-Za-z0-9_.]+):(\s|$)")
_SECTION = re.compile(r"^([A-Za-z0-9.]+_)?(LINES|DATA)$")
_BOX_KEYS = ("MinPos", "MaxPos", "LineMinPos", "LineMaxPos")


@dataclass(frozen=True, slots=True)
class Problem:
    """Something in a map file that cannot be read: 1-based line and column, a message."""

    line: int
    col: int
    message: str

    def format(self, path: str) -> str:
        return f"{path}:{self.line}:{self.col}: error: {self.message}"


class AriaSyntaxError(ValueError):
    """A map file that cannot be read; ``problems`` lists every place (at most 50)."""

    def __init__(self, problems: list[Problem]):
        self.problems = problems
        first = problems[0]
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        super().__init__(f"line {first.line}:{first.col}: {first.message}{more}")


@dataclass(frozen=True, slots=True)
class Cairn:
    """One map object: its type, pose (mm, degrees), description, icon, label and the
    optional from/to points (mm) of line and area objects such as ``ForbiddenLine``."""

    type: str
    x: float
    y: float
    theta: float
    desc: str = ""
    icon: str = "ICON"
    label: str = ""
    fromto: tuple[float, float, float, float] | None = None
    line: int = field(default=0, compare=False)


@dataclass(frozen=True, slots=True)
class AriaMap:
    """The contents of an ARIA map (mm and degrees, as in the file).

    ``boxes`` holds the header's bounding boxes by key (``MinPos``, ``MaxPos``,
    ``LineMinPos``, ``LineMaxPos``) as written; ``num_points``/``num_lines`` the header's
    counts (None when absent). ``lines`` and ``points`` are the default sensor's LINES and
    DATA; ``other`` keeps the metadata lines this module does not interpret, verbatim.
    """

    intro: str = "2D-Map"
    boxes: dict[str, tuple[int, int]] = field(default_factory=dict)
    num_points: int | None = None
    num_lines: int | None = None
    cairns: tuple[Cairn, ...] = ()
    lines: tuple[tuple[int, int, int, int], ...] = ()
    points: tuple[tuple[int, int], ...] = ()
    other: tuple[str, ...] = ()

    def data_bounds(self) -> tuple[float, float, float, float] | None:
        """``(xmin, ymin, xmax, ymax)`` in mm of everything in the map: header boxes, lines,
        points and cairns (poses and from/to points); None for an empty map."""
        xs: list[float] = []
        ys: list[float] = []
        for x, y in self.boxes.values():
            xs.append(x)
            ys.append(y)
        for x1, y1, x2, y2 in self.lines:
            xs += (x1, x2)
            ys += (y1, y2)
        for x, y in self.points:
            xs.append(x)
            ys.append(y)
        for c in self.cairns:
            if c.fromto is not None:
                xs += (c.fromto[0], c.fromto[2])
                ys += (c.fromto[1], c.fromto[3])
            if c.fromto is None or c.type != "ForbiddenLine":
                xs.append(c.x)
                ys.append(c.y)
        if not xs:
            return None
        return (min(xs), min(ys), max(xs), max(ys))


def _unquote(tok: str) -> str:
    return tok[1:-1] if len(tok) >= 2 and tok[0] == tok[-1] == '"' else tok


def _parse_cairn(lineno: int, body: str, col0: int, out: list[Problem]) -> Cairn | None:
    toks = [(m.group(), m.start() + col0) for m in _CAIRN_TOKEN.finditer(body)]
    usage = 'Cairn: TYPE X Y THETA "DESC" ICON "LABEL" [X1 Y1 X2 Y2]'
    if len(toks) < 7:
        out.append(Problem(lineno, col0, f"a Cairn needs at least 7 values, got {len(toks)}: "
                           f"write `{usage}`"))
        return None
    nums: list[float] = []
    for tok, col in toks[1:4]:
        if not _FLOAT.match(tok) or not math.isfinite(float(tok)):
            out.append(Problem(lineno, col, f"expected a number (mm or degrees), got `{tok}`"))
            return None
        nums.append(float(tok))
    for tok, col in (toks[4], toks[6]):
        if not (len(tok) >= 2 and tok[0] == tok[-1] == '"'):
            out.append(Problem(lineno, col, f"expected a quoted text, got `{tok}`: write "
                               f"`{usage}`"))
            return None
    fromto = None
    rest = toks[7:]
    if len(rest) >= 4:
        vals = []
        for tok, col in rest[:4]:
            if not _FLOAT.match(tok) or not math.isfinite(float(tok)):
                out.append(Problem(lineno, col, f"expected a from/to coordinate (mm), got "
                                   f"`{tok}`"))
                return None
            vals.append(float(tok))
        fromto = (vals[0], vals[1], vals[2], vals[3])
        rest = rest[4:]
    if rest:
        out.append(Problem(lineno, rest[0][1], f"unexpected `{rest[0][0]}` after the Cairn: "
                           f"write `{usage}`"))
        return None
    return Cairn(toks[0][0], nums[0], nums[1], nums[2], _unquote(toks[4][0]), toks[5][0],
                 _unquote(toks[6][0]), fromto, lineno)


def _ints(lineno: int, raw: str, n: int, what: str, out: list[Problem]) -> tuple[int, ...] | None:
    toks = [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", raw)]
    if len(toks) != n:
        out.append(Problem(lineno, toks[0][1] if toks else 1,
                           f"expected {what} ({n} whole numbers in mm), got {len(toks)} values"))
        return None
    for tok, col in toks:
        if not _INT.match(tok):
            out.append(Problem(lineno, col, f"expected a whole number of mm in {what}, got "
                               f"`{tok}`"))
            return None
    return tuple(int(t) for t, _ in toks)


def parse_aria(text: str) -> AriaMap:
    """Parse the text of an ARIA map.

    Raises
    ------
    AriaSyntaxError
        With every line that cannot be read (line, column, what was expected).

    Examples
    --------
    >>> parse_aria("2D-Map\\nLINES\\n0 0 10 x\\n")
    Traceback (most recent call last):
    ...
    robias_console.interop.aria_file.AriaSyntaxError: line 3:8: expected a whole number \
of mm in a LINES entry, got `x`
    """
    problems: list[Problem] = []
    rows = text.splitlines()
    first = next((i for i, r in enumerate(rows) if r.strip()), None)
    if first is None:
        raise AriaSyntaxError([Problem(1, 1, "empty file: an ARIA map begins with `2D-Map`")])
    intro = rows[first].strip()
    if intro not in INTROS:
        raise AriaSyntaxError([Problem(first + 1, 1, f"expected `2D-Map` (or 2D-Map-Ex..) "
                                       f"on the first line, got `{intro[:40]}`")])
    boxes: dict[str, tuple[int, int]] = {}
    counts: dict[str, int] = {}
    cairns: list[Cairn] = []
    lines: list[tuple[int, int, int, int]] = []
    points: list[tuple[int, int]] = []
    other: list[str] = []
    section = None  # None: metadata; "LINES", "DATA"; "skip": another sensor's section
    for i in range(first + 1, len(rows)):
        if len(problems) >= 50:
            break
        lineno, raw = i + 1, rows[i].rstrip("\r")
        stripped = raw.strip()
        if not stripped:
            continue
        sec = _SECTION.match(stripped)
        if sec:
            section = "skip" if sec.group(1) else sec.group(2)
            continue
        if section == "LINES":
            v = _ints(lineno, raw, 4, "a LINES entry", problems)
            if v is not None:
                lines.append(v)  # type: ignore[arg-type]
            continue
        if section == "DATA":
            v = _ints(lineno, raw, 2, "a DATA point", problems)
            if v is not None:
                points.append(v)  # type: ignore[arg-type]
            continue
        if section == "skip":
            continue
        m = _KEY.match(stripped)
        if not m:
            problems.append(Problem(lineno, raw.find(stripped) + 1,
                                    f"expected a metadata line `KEY: ...`, LINES or DATA, got "
                                    f"`{stripped[:40]}`"))
            continue
        key = m.group(1)
        body_at = raw.find(":") + 1
        body = raw[body_at:]
        if key == "Cairn":
            c = _parse_cairn(lineno, body, body_at + 1, problems)
            if c is not None:
                cairns.append(c)
        elif key in _BOX_KEYS:
            v = _ints(lineno, " " * body_at + body, 2, f"`{key}:`", problems)
            if v is not None:
                boxes[key] = (v[0], v[1])
        elif key in ("NumPoints", "NumLines"):
            v = _ints(lineno, " " * body_at + body, 1, f"`{key}:`", problems)
            if v is not None:
                counts[key] = v[0]
        else:
            other.append(stripped)
    if problems:
        raise AriaSyntaxError(problems)
    return AriaMap(intro, boxes, counts.get("NumPoints"), counts.get("NumLines"),
                   tuple(cairns), tuple(lines), tuple(points), tuple(other))


def _num(v: float) -> str:
    """A number as ARIA files write it: whole when it is, else up to 6 decimals."""
    if float(v).is_integer():
        return str(int(v))
    return f"{v:.6f}".rstrip("0").rstrip(".")


def format_cairn(c: Cairn) -> str:
    """``Cairn: TYPE X Y THETA "DESC" ICON "LABEL" [X1 Y1 X2 Y2]``."""
    s = (f'Cairn: {c.type} {_num(c.x)} {_num(c.y)} {_num(c.theta)} "{c.desc}" {c.icon} '
         f'"{c.label}"')
    if c.fromto is not None:
        s += " " + " ".join(_num(v) for v in c.fromto)
    return s


def format_aria(m: AriaMap) -> str:
    """The text of an ARIA map: intro, header (boxes and counts in ArMapScan's order),
    the other metadata, the Cairns, then LINES and DATA. The counts written are the real
    ones, and left out when zero (ARIA refuses ``NumPoints: 0``: ``getArgUInt`` accepts only
    counts above 0, and its own writer leaves them out); the boxes are written as held."""
    out = [m.intro]
    for key in ("MinPos", "MaxPos"):
        if key in m.boxes:
            out.append(f"{key}: {m.boxes[key][0]} {m.boxes[key][1]}")
    if m.points:  # a count of 0 is refused by ARIA (ArArgumentBuilder::getArgUInt wants > 0)
        out.append(f"NumPoints: {len(m.points)}")
    for key in ("LineMinPos", "LineMaxPos"):
        if key in m.boxes:
            out.append(f"{key}: {m.boxes[key][0]} {m.boxes[key][1]}")
    if m.lines:
        out.append(f"NumLines: {len(m.lines)}")
    out += list(m.other)
    out += [format_cairn(c) for c in m.cairns]
    out.append("LINES")
    out += [f"{a} {b} {c} {d}" for a, b, c, d in m.lines]
    out.append("DATA")
    out += [f"{a} {b}" for a, b in m.points]
    return "\n".join(out) + "\n"
