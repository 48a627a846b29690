"""A reference laser for the tests: exact ray casting against segments, optional noise."""

from __future__ import annotations

import math

import numpy as np

from core.frames import LASER_ANGLES

ANGLE_SIGMA = math.radians(0.04)


def cast_scan(x: float, y: float, theta: float, segments, rng: np.random.Generator | None = None,
              range_sigma: float = 0.005, angle_sigma: float = ANGLE_SIGMA,
              max_range: float = 8.0) -> np.ndarray:
    """Ranges (m, ``inf`` = no return) along LASER_ANGLES from ``(x, y, theta)`` against
    ``(N, 4)`` segments; with ``rng``, the simulator's noise (5 mm, 0.04 deg)."""
    a = theta + LASER_ANGLES
    if rng is not None:
        a = a + rng.normal(0.0, angle_sigma, a.shape)
    dx, dy = np.cos(a)[:, None], np.sin(a)[:, None]
    s = np.asarray(segments, dtype=float).reshape(-1, 4)
    ex, ey = s[:, 2] - s[:, 0], s[:, 3] - s[:, 1]
    wx, wy = s[:, 0] - x, s[:, 1] - y
    den = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / den
        u = (wx * dy - wy * dx) / den
    t = np.where((np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1), t, np.inf).min(axis=1)
    if rng is not None:
        t = t + rng.normal(0.0, range_sigma, t.shape)
    t[t > max_range] = np.inf
    return t


def box(x1, y1, x2, y2):
    """The four segments of an axis-aligned box."""
    return [[x1, y1, x2, y1], [x2, y1, x2, y2], [x2, y2, x1, y2], [x1, y2, x1, y1]]
