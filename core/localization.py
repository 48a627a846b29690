"""Robot localization and position correction (thesis 3.4.3): corners, corridors, walls.

A laser scan taken at the pose estimate is split into lines (:mod:`core.lines`); from the lines
come the features, and one feature matched with the map gives the corrected pose:

- **corner** -- two connected lines at about 90 degrees whose intersection lies near both
  lines' ends; a declared ``CORNER`` (where its walls meet, the direction of its bisector into
  the solid, convex or concave) fixes x, y and heading;
- **corridor** -- two parallel lines on opposite sides of the robot at the declared width; the
  point carrying the ``CORRIDOR`` info is centred between the walls, so the robot's y
  (``HORIZONTAL``) or x (``VERTICAL``) follows from the two wall distances; it fixes that
  coordinate and the heading;
- **wall** -- a long line parallel to the declared wall; ``WALL coord`` is the wall's y
  (``HORIZONTAL``) or x (``VERTICAL``); it fixes that coordinate and the heading.

Association gates every candidate against the feature predicted from the estimate (distance
and angle gates), and a match is refused as *ambiguous* when a rival candidate with comparable
support implies a different pose. The correction itself is gated too: a fix that would move
the estimate farther than ``max_correction`` or turn it more than ``max_rotation`` comes back
with ``rejected=True`` -- the estimate was far off, or the feature is not the one in the map.

Everything is SI: metres, radians, robot frame x forward / y left, world frame of the map.

Examples
--------
A robot believed at (1.0, 1.0, 0) in a room corner whose walls meet at (3, 2); it really
stands at (1.1, 0.9):

>>> import math
>>> import numpy as np
>>> from core.frames import LASER_ANGLES
>>> from core.interpoints import Corner, Localization, LocalizationKind, Point
>>> a = LASER_ANGLES
>>> with np.errstate(divide="ignore"):          # walls x = 3 and y = 2 seen from (1.1, 0.9)
...     r = np.minimum(np.where(np.cos(a) > 0, 1.9 / np.cos(a), np.inf),
...                    np.where(np.sin(a) > 0, 1.1 / np.sin(a), np.inf))
>>> corner = Corner(3.0, 2.0, math.radians(45), convex=False)
>>> point = Point(32, 1.0, 1.0, 0.0, Localization(LocalizationKind.CORNER))
>>> fix = localize(r, Pose(1.0, 1.0, 0.0), point, [corner])
>>> fix.method, round(fix.pose.x, 3), round(fix.pose.y, 3), abs(fix.pose.theta) < 1e-9
('corner', 1.1, 0.9, True)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from core.features import (
    DEFAULT_PARAMS,
    Feature,
    LocalizationParams,
    detect_corners,
    detect_corridors,
    detect_walls,
    mean_angle,
)
from core.frames import LASER_ANGLES
from core.geometry import Pose, point_segment_distance, wrap_angle
from core.interpoints import Corner, LocalizationKind, Orientation, Point
from core.lines import LineSegment, extract_lines, scan_points
from core.world import World

__all__ = ["LocalizationParams", "LocalizationResult", "localize", "localize_any"]

_HALF_PI = 0.5 * math.pi


@dataclass(frozen=True, slots=True)
class LocalizationResult:
    """A position correction computed from one feature.

    Attributes
    ----------
    pose : Pose
        The corrected pose (world frame) at the time of the scan; when ``rejected`` the
        correction that was refused.
    estimate : Pose
        The pose estimate the scan was interpreted at.
    method : str
        ``"corner"``, ``"corridor"`` or ``"wall"``.
    feature : CornerFeature | CorridorFeature | WallFeature
        The detected feature used.
    residual : float
        RMS distance (m) of the feature's scan points, placed with the corrected pose, from
        the map's model of the feature (the declared corner's two walls, the corridor walls,
        the wall): what the correction could not explain.
    fixed : tuple[str, ...]
        The pose components the feature determines, e.g. ``("y", "theta")``; the others are
        the estimate's.
    rejected : bool
        True when the correction exceeds ``max_correction``/``max_rotation``.
    reference : Corner | None
        The declared corner matched (corner fixes).
    reason : str
        Why it was rejected (empty otherwise).
    support : int
        Scan points behind the feature (a corner: its shorter arm's), used to choose among
        candidates.
    """

    pose: Pose
    estimate: Pose
    method: str
    feature: Feature
    residual: float
    fixed: tuple[str, ...]
    rejected: bool = False
    reference: Corner | None = None
    reason: str = ""
    support: int = field(default=0, compare=False)

    @property
    def accepted(self) -> bool:
        return not self.rejected

    @property
    def correction(self) -> tuple[float, float, float]:
        """``(dx, dy, dtheta)`` from the estimate to the corrected pose (m, m, rad)."""
        return (self.pose.x - self.estimate.x, self.pose.y - self.estimate.y,
                wrap_angle(self.pose.theta - self.estimate.theta))


# --------------------------------------------------------------------------- matching
@dataclass(frozen=True, slots=True)
class _Candidate:
    pose: Pose
    feature: Feature
    support: int
    reference: Corner | None = None
    # world model of each line used: (line index, world normal angle, world offset)
    model: tuple[tuple[int, float, float], ...] = ()


def _choose(cands: list[_Candidate], params: LocalizationParams) -> _Candidate | None:
    """The best-supported unambiguous candidate, or None.

    A candidate is ambiguous when a rival for the same map feature or the same detected
    feature, with at least ``ambiguity_ratio`` of its support, implies a different pose.
    """
    def disagree(a: _Candidate, b: _Candidate) -> bool:
        return a.pose.distance_to(b.pose) > params.ambiguity_distance or \
            abs(wrap_angle(a.pose.theta - b.pose.theta)) > params.ambiguity_angle

    clear = [c for c in cands
             if not any(r is not c and (r.reference is c.reference or r.feature is c.feature)
                        and r.support >= params.ambiguity_ratio * c.support and disagree(r, c)
                        for r in cands)]
    return max(clear, key=lambda c: c.support) if clear else None  # first of equals


def _residual(cand: _Candidate, lines: Sequence[LineSegment], pts: np.ndarray) -> float:
    """RMS distance (m) of the candidate's line points, placed with its pose, from its model."""
    sq, n = 0.0, 0
    for k, beta, off in cand.model:
        seg = lines[k]
        q = pts[seg.first:seg.last + 1]
        q = q[~np.isnan(q[:, 0])]
        wx, wy = cand.pose.to_world(q[:, 0], q[:, 1])
        dist = wx * math.cos(beta) + wy * math.sin(beta) - off
        sq += float(np.dot(dist, dist))
        n += dist.size
    return math.sqrt(sq / n) if n else 0.0


def _predict_corners(estimate: Pose, corners: Sequence[Corner], params: LocalizationParams,
                     fov: float) -> list[tuple[Corner, float, float, float]]:
    """Declared corners within range and field of view: (corner, x, y, bisector) robot frame."""
    c, s = math.cos(estimate.theta), math.sin(estimate.theta)
    out = []
    for k in corners:
        dx, dy = k.x - estimate.x, k.y - estimate.y
        rx, ry = c * dx + s * dy, -s * dx + c * dy
        if math.hypot(rx, ry) > params.corner_range or abs(math.atan2(ry, rx)) > fov:
            continue
        out.append((k, rx, ry, wrap_angle(k.orientation - estimate.theta)))
    return out


def _corner_candidates(lines, estimate, corners, params, fov) -> list[_Candidate]:
    found = detect_corners(lines, params)
    if not found:
        return []
    out = []
    for k, px, py, pb in _predict_corners(estimate, corners, params, fov):
        for f in found:
            if f.convex != k.convex or math.hypot(f.x - px, f.y - py) > params.gate_distance or \
                    abs(wrap_angle(f.bisector - pb)) > params.gate_angle:
                continue
            theta = wrap_angle(float(k.orientation) - f.bisector)
            ct, st = math.cos(theta), math.sin(theta)
            pose = Pose(k.x - (ct * f.x - st * f.y), k.y - (st * f.x + ct * f.y), theta)
            model = []
            for li in f.lines:
                beta_meas = lines[li].alpha + theta
                # the declared walls' normals are the bisector +- 45 degrees (into the solid)
                beta = min((k.orientation + math.pi / 4, k.orientation - math.pi / 4),
                           key=lambda b, bm=beta_meas: abs(wrap_angle(b - bm)))
                model.append((li, beta, k.x * math.cos(beta) + k.y * math.sin(beta)))
            support = min(lines[f.lines[0]].n, lines[f.lines[1]].n)
            out.append(_Candidate(pose, f, support, k, tuple(model)))
    return out


def _axis(orientation: Orientation) -> float:
    """World normal angle (rad) of a wall running along ``orientation``, pointing to +y / +x."""
    return _HALF_PI if orientation is Orientation.HORIZONTAL else 0.0


def _fix_coordinate(estimate: Pose, orientation: Orientation, value: float,
                    theta: float) -> Pose:
    if orientation is Orientation.HORIZONTAL:
        return Pose(estimate.x, value, theta)
    return Pose(value, estimate.y, theta)


def _coord_of(pose: Pose, orientation: Orientation) -> float:
    return pose.y if orientation is Orientation.HORIZONTAL else pose.x


def _corridor_candidates(lines, estimate, orientation, centre, width, params) -> list[_Candidate]:
    beta = _axis(orientation)                     # normal of the wall at centre + width/2
    pred_pos = wrap_angle(beta - estimate.theta)  # its normal in the robot frame
    out = []
    for f in detect_corridors(lines, width, params):
        i, j = f.lines
        a, b = lines[i], lines[j]
        if abs(wrap_angle(a.alpha - pred_pos)) > params.gate_angle:
            a, b = b, a
            if abs(wrap_angle(a.alpha - pred_pos)) > params.gate_angle:
                continue
        ia, ib = (i, j) if a is lines[i] else (j, i)
        theta = mean_angle(wrap_angle(beta - a.alpha), a.n,
                            wrap_angle(beta + math.pi - b.alpha), b.n)
        value = centre + 0.5 * (b.d - a.d)
        if abs(value - _coord_of(estimate, orientation)) > params.gate_distance:
            continue
        pose = _fix_coordinate(estimate, orientation, value, theta)
        model = ((ia, beta, centre + 0.5 * width), (ib, beta + math.pi, -(centre - 0.5 * width)))
        out.append(_Candidate(pose, f, a.n + b.n, None, model))
    return out


def _wall_candidates(lines, estimate, orientation, coord, params) -> list[_Candidate]:
    axis = _axis(orientation)
    here = _coord_of(estimate, orientation)
    beta = axis if coord >= here else axis + math.pi   # the wall's normal seen from the robot
    pred = wrap_angle(beta - estimate.theta)
    sign = 1.0 if coord >= here else -1.0
    out = []
    for f in detect_walls(lines, params):
        seg = lines[f.line]
        if abs(wrap_angle(seg.alpha - pred)) > params.gate_angle:
            continue
        value = coord - sign * seg.d
        if abs(value - here) > params.gate_distance:
            continue
        pose = _fix_coordinate(estimate, orientation, value, wrap_angle(beta - seg.alpha))
        model = ((f.line, beta, sign * coord),)
        out.append(_Candidate(pose, f, seg.n, None, model))
    return out


def _result(cand: _Candidate, method: str, fixed: tuple[str, ...], estimate: Pose,
            lines, pts, params: LocalizationParams) -> LocalizationResult:
    moved = estimate.distance_to(cand.pose)
    turned = abs(wrap_angle(cand.pose.theta - estimate.theta))
    reason = ""
    if moved > params.max_correction:
        reason = f"correction {moved:.2f} m exceeds {params.max_correction:.2f} m"
    elif turned > params.max_rotation:
        reason = (f"correction {math.degrees(turned):.1f} deg exceeds "
                  f"{math.degrees(params.max_rotation):.1f} deg")
    return LocalizationResult(cand.pose, estimate, method, cand.feature,
                              _residual(cand, lines, pts), fixed, bool(reason), cand.reference,
                              reason, cand.support)


def _fixed(orientation: Orientation) -> tuple[str, ...]:
    return ("y", "theta") if orientation is Orientation.HORIZONTAL else ("x", "theta")


def _check_scan(ranges: np.ndarray, angles: np.ndarray) -> np.ndarray:
    r = np.asarray(ranges, dtype=float)
    if r.shape != np.shape(angles):
        raise ValueError(f"scan has {r.size} ranges, expected {np.size(angles)} "
                         "(one per beam angle)")
    return r


def localize(ranges: np.ndarray, estimate: Pose, point: Point, corners: Sequence[Corner],
             params: LocalizationParams = DEFAULT_PARAMS,
             angles: np.ndarray = LASER_ANGLES) -> LocalizationResult | None:
    """Localize at a point with localization info: find its feature and correct the pose.

    Parameters
    ----------
    ranges : ndarray, shape (361,)
        Laser ranges (m) along ``angles``; ``inf`` = no return. Taken at ``estimate``.
    estimate : Pose
        The pose estimate (world frame, m and rad) at the time of the scan.
    point : Point
        The waypoint; its ``localization`` says what to look for (CORNER, CORRIDOR, WALL).
    corners : sequence of Corner
        The declared corners (``Waypoints.corners``); any of them within ``corner_range`` and
        the laser's field of view is used at a CORNER point.
    params : LocalizationParams
        Tolerances and gates.
    angles : ndarray
        Beam angles (rad) relative to the heading.

    Returns
    -------
    LocalizationResult | None
        The corrected pose (``rejected=True`` when the correction exceeds the gate), or None
        when no feature matched unambiguously -- or the point carries no localization info.

    Raises
    ------
    ValueError
        When the scan does not have one range per beam angle, or a CORRIDOR/WALL info lacks
        its width/coord or orientation.

    Examples
    --------
    In a corridor 2.4 m wide along x, centred on y = 9.6: the robot is at y = 9.5 and turned
    by 0.05 rad, the estimate says y = 9.6 and heading 0.

    >>> from core.interpoints import Localization, LocalizationKind, Orientation, Point
    >>> a = LASER_ANGLES + 0.05
    >>> with np.errstate(divide="ignore"):
    ...     r = np.where(np.sin(a) > 0, 1.3 / np.sin(a), -1.1 / np.sin(a))
    >>> r[np.abs(np.sin(a)) < 0.3] = np.inf
    >>> info = Localization(LocalizationKind.CORRIDOR, Orientation.HORIZONTAL, width=2.4)
    >>> fix = localize(r, Pose(5.0, 9.6, 0.0), Point(35, 5.0, 9.6, 0.0, info), [])
    >>> fix.method, fix.fixed, [round(v, 3) for v in fix.pose.as_tuple()]
    ('corridor', ('y', 'theta'), [5.0, 9.5, 0.05])
    """
    r = _check_scan(ranges, angles)
    info = point.localization
    if info is None:
        return None
    if info.kind is not LocalizationKind.CORNER:
        value = info.width if info.kind is LocalizationKind.CORRIDOR else info.coord
        if info.orientation is None or value is None:
            what = "width" if info.kind is LocalizationKind.CORRIDOR else "coord"
            raise ValueError(f"point {point.number}: {info.kind.value} needs its {what} and "
                             "HORIZONTAL or VERTICAL")
    lines = extract_lines(r, params.lines, angles)
    if not lines:
        return None
    pts = scan_points(r, angles, params.lines.max_range)
    fov = float(np.max(np.abs(angles)))
    if info.kind is LocalizationKind.CORNER:
        cand = _choose(_corner_candidates(lines, estimate, corners, params, fov), params)
        return None if cand is None else _result(cand, "corner", ("x", "y", "theta"), estimate,
                                                 lines, pts, params)
    orientation = info.orientation
    if info.kind is LocalizationKind.CORRIDOR:
        centre = point.y if orientation is Orientation.HORIZONTAL else point.x
        cands = _corridor_candidates(lines, estimate, orientation, centre, float(info.width),
                                     params)
        method = "corridor"
    else:
        cands = _wall_candidates(lines, estimate, orientation, float(info.coord), params)
        method = "wall"
    cand = _choose(cands, params)
    return None if cand is None else _result(cand, method, _fixed(orientation), estimate,
                                             lines, pts, params)


# --------------------------------------------------------------------------- anywhere
def _hit_segments(estimate: Pose, angles: np.ndarray, segs: np.ndarray,
                  max_range: float) -> np.ndarray:
    """Index of the segment each beam cast from ``estimate`` hits first (-1: none)."""
    th = estimate.theta + angles
    dx, dy = np.cos(th), np.sin(th)
    px, py = segs[:, 0] - estimate.x, segs[:, 1] - estimate.y
    ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    den = dx[:, None] * ey[None, :] - dy[:, None] * ex[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (px[None, :] * ey[None, :] - py[None, :] * ex[None, :]) / den
        u = (px[None, :] * dy[:, None] - py[None, :] * dx[:, None]) / den
    ok = (np.abs(den) > 1e-12) & (t > 0.0) & (t <= max_range) & (u >= 0.0) & (u <= 1.0)
    t = np.where(ok, t, np.inf)
    idx = np.argmin(t, axis=1)
    return np.where(np.isfinite(t[np.arange(t.shape[0]), idx]), idx, -1)


@dataclass(frozen=True, slots=True)
class _MapWall:
    orientation: Orientation
    coord: float       # the wall's y (HORIZONTAL) or x (VERTICAL), m
    side: float        # +1: the wall lies at larger y / x than the estimate
    beams: int         # beams predicted to hit it
    extent: float      # length of the predicted visible part (m)


def _map_walls(estimate: Pose, world: World, angles: np.ndarray,
               params: LocalizationParams) -> list[_MapWall]:
    """Axis-parallel world walls the laser should see from ``estimate``, most-seen first."""
    segs = world.segments[world.laser_visible]
    c, s = math.cos(estimate.theta), math.sin(estimate.theta)
    ahead = np.maximum((segs[:, 0] - estimate.x) * c + (segs[:, 1] - estimate.y) * s,
                       (segs[:, 2] - estimate.x) * c + (segs[:, 3] - estimate.y) * s)
    near = point_segment_distance(estimate.x, estimate.y, segs) < params.lines.max_range
    segs = segs[near & (ahead > -1e-6)]    # no beam reaches segments behind the laser
    if not len(segs):
        return []
    hit = _hit_segments(estimate, angles, segs, params.lines.max_range)
    hx = np.cos(estimate.theta + angles)
    hy = np.sin(estimate.theta + angles)
    beams = np.flatnonzero(hit >= 0)
    x1, y1, x2, y2 = segs[hit[beams]].T
    horizontal = np.abs(y1 - y2) < 1e-9
    vertical = ~horizontal & (np.abs(x1 - x2) < 1e-9)
    with np.errstate(divide="ignore", invalid="ignore"):  # where along the wall a beam hits
        pos_h = estimate.x + (y1 - estimate.y) / hy[beams] * hx[beams]
        pos_v = estimate.y + (x1 - estimate.x) / hx[beams] * hy[beams]
    groups: dict[tuple[Orientation, float], list[np.ndarray]] = {}
    for orientation, mask, coord, pos in ((Orientation.HORIZONTAL, horizontal, y1, pos_h),
                                          (Orientation.VERTICAL, vertical, x1, pos_v)):
        values, inverse = np.unique(coord[mask], return_inverse=True)
        for k, v in enumerate(values.tolist()):
            groups.setdefault((orientation, round(v, 4)), []).append(pos[mask][inverse == k])
    out = []
    for (orientation, coord), parts in groups.items():
        hits = np.concatenate(parts)
        extent = float(hits.max() - hits.min())
        if hits.size < params.lines.min_points or extent < params.corridor_min_length:
            continue
        here = _coord_of(estimate, orientation)
        out.append(_MapWall(orientation, coord, 1.0 if coord >= here else -1.0, int(hits.size),
                            extent))
    out.sort(key=lambda w: (-w.beams, w.orientation, w.coord))
    return out


def localize_any(ranges: np.ndarray, estimate: Pose, corners: Sequence[Corner],
                 world: World | None = None, params: LocalizationParams = DEFAULT_PARAMS,
                 angles: np.ndarray = LASER_ANGLES,
                 accept: Callable[[LocalizationResult], bool] | None = None
                 ) -> LocalizationResult | None:
    """Localize wherever the robot is: any corner in view, else a corridor or wall of the map.

    For the rule "localize again when detours make the distance since the last fix much longer
    than planned". Tries, in order: every declared corner within ``corner_range`` and the
    laser's field of view; then, when ``world`` is given, corridors (two parallel map walls on
    opposite sides, centred between them) and single walls that a ray cast from the estimate
    predicts in view (axis-parallel, laser-visible segments), most-seen first.

    Returns the first accepted fix; when none is accepted the first rejected one (the estimate
    is far off); None when nothing matched. ``accept``, when given, must also accept a fix
    (the estimate's uncertainty gate): a fix it refuses counts as rejected and the next
    feature in view is tried.

    Examples
    --------
    >>> from core.world import parse_world
    >>> w = parse_world("width 10000\\nheight 4000\\n0 1000 10000 1000\\n0 3400 10000 3400")
    >>> a = LASER_ANGLES
    >>> with np.errstate(divide="ignore"):     # really at y = 2.15, estimate 2.2
    ...     r = np.where(np.sin(a) > 0, 1.25 / np.sin(a), -1.15 / np.sin(a))
    >>> r[np.abs(np.sin(a)) < 0.3] = np.inf
    >>> fix = localize_any(r, Pose(5.0, 2.2, 0.0), [], w)
    >>> fix.method, round(fix.pose.y, 3)
    ('corridor', 2.15)
    """
    r = _check_scan(ranges, angles)
    lines = extract_lines(r, params.lines, angles)
    if not lines:
        return None
    pts = scan_points(r, angles, params.lines.max_range)
    fov = float(np.max(np.abs(angles)))
    results: list[LocalizationResult] = []
    cand = _choose(_corner_candidates(lines, estimate, corners, params, fov), params)
    if cand is not None:
        results.append(_result(cand, "corner", ("x", "y", "theta"), estimate, lines, pts, params))
        if results[-1].accepted and (accept is None or accept(results[-1])):
            return results[-1]
    if world is not None:
        walls = _map_walls(estimate, world, angles, params)
        tried: list[tuple[str, Orientation, float, float]] = []
        for i, w1 in enumerate(walls):
            for w2 in walls[i + 1:]:
                if w2.orientation is w1.orientation and w2.side != w1.side:
                    width = abs(w1.coord - w2.coord)
                    tried.append(("corridor", w1.orientation, 0.5 * (w1.coord + w2.coord), width))
        tried.sort(key=lambda t: t[3])     # the narrowest corridor: the walls nearest the robot
        tried += [("wall", w.orientation, w.coord, 0.0) for w in walls
                  if w.extent >= params.wall_min_length]
        for method, orientation, value, width in tried:
            if method == "corridor":
                cands = _corridor_candidates(lines, estimate, orientation, value, width, params)
            else:
                cands = _wall_candidates(lines, estimate, orientation, value, params)
            cand = _choose(cands, params)
            if cand is None:
                continue
            res = _result(cand, method, _fixed(orientation), estimate, lines, pts, params)
            if res.accepted and (accept is None or accept(res)):
                return res
            results.append(res)
    return results[0] if results else None

