"""Small geometry helpers: poses, angle wrapping, frame transforms, point-to-segment distance."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(a: float) -> float:
    """Wrap an angle in radians to ``[-pi, pi)``.

    >>> round(wrap_angle(3 * math.pi / 2), 6)
    -1.570796
    """
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, slots=True)
class Pose:
    """A planar pose: position in metres, heading ``theta`` in radians (0 = +x, CCW positive)."""

    x: float
    y: float
    theta: float

    def distance_to(self, other: Pose) -> float:
        return math.hypot(other.x - self.x, other.y - self.y)

    def compose(self, dx: float, dy: float, dtheta: float) -> Pose:
        """The pose reached by moving ``(dx, dy)`` in this pose's frame and turning ``dtheta``."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose(self.x + c * dx - s * dy, self.y + s * dx + c * dy,
                    wrap_angle(self.theta + dtheta))

    def to_world(self, px: float, py: float) -> tuple[float, float]:
        """A point given in this pose's frame, in world coordinates (arrays work too)."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return self.x + c * px - s * py, self.y + s * px + c * py

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)


def closest_on_segments(px, py, segs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distances from points to segments, and the closest points on the segments.

    Parameters
    ----------
    px, py : array_like, shape (P,)
        The points (m).
    segs : np.ndarray
        ``(N, 4)`` of ``x1 y1 x2 y2`` (m); a zero-length segment is its end point.

    Returns
    -------
    dist, qx, qy : np.ndarray
        Each ``(P, N)``: the distance from point ``i`` to segment ``j`` and the point of the
        segment closest to it.
    """
    segs = np.asarray(segs, dtype=float).reshape(-1, 4)
    px = np.asarray(px, dtype=float).reshape(-1)[:, None]
    py = np.asarray(py, dtype=float).reshape(-1)[:, None]
    ax, ay = segs[None, :, 0], segs[None, :, 1]
    vx, vy = segs[None, :, 2] - ax, segs[None, :, 3] - ay
    ll = vx * vx + vy * vy
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ll > 0, ((px - ax) * vx + (py - ay) * vy) / ll, 0.0)
    t = np.clip(t, 0.0, 1.0)
    qx, qy = ax + t * vx, ay + t * vy
    return np.hypot(px - qx, py - qy), qx, qy


def point_segment_distance(px: float, py: float, segs: np.ndarray) -> np.ndarray:
    """Distance from point ``(px, py)`` to each segment of an ``(N, 4)`` array."""
    return closest_on_segments(px, py, segs)[0][0]


def compose(a: Pose, b: Pose) -> Pose:
    """The pose ``b`` (given in ``a``'s frame) in ``a``'s parent frame: ``a ⊕ b``."""
    return a.compose(b.x, b.y, b.theta)


def inverse(a: Pose) -> Pose:
    """The inverse transform ``⊖a``, so that ``compose(inverse(a), a)`` is the identity."""
    c, s = math.cos(a.theta), math.sin(a.theta)
    return Pose(-c * a.x - s * a.y, s * a.x - c * a.y, wrap_angle(-a.theta))


IDENTITY = Pose(0.0, 0.0, 0.0)
