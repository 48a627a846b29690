"""The waypoint language (``interpoints.txt``): points, edges with doors, corners.

Syntax (thesis 4.1.5.3, DESIGN 4.2)::

    ; comment
    N X Y [FINAL_ANGLE] [CORNER | CORRIDOR WIDTH H|V | WALL COORD H|V]   ; H|V: HORIZONTAL|VERTICAL
    EDGE A B [COST] [DOOR X Y HORIZONTAL|VERTICAL]
    CORNER X Y ORIENTATION CONCAVE|CONVEX

Millimetres and degrees in the file, metres and radians in the model.

Diagnostic codes of the language itself (the semantic checks, ``E3xx``/``W3xx`` and
``E4xx``/``W4xx``, live in :mod:`core.checks` and :mod:`core.worldchecks`):

====  ===========================================================================
E201  unknown command (a line starts with a point number, ``EDGE`` or ``CORNER``)
E202  a parameter is not a number
E203  a mandatory parameter is missing
E204  unexpected text after a complete command
E205  a point number is not a whole number
E206  unknown localization info (expected CORNER, CORRIDOR or WALL)
E207  expected HORIZONTAL or VERTICAL
E208  expected CONCAVE or CONVEX
E209  expected DOOR after an edge's relative cost
E210  a coordinate is negative (the thesis keeps all coordinates positive)
E211  an angle is outside 0..360 degrees
E212  a relative cost is not positive
E213  a corridor width is not positive
E214  localization info without the final angle before it
E215  DOOR without the relative cost before it
E216  a point number of more than 9 digits
====  ===========================================================================
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import TYPE_CHECKING

from core.diagnostics import Diagnostic, Severity, sort_key

if TYPE_CHECKING:
    from core.world import World

START = 1
FIRST_STATION = 2
LAST_STATION = 31
FIRST_INTERMEDIATE = 32

MM = 0.001


class Orientation(StrEnum):
    HORIZONTAL = "HORIZONTAL"
    VERTICAL = "VERTICAL"


class LocalizationKind(StrEnum):
    CORNER = "CORNER"
    CORRIDOR = "CORRIDOR"
    WALL = "WALL"


@dataclass(frozen=True, slots=True)
class Localization:
    """Localization info of a point.

    ``width`` (m) is set for CORRIDOR, ``coord`` (m) for WALL (the wall's y when
    HORIZONTAL, x when VERTICAL), ``orientation`` for both.
    """

    kind: LocalizationKind
    orientation: Orientation | None = None
    width: float | None = None
    coord: float | None = None


@dataclass(frozen=True, slots=True)
class Point:
    """A start point (1), station (2..31) or intermediate point (>= 32), in metres/radians."""

    number: int
    x: float
    y: float
    final_angle: float = 0.0
    localization: Localization | None = None
    line: int = 0

    @property
    def is_start(self) -> bool:
        return self.number == START

    @property
    def is_station(self) -> bool:
        return FIRST_STATION <= self.number <= LAST_STATION

    @property
    def is_intermediate(self) -> bool:
        return self.number >= FIRST_INTERMEDIATE

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True, slots=True)
class Door:
    """A door crossed by an edge: its centre (m) and the orientation of its wall."""

    x: float
    y: float
    orientation: Orientation


@dataclass(frozen=True, slots=True)
class Edge:
    """An undirected edge; plan weight = Euclidean length x ``cost``."""

    a: int
    b: int
    cost: float = 1.0
    door: Door | None = None
    line: int = 0

    @property
    def key(self) -> frozenset[int]:
        return frozenset((self.a, self.b))


@dataclass(frozen=True, slots=True)
class Corner:
    """A corner of the world: where two walls meet (m), and the direction (rad) of its
    bisector pointing into the solid material (DESIGN 4.2)."""

    x: float
    y: float
    orientation: float
    convex: bool
    line: int = 0


Span = tuple[int, int]


@dataclass(frozen=True)
class Waypoints:
    """The parsed contents of an ``interpoints.txt`` file, with its diagnostics.

    ``points`` maps each valid point number (>= 1) to its first declaration. ``spans``
    locates the tokens of each line for diagnostics: ``(line, role) -> (col, end_col)``
    with roles such as ``"number"``, ``"x"``, ``"loc"``, ``"cost"``, ``"door"``.
    """

    points: Mapping[int, Point] = field(default_factory=lambda: MappingProxyType({}))
    edges: tuple[Edge, ...] = ()
    corners: tuple[Corner, ...] = ()
    diagnostics: tuple[Diagnostic, ...] = ()
    spans: Mapping[tuple[int, str], Span] = field(
        default_factory=lambda: MappingProxyType({}), compare=False, repr=False)

    @property
    def ok(self) -> bool:
        """True when there is no error: the file may be loaded into the navigator."""
        return not any(d.is_error for d in self.diagnostics)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if not d.is_error]

    @property
    def stations(self) -> list[int]:
        return sorted(n for n, p in self.points.items() if p.is_station)

    def edge(self, a: int, b: int) -> Edge | None:
        """The first edge between ``a`` and ``b`` (either direction), or None."""
        key = frozenset((a, b))
        return next((e for e in self.edges if e.key == key), None)

    def span(self, line: int, role: str) -> Span:
        """Columns of a token of ``line`` (the whole line's text when unknown)."""
        return self.spans.get((line, role)) or self.spans.get((line, "line")) or (1, 2)


# --------------------------------------------------------------------------- parser

_TOKEN = re.compile(r"\S+")
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
_INTEGER = re.compile(r"^[+-]?\d+$")
MAX_POINT_DIGITS = 9
"""Point numbers have at most this many digits: a longer one is an error (E216), and is
never handed to ``int()`` (whose string limit is 4,300 digits)."""


def _shown(text: str, limit: int = 24) -> str:
    """``text`` for a message: cut to ``limit`` characters with its length when longer."""
    return text if len(text) <= limit else f"{text[:limit - 4]}... ({len(text)} characters)"


def _too_long(text: str) -> bool:
    return len(text.lstrip("+-").lstrip("0")) > MAX_POINT_DIGITS
_ORIENT_WORDS = {"HORIZONTAL", "VERTICAL"}
_LOC_WORDS = {"CORNER", "CORRIDOR", "WALL"}


@dataclass(slots=True)
class _Tok:
    text: str
    col: int
    end: int

    @property
    def upper(self) -> str:
        return self.text.upper()


class _Line:
    """One line's tokens, consumed left to right, reporting what it finds."""

    def __init__(self, lineno: int, toks: list[_Tok], out: list[Diagnostic],
                 spans: dict[tuple[int, str], Span]):
        self.lineno = lineno
        self.toks = toks
        self.i = 0
        self.out = out
        self.spans = spans
        self.failed = False
        self.missing = False
        spans[(lineno, "line")] = (toks[0].col, toks[-1].end)

    # -- reporting
    def error(self, tok: _Tok | None, code: str, msg: str, hint: str,
              sev: Severity = Severity.ERROR) -> None:
        col, end = (tok.col, tok.end) if tok else self.eol()
        self.out.append(Diagnostic(sev, self.lineno, col, end, code, msg, hint))
        if sev is Severity.ERROR:
            self.failed = True

    def eol(self) -> Span:
        e = self.toks[-1].end
        return (e, e + 1)

    # -- consuming
    def peek(self) -> _Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> _Tok | None:
        t = self.peek()
        if t is not None:
            self.i += 1
        return t

    def mark(self, role: str, tok: _Tok) -> None:
        self.spans[(self.lineno, role)] = (tok.col, tok.end)

    def missing_param(self, what: str, usage: str) -> None:
        """Report the first missing parameter of a line (the rest follow from it)."""
        if not self.missing:
            self.error(None, "E203", f"missing {what}", f"write `{usage}`")
        self.missing = self.failed = True

    def number(self, role: str, what: str, usage: str, *, positive_coord: bool = False,
               angle: bool = False) -> float | None:
        tok = self.take()
        if tok is None:
            self.missing_param(what, usage)
            return None
        self.mark(role, tok)
        if not _NUMBER.match(tok.text):
            hint = f"write `{usage}`"
            if "," in tok.text:
                hint += " (decimals with a point: 1.2, not 1,2)"
            self.error(tok, "E202", f"{what} must be a number, got `{_shown(tok.text)}`", hint)
            return None
        v = float(tok.text)
        if not math.isfinite(v):
            self.error(tok, "E202", f"`{_shown(tok.text)}` is not a finite number",
                       f"write `{usage}`")
            return None
        if positive_coord and v < 0:
            self.error(tok, "E210", f"{what} {tok.text} is negative",
                       "all coordinates are positive: the origin is the world's lower left corner")
            return None
        if angle and not 0.0 <= v <= 360.0:
            self.error(tok, "E211", f"{what} {tok.text} is outside 0..360 degrees",
                       "write an angle between 0 and 360 degrees")
            return None
        return v

    def word(self, role: str, choices: set[str], code: str, what: str,
             usage: str) -> str | None:
        tok = self.take()
        if tok is None:
            self.missing_param(what, usage)
            return None
        self.mark(role, tok)
        if tok.upper not in choices:
            self.error(tok, code, f"expected {what}, got `{tok.text}`", f"write `{usage}`")
            return None
        return tok.upper

    def end(self, usage: str) -> None:
        if self.i < len(self.toks) and not self.failed:
            first = self.toks[self.i]
            self.out.append(Diagnostic(
                Severity.ERROR, self.lineno, first.col, self.toks[-1].end, "E204",
                f"unexpected `{first.text}` after a complete command",
                f"the command is `{usage}`; put comments after `;`"))
            self.failed = True


_POINT_USAGE = "N X Y [FINAL_ANGLE] [CORNER | CORRIDOR WIDTH H|V | WALL COORD H|V]"
_EDGE_USAGE = "EDGE A B [COST] [DOOR X Y HORIZONTAL|VERTICAL]"
_CORNER_USAGE = "CORNER X Y ORIENTATION CONCAVE|CONVEX"


def _parse_point(ln: _Line) -> Point | None:
    head = ln.take()
    assert head is not None
    ln.mark("number", head)
    if not _INTEGER.match(head.text):
        ln.error(head, "E205", f"point number `{_shown(head.text)}` is not a whole number",
                 "number points 1 (start), 2..31 (stations), 32 and above (intermediate)")
        return None
    if _too_long(head.text):
        ln.error(head, "E216", f"point number `{_shown(head.text)}` has more than "
                 f"{MAX_POINT_DIGITS} digits",
                 "number points 1 (start), 2..31 (stations), 32 and above (intermediate)")
        return None
    number = int(head.text)
    x = ln.number("x", "X coordinate (mm)", _POINT_USAGE, positive_coord=True)
    y = ln.number("y", "Y coordinate (mm)", _POINT_USAGE, positive_coord=True)
    angle = 0.0
    loc: Localization | None = None
    nxt = ln.peek()
    if nxt is not None and nxt.upper not in _LOC_WORDS:
        a = ln.number("angle", "final angle (degrees)", _POINT_USAGE, angle=True)
        angle = a if a is not None else 0.0
    elif nxt is not None:
        ln.error(nxt, "E214", f"`{nxt.text}` needs the final angle written before it",
                 f"write the final angle (0 on an intermediate point): `{_POINT_USAGE}`")
    nxt = ln.take()
    if nxt is not None:
        ln.mark("loc", nxt)
        kind = nxt.upper
        if kind == "CORNER":
            loc = Localization(LocalizationKind.CORNER)
        elif kind == "CORRIDOR":
            usage = "CORRIDOR WIDTH HORIZONTAL|VERTICAL"
            w = ln.number("width", "corridor width (mm)", usage)
            if w is not None and w <= 0:
                ln.error(ln.toks[ln.i - 1], "E213", "the corridor width must be positive",
                         "write the distance between both corridor walls in mm")
                w = None
            o = ln.word("orient", _ORIENT_WORDS, "E207", "HORIZONTAL or VERTICAL", usage)
            if w is not None and o is not None:
                loc = Localization(LocalizationKind.CORRIDOR, Orientation(o), width=w * MM)
        elif kind == "WALL":
            usage = "WALL COORD HORIZONTAL|VERTICAL"
            c = ln.number("coord", "wall coordinate (mm)", usage, positive_coord=True)
            o = ln.word("orient", _ORIENT_WORDS, "E207", "HORIZONTAL or VERTICAL", usage)
            if c is not None and o is not None:
                loc = Localization(LocalizationKind.WALL, Orientation(o), coord=c * MM)
        else:
            ln.error(nxt, "E206", f"unknown localization info `{nxt.text}`",
                     "write CORNER, CORRIDOR WIDTH H|V or WALL COORD H|V (or nothing)")
    ln.end(_POINT_USAGE)
    if x is None or y is None:
        return None
    return Point(number, x * MM, y * MM, math.radians(angle), loc, ln.lineno)


def _parse_edge(ln: _Line) -> Edge | None:
    ln.mark("keyword", ln.toks[0])
    ln.i = 1
    ends: list[int | None] = []
    for role, what in (("a", "first point number"), ("b", "second point number")):
        tok = ln.take()
        if tok is None:
            ln.missing_param(what, _EDGE_USAGE)
            ends.append(None)
            continue
        ln.mark(role, tok)
        if not _INTEGER.match(tok.text):
            ln.error(tok, "E205", f"expected a point number, got `{_shown(tok.text)}`",
                     f"write `{_EDGE_USAGE}` with whole point numbers")
            ends.append(None)
        elif _too_long(tok.text):
            ln.error(tok, "E216", f"point number `{_shown(tok.text)}` has more than "
                     f"{MAX_POINT_DIGITS} digits",
                     f"write `{_EDGE_USAGE}` with the numbers of declared points")
            ends.append(None)
        else:
            ends.append(int(tok.text))
    cost = 1.0
    door: Door | None = None
    nxt = ln.peek()
    if nxt is not None and nxt.upper != "DOOR":
        c = ln.number("cost", "relative cost", _EDGE_USAGE)
        if c is not None and c <= 0:
            ln.error(ln.toks[ln.i - 1], "E212", f"relative cost {c:g} is not positive",
                     "write 1.0 for an easy edge, 1.1..1.5 for a harder one")
        elif c is not None:
            cost = c
        nxt = ln.peek()
        if nxt is not None and nxt.upper != "DOOR" and not ln.failed:
            ln.take()
            ln.mark("door", nxt)
            ln.error(nxt, "E209", f"expected DOOR after the relative cost, got `{nxt.text}`",
                     f"write `{_EDGE_USAGE}`")
    elif nxt is not None:
        ln.error(nxt, "E215", "DOOR needs the relative cost written before it",
                 "write `EDGE A B 1.0 DOOR X Y HORIZONTAL|VERTICAL`")
    nxt = ln.peek()
    if nxt is not None and nxt.upper == "DOOR":
        ln.take()
        ln.mark("door", nxt)
        usage = "DOOR X Y HORIZONTAL|VERTICAL"
        dx = ln.number("door_x", "door centre X (mm)", usage, positive_coord=True)
        dy = ln.number("door_y", "door centre Y (mm)", usage, positive_coord=True)
        o = ln.word("door_orient", _ORIENT_WORDS, "E207", "HORIZONTAL or VERTICAL", usage)
        if dx is not None and dy is not None and o is not None:
            door = Door(dx * MM, dy * MM, Orientation(o))
    ln.end(_EDGE_USAGE)
    a, b = ends
    if a is None or b is None:
        return None
    return Edge(a, b, cost, door, ln.lineno)


def _parse_corner(ln: _Line) -> Corner | None:
    ln.mark("keyword", ln.toks[0])
    ln.i = 1
    x = ln.number("x", "corner X (mm)", _CORNER_USAGE, positive_coord=True)
    y = ln.number("y", "corner Y (mm)", _CORNER_USAGE, positive_coord=True)
    o = ln.number("orientation", "orientation (degrees)", _CORNER_USAGE, angle=True)
    t = ln.word("type", {"CONCAVE", "CONVEX"}, "E208", "CONCAVE or CONVEX", _CORNER_USAGE)
    ln.end(_CORNER_USAGE)
    if x is None or y is None or o is None or t is None:
        return None
    return Corner(x * MM, y * MM, math.radians(o), t == "CONVEX", ln.lineno)


def _lines(text: str) -> Iterator[tuple[int, list[_Tok]]]:
    """The tokens (runs of non-space, as :data:`_TOKEN` finds them) of each line that has
    some, before its comment; ``str.split`` and ``str.find`` locate them faster than the
    regular expression."""
    for lineno, raw in enumerate(text.splitlines(), start=1):
        body = raw.split(";", 1)[0]
        words = body.split()
        if not words:
            continue
        toks, at = [], 0
        for w in words:
            at = body.find(w, at)  # only spaces lie between the previous token and this one
            toks.append(_Tok(w, at + 1, at + len(w) + 1))
            at += len(w)
        yield lineno, toks


def parse_interpoints(text: str, world: World | None = None) -> Waypoints:
    """Parse an ``interpoints.txt`` file and check it (against ``world`` when given).

    Never raises for bad input: every problem is a :class:`~core.diagnostics.Diagnostic`
    in ``Waypoints.diagnostics`` (sorted by line and column), and parsing goes on after an
    error. A line with an error contributes nothing to the model; ``Waypoints.ok`` says
    whether the file may be loaded into the navigator (no errors; warnings are allowed).

    Parameters
    ----------
    text : str
        The file's contents (mm and degrees).
    world : World, optional
        The world of the same map folder, for the checks that need walls.

    Examples
    --------
    >>> wp = parse_interpoints("1 1000 1000 90\\n32 3000 1000\\nEDGE 1 32 1.2")
    >>> wp.points[1].y, round(wp.points[1].final_angle, 4), wp.edges[0].cost
    (1.0, 1.5708, 1.2)
    >>> [(d.line, d.col, d.code) for d in parse_interpoints("1 0 0\\nEDGE 1").diagnostics]
    [(1, 1, 'W310'), (2, 7, 'E203')]
    """
    from core.checks import check_waypoints

    diags: list[Diagnostic] = []
    spans: dict[tuple[int, str], Span] = {}
    declared: list[Point] = []
    edges: list[Edge] = []
    corners: list[Corner] = []
    for lineno, toks in _lines(text):
        ln = _Line(lineno, toks, diags, spans)
        head = toks[0].upper
        if head == "EDGE":
            e = _parse_edge(ln)
            if e is not None and not ln.failed:
                edges.append(e)
        elif head == "CORNER":
            c = _parse_corner(ln)
            if c is not None and not ln.failed:
                corners.append(c)
        elif _INTEGER.match(head) or _NUMBER.match(head):
            p = _parse_point(ln)
            if p is not None and not ln.failed:
                declared.append(p)
        else:
            ln.error(toks[0], "E201", f"unknown command `{toks[0].text}`",
                     "a line is a point (`N X Y ...`), `EDGE A B ...` or `CORNER X Y ...`")
    points: dict[int, Point] = {}
    for p in declared:
        if p.number >= START and p.number not in points:
            points[p.number] = p
    wp = Waypoints(MappingProxyType(points), tuple(edges), tuple(corners), (),
                   MappingProxyType(spans))
    diags.extend(check_waypoints(wp, world, declared=declared))
    diags.sort(key=sort_key)
    return Waypoints(wp.points, wp.edges, wp.corners, tuple(diags), wp.spans)
