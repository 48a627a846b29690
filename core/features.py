"""What a laser scan shows of the map's localization features: corners, corridors, walls.

The scan's lines (:mod:`core.lines`) are grouped into features, in the robot frame:

- **corner** -- two connected lines at about 90 degrees whose intersection lies near both
  lines' ends (:func:`detect_corners`);
- **corridor** -- two parallel lines on opposite sides of the robot at a given width
  (:func:`detect_corridors`);
- **wall** -- a long line (:func:`detect_walls`).

:mod:`core.localization` matches them with the map and computes the corrected pose. The
tolerances of both live in :class:`LocalizationParams`. Units: metres, radians.

Examples
--------
>>> from core.lines import extract_lines
>>> a = LASER_ANGLES
>>> with np.errstate(divide="ignore"):     # a wall 1 m to the left
...     r = np.where(a > 0.3, 1.0 / np.sin(a), np.inf)
>>> [type(f).__name__ for f in detect_walls(extract_lines(r))]
['WallFeature']
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from core.frames import LASER_ANGLES  # noqa: F401 - the examples use it
from core.geometry import wrap_angle
from core.lines import DEFAULT_LINE_PARAMS, LineParams, LineSegment

_HALF_PI = 0.5 * math.pi


@dataclass(frozen=True, slots=True)
class LocalizationParams:
    """Tolerances and gates of feature detection, association and correction (SI units).

    Attributes
    ----------
    lines : LineParams
        Line extraction parameters.
    corner_angle_tol : float
        Largest deviation (rad) of a corner's two lines from 90 degrees.
    corner_end_tol : float
        Largest distance (m) of the lines' intersection from each line's end next to it.
    corner_min_length : float
        Shortest arm (m) of a corner.
    corner_range : float
        Declared corners farther (m) from the estimate are not looked for.
    sigma_floor : float
        Smallest line ``sigma`` (m) used to weigh the two arms of a corner.
    parallel_tol : float
        Largest deviation (rad) from parallel of a corridor's two walls.
    width_tol : float
        Largest difference (m) of a corridor's measured width from the declared one.
    corridor_min_length : float
        Shortest line (m) taken as a corridor wall.
    wall_min_length : float
        Shortest line (m) taken as a wall.
    gate_distance, gate_angle : float
        Association gates (m, rad): a detected feature must lie this close to the predicted one.
    ambiguity_ratio : float
        A rival candidate with at least this fraction of the best one's support (points) ...
    ambiguity_distance, ambiguity_angle : float
        ... that implies a pose differing by more than this (m, rad) makes the match ambiguous.
    max_correction, max_rotation : float
        A correction beyond these (m, rad) is returned with ``rejected=True``.
    """

    lines: LineParams = DEFAULT_LINE_PARAMS
    corner_angle_tol: float = math.radians(15.0)
    corner_end_tol: float = 0.15
    corner_min_length: float = 0.2
    corner_range: float = 5.0
    sigma_floor: float = 0.002
    parallel_tol: float = math.radians(5.0)
    width_tol: float = 0.15
    corridor_min_length: float = 0.5
    wall_min_length: float = 1.0
    gate_distance: float = 0.5
    gate_angle: float = math.radians(15.0)
    ambiguity_ratio: float = 0.2
    ambiguity_distance: float = 0.1
    ambiguity_angle: float = math.radians(3.0)
    max_correction: float = 0.6
    max_rotation: float = math.radians(20.0)


DEFAULT_PARAMS = LocalizationParams()


# --------------------------------------------------------------------------- features
@dataclass(frozen=True, slots=True)
class CornerFeature:
    """A corner seen in the scan, robot frame.

    Attributes
    ----------
    x, y : float
        Where the two lines meet (m).
    bisector : float
        Direction (rad) of the corner's bisector pointing into the solid.
    convex : bool
        True when the corner points towards the robot (a box's corner), False for a room's.
    angle : float
        Angle between the two lines (rad), about pi/2.
    lines : tuple[int, int]
        Indices of the two lines in the extraction, in scan order.
    """

    x: float
    y: float
    bisector: float
    convex: bool
    angle: float
    lines: tuple[int, int]


@dataclass(frozen=True, slots=True)
class CorridorFeature:
    """Two parallel lines on opposite sides of the robot, robot frame.

    ``alpha`` (rad) is the normal direction of the first line (pointing at it from the robot);
    the second line's normal is about ``alpha + pi``. ``d`` holds both distances (m),
    ``width`` (m) their sum.
    """

    lines: tuple[int, int]
    alpha: float
    d: tuple[float, float]
    width: float


@dataclass(frozen=True, slots=True)
class WallFeature:
    """A long line: normal direction ``alpha`` (rad), distance ``d`` (m), ``length`` (m)."""

    line: int
    alpha: float
    d: float
    length: float


Feature = CornerFeature | CorridorFeature | WallFeature


def mean_angle(a: float, wa: float, b: float, wb: float) -> float:
    """The weighted mean of the angles ``a`` and ``b`` (rad) with weights ``wa`` and ``wb``.

    >>> round(math.degrees(mean_angle(math.radians(350), 1.0, math.radians(20), 2.0)))
    10
    """
    return wrap_angle(a + wrap_angle(b - a) * wb / (wa + wb))



# --------------------------------------------------------------------------- detection
def _lines_arrays(lines: Sequence[LineSegment]) -> tuple[np.ndarray, ...]:
    alpha = np.array([s.alpha for s in lines], dtype=float)
    d = np.array([s.d for s in lines], dtype=float)
    length = np.array([s.length for s in lines], dtype=float)
    return alpha, d, length


def detect_corners(lines: Sequence[LineSegment],
                   params: LocalizationParams = DEFAULT_PARAMS) -> tuple[CornerFeature, ...]:
    """Corners: pairs of connected lines at about 90 degrees meeting near their ends.

    Parameters
    ----------
    lines : sequence of LineSegment
        Lines of one scan (:func:`core.lines.extract_lines`), with their connections.
    params : LocalizationParams
        ``corner_angle_tol`` (rad), ``corner_end_tol`` (m), ``corner_min_length`` (m).

    Returns
    -------
    tuple[CornerFeature, ...]
        In scan order. The bisector lies between both lines' normals (each pointing away from
        the robot, into the solid): each arm's normal turned 45 degrees towards the other's,
        averaged with weights for how well each arm fixes its direction (``n length^2 /
        sigma^2``). The corner is convex when the arms run from the corner along the other
        arm's normal, i.e. away from the robot.

    Examples
    --------
    >>> from core.lines import extract_lines
    >>> a = LASER_ANGLES
    >>> with np.errstate(divide="ignore"):
    ...     r = np.minimum(np.where(np.cos(a) > 0, 2.0 / np.cos(a), np.inf),
    ...                    np.where(np.sin(a) > 0, 1.0 / np.sin(a), np.inf))
    >>> (c,) = detect_corners(extract_lines(r))
    >>> round(c.x, 3), round(c.y, 3), round(math.degrees(c.bisector)), c.convex
    (2.0, 1.0, 45, False)
    """
    out: list[CornerFeature] = []
    for i, a in enumerate(lines):
        if a.next is None:
            continue
        b = lines[a.next]
        if min(a.length, b.length) < params.corner_min_length:
            continue
        between = abs(wrap_angle(a.alpha - b.alpha))
        if abs(between - _HALF_PI) > params.corner_angle_tol:
            continue
        det = math.sin(b.alpha - a.alpha)
        ca, sa, cb, sb = math.cos(a.alpha), math.sin(a.alpha), math.cos(b.alpha), math.sin(b.alpha)
        x = (a.d * sb - b.d * sa) / det
        y = (ca * b.d - cb * a.d) / det
        if math.hypot(x - a.end[0], y - a.end[1]) > params.corner_end_tol or \
                math.hypot(x - b.start[0], y - b.start[1]) > params.corner_end_tol:
            continue
        convex = (a.start[0] - x) * cb + (a.start[1] - y) * sb > 0.0
        # each arm's normal turned by 45 degrees towards the other's is an estimate of the
        # bisector; weight them by the arm's direction information n L^2 / sigma^2
        turn = math.copysign(math.pi / 4, wrap_angle(b.alpha - a.alpha))
        wa, wb = (s.n * s.length ** 2 / max(s.sigma, params.sigma_floor) ** 2 for s in (a, b))
        bis = mean_angle(a.alpha + turn, wa, b.alpha - turn, wb)
        out.append(CornerFeature(x, y, bis, convex, math.pi - between if between > _HALF_PI
                                 else between, (i, a.next)))
    return tuple(out)


def detect_corridors(lines: Sequence[LineSegment], width: float,
                     params: LocalizationParams = DEFAULT_PARAMS) -> tuple[CorridorFeature, ...]:
    """Corridors: pairs of lines parallel within ``parallel_tol`` on opposite sides of the robot
    whose distance is ``width`` (m) within ``width_tol``; lines shorter than
    ``corridor_min_length`` are not walls.

    Examples
    --------
    >>> from core.lines import extract_lines
    >>> a = LASER_ANGLES
    >>> with np.errstate(divide="ignore"):     # walls 1.0 m right and 1.4 m left
    ...     r = np.where(a > 0, 1.4 / np.sin(a), -1.0 / np.sin(a))
    >>> r[np.abs(np.sin(a)) < 0.3] = np.inf
    >>> (c,) = detect_corridors(extract_lines(r), 2.4)
    >>> round(c.width, 3), round(math.degrees(c.alpha))
    (2.4, -90)
    """
    if not lines:
        return ()
    alpha, d, length = _lines_arrays(lines)
    ok = length >= params.corridor_min_length
    anti = np.abs((alpha[:, None] - alpha[None, :]) % (2.0 * math.pi) - math.pi)
    w = d[:, None] + d[None, :]
    good = (anti <= params.parallel_tol) & (np.abs(w - width) <= params.width_tol) \
        & ok[:, None] & ok[None, :]
    good = np.triu(good, k=1)
    return tuple(CorridorFeature((int(i), int(j)), float(alpha[i]), (float(d[i]), float(d[j])),
                                 float(w[i, j])) for i, j in zip(*np.nonzero(good), strict=True))


def detect_walls(lines: Sequence[LineSegment],
                 params: LocalizationParams = DEFAULT_PARAMS) -> tuple[WallFeature, ...]:
    """Walls: lines at least ``wall_min_length`` (m) long.

    Examples
    --------
    >>> from core.lines import extract_lines
    >>> a = LASER_ANGLES
    >>> with np.errstate(divide="ignore"):
    ...     r = np.where(a > 0.3, 1.0 / np.sin(a), np.inf)
    >>> (w,) = detect_walls(extract_lines(r))
    >>> round(w.d, 3), round(math.degrees(w.alpha))
    (1.0, 90)
    """
    return tuple(WallFeature(i, s.alpha, s.d, s.length) for i, s in enumerate(lines)
                 if s.length >= params.wall_min_length)
