"""The waypoint language (``interpoints.txt``): points, edges with doors, corners.

Syntax (thesis 4.1.5.3, DESIGN 4.2)::

    ; comment
    N X Y [FINAL_ANGLE] [CORNER | CORRIDOR WIDTH HORIZONTAL|VERTICAL | WALL COORD HORIZONTAL|VERTICAL]
    EDGE A B [COST] [DOOR X Y HORIZONTAL|VERTICAL]
    CORNER X Y ORIENTATION CONCAVE|CONVEX

Millimetres and degrees in the file, metres and radians in the model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import Mapping

from core.diagnostics import Diagnostic

START = 1
FIRST_STATION = 2
LAST_STATION = 31
FIRST_INTERMEDIATE = 32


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


@dataclass(frozen=True)
class Waypoints:
    """The parsed contents of an ``interpoints.txt`` file, with its diagnostics."""

    points: Mapping[int, Point] = field(default_factory=lambda: MappingProxyType({}))
    edges: tuple[Edge, ...] = ()
    corners: tuple[Corner, ...] = ()
    diagnostics: tuple[Diagnostic, ...] = ()

    @property
    def ok(self) -> bool:
        """True when there is no error: the file may be loaded into the navigator."""
        return not any(d.is_error for d in self.diagnostics)

    @property
    def stations(self) -> list[int]:
        return sorted(n for n, p in self.points.items() if p.is_station)
