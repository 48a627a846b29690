"""A scan matched to the map's walls: the pose that every wall in view agrees on.

A corner fixes the whole pose from two short lines: seen far away with short arms (a chair
hides the near corner, only a table corner 4 m off is left) its heading is good to a degree
or so, and 4 m of lever arm turn that into several centimetres of position -- not good
enough to verify a station at 3 cm. The walls around the robot say more together: every
laser return that lies on a laser-visible map segment is one equation of the pose
(point-to-line), and hundreds of them fix x, y and heading to millimetres wherever walls of
two directions are in view.

:func:`match_scan` is that least-squares match (Gauss-Newton on point-to-segment distances,
a few iterations from the estimate). Returns farther than ``gate`` from every map segment
are not the map (a chair, a person, a box) and are left out. The match states its own
accuracy from the fit (the covariance ``s**2 (J^T J)^-1``, ``s`` the residual RMS): a match
that does not determine all three components well (a corridor: nothing across fixes the
position along it) is not returned.

Units: metres, radians.

Examples
--------
A room corner: walls x = 3 and y = 2 seen from (1.1, 0.9); the estimate says (1.0, 1.0).

>>> import math
>>> import numpy as np
>>> from core.frames import LASER_ANGLES
>>> from core.world import parse_world
>>> world = parse_world("width 4000\\nheight 3000\\n0 2000 3000 2000\\n3000 0 3000 2000")
>>> a = LASER_ANGLES
>>> with np.errstate(divide="ignore"):
...     r = np.minimum(np.where(np.cos(a) > 0, 1.9 / np.cos(a), np.inf),
...                    np.where(np.sin(a) > 0, 1.1 / np.sin(a), np.inf))
>>> m = match_scan(r, Pose(1.0, 1.0, 0.0), world)
>>> round(m.pose.x, 3), round(m.pose.y, 3), abs(round(m.pose.theta, 4)), m.points
(1.1, 0.9, 0.0, 232)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.frames import LASER_ANGLES, LASER_MAX_RANGE
from core.geometry import Pose, point_segment_distance
from core.lines import scan_points
from core.world import World

__all__ = ["MapMatch", "match_scan"]

GATE_M = 0.08
"""Returns farther (m) than this from every map segment are not the map ..."""
FIRST_GATE_M = 0.15
"""... except in the first iterations, which start from the estimate (m)."""
SEGMENT_RANGE_M = 8.0
"""Map segments farther (m) than this from the estimate are not looked at."""
MIN_POINTS = 60
"""At least this many returns must lie on the map."""
MAX_SIGMA_M = 0.006
"""The match must determine x and y to this (m, one standard deviation) ..."""
MAX_SIGMA_RAD = math.radians(0.3)
"""... and the heading to this (rad)."""
MAX_RMS_M = 0.02
"""A fit whose returns lie farther than this (m, RMS) from their walls is not a fit."""
ITERATIONS = 8


@dataclass(frozen=True, slots=True)
class MapMatch:
    """A pose from the scan matched to the map.

    Attributes
    ----------
    pose : Pose
        The pose (m, rad) at which the scan's returns lie best on the map's walls.
    sigma : tuple[float, float, float]
        Its standard deviations in x, y (m) and heading (rad), from the fit.
    points : int
        Returns that lie on the map (within the gate) at ``pose``.
    rms : float
        Their RMS distance (m) from their walls.
    """

    pose: Pose
    sigma: tuple[float, float, float]
    points: int
    rms: float


def _segments_near(world: World, estimate: Pose) -> np.ndarray:
    """The laser-visible segments (K, 4) with a point within ``SEGMENT_RANGE_M``."""
    s = world.segments[world.laser_visible]
    L2 = (s[:, 2] - s[:, 0]) ** 2 + (s[:, 3] - s[:, 1]) ** 2
    d = point_segment_distance(estimate.x, estimate.y, s)
    return s[(d <= SEGMENT_RANGE_M) & (L2 > 1e-12)]


def _associate(wx: np.ndarray, wy: np.ndarray, segs: np.ndarray, gate: float):
    """Each world point's nearest segment, with the point inside its extent: (inlier mask,
    unit normals (P, 2), offsets (P,)) of the line through that segment."""
    ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    L = np.hypot(ex, ey)
    ux, uy = ex / L, ey / L
    px = wx[:, None] - segs[None, :, 0]
    py = wy[:, None] - segs[None, :, 1]
    along = px * ux[None, :] + py * uy[None, :]
    across = px * uy[None, :] - py * ux[None, :]
    # beyond an end the point is not on that wall's line (a corner's other wall is)
    inside = (along >= -0.02) & (along <= L[None, :] + 0.02)
    dist = np.where(inside, np.abs(across), np.inf)
    k = np.argmin(dist, axis=1)
    best = dist[np.arange(dist.shape[0]), k]
    ok = best <= gate
    nx, ny = uy[k], -ux[k]
    off = segs[k, 0] * nx + segs[k, 1] * ny
    return ok, nx, ny, off


def match_scan(ranges: np.ndarray, estimate: Pose, world: World,
               angles: np.ndarray = LASER_ANGLES, gate: float = GATE_M) -> MapMatch | None:
    """The pose at which the scan ``ranges`` (taken at about ``estimate``) lies best on the
    map's laser-visible walls, or None when too few returns lie on them, the fit is poor, or
    it does not determine x, y and heading each well (``MAX_SIGMA_M``, ``MAX_SIGMA_RAD``).

    Only for a pose already known to a few centimetres (a station's verification): the
    returns are associated with the nearest wall within ``gate`` (m) of where the estimate
    puts them (``FIRST_GATE_M`` in the first two iterations).
    """
    pts = scan_points(np.asarray(ranges, dtype=float), angles, LASER_MAX_RANGE)
    pts = pts[~np.isnan(pts[:, 0])]
    segs = _segments_near(world, estimate)
    if pts.shape[0] < MIN_POINTS or segs.shape[0] == 0:
        return None
    x, y, th = estimate.x, estimate.y, estimate.theta
    qx, qy = pts[:, 0], pts[:, 1]
    for k in range(ITERATIONS):
        c, s = math.cos(th), math.sin(th)
        rx, ry = c * qx - s * qy, s * qx + c * qy        # rotated, before the translation
        ok, nx, ny, off = _associate(rx + x, ry + y, segs, max(gate, FIRST_GATE_M) if k < 2
                                     else gate)
        if int(ok.sum()) < MIN_POINTS:
            return None
        nx, ny, off, rx, ry = nx[ok], ny[ok], off[ok], rx[ok], ry[ok]
        res = (rx + x) * nx + (ry + y) * ny - off
        J = np.column_stack((nx, ny, -ry * nx + rx * ny))
        H = J.T @ J
        try:
            step = np.linalg.solve(H, -(J.T @ res))
        except np.linalg.LinAlgError:
            return None
        x, y, th = x + float(step[0]), y + float(step[1]), th + float(step[2])
        if k >= 2 and abs(step[0]) < 1e-5 and abs(step[1]) < 1e-5 and abs(step[2]) < 1e-6:
            break
    c, s = math.cos(th), math.sin(th)
    rx, ry = c * qx - s * qy, s * qx + c * qy
    ok, nx, ny, off = _associate(rx + x, ry + y, segs, gate)
    n = int(ok.sum())
    if n < MIN_POINTS:
        return None
    nx, ny, off, rx, ry = nx[ok], ny[ok], off[ok], rx[ok], ry[ok]
    res = (rx + x) * nx + (ry + y) * ny - off
    rms = float(np.sqrt(np.mean(res * res)))
    J = np.column_stack((nx, ny, -ry * nx + rx * ny))
    H = J.T @ J
    if rms > MAX_RMS_M or np.linalg.cond(H) > 1e12:
        return None
    cov = np.linalg.inv(H) * max(rms, 0.005) ** 2
    sigma = tuple(float(math.sqrt(max(v, 0.0))) for v in np.diag(cov))
    if sigma[0] > MAX_SIGMA_M or sigma[1] > MAX_SIGMA_M or sigma[2] > MAX_SIGMA_RAD:
        return None
    return MapMatch(Pose(x, y, math.atan2(math.sin(th), math.cos(th))), sigma, n, rms)
