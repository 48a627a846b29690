"""Wheel odometry: dead reckoning from the true motion, with systematic and random error.

Per 100 ms step the true motion is reduced to a forward distance ``ds`` (m) and a turn
``dth`` (rad) in the robot frame. The odometry believes

    ds'  = ds  * (1 + scale_error) + noise * |ds| * n1
    dth' = dth * (1 + scale_error) + heading_drift * ds + noise * (|dth| + |ds| / 1 m) * n2

with ``n1, n2`` standard normal draws from the simulator's generator, and integrates
``(ds', dth')`` along the mid-step heading. ``scale_error`` is a wheel radius error common to
both wheels, ``heading_drift`` a difference between the wheels (rad per metre driven, signed
with the direction of travel), ``noise`` a random slip per step as in MobileSim.

Examples
--------
>>> import numpy as np
>>> from core.geometry import Pose
>>> from sim.scenario import OdometryParams
>>> odo = Odometry(Pose(0, 0, 0), OdometryParams(0.01, 0.0, 0.0), np.random.default_rng(0))
>>> odo.update(1.0, 0.0).x
1.01
"""

from __future__ import annotations

import math

import numpy as np

from core.geometry import Pose, wrap_angle
from sim.draws import NormalDraws
from sim.scenario import OdometryParams


def body_motion(p0: Pose, p1: Pose) -> tuple[float, float]:
    """Forward distance (m, along the mid heading) and turn (rad) from pose ``p0`` to ``p1``."""
    return motion_between(p0.x, p0.y, p0.theta, p1.x, p1.y, p1.theta)


def motion_between(x0: float, y0: float, th0: float, x1: float, y1: float,
                   th1: float) -> tuple[float, float]:
    """:func:`body_motion` of the poses ``(x0, y0, th0)`` and ``(x1, y1, th1)`` (m, rad)."""
    dth = wrap_angle(th1 - th0)
    mid = th0 + 0.5 * dth
    ds = (x1 - x0) * math.cos(mid) + (y1 - y0) * math.sin(mid)
    return ds, dth


class Odometry:
    """Integrated odometric pose, starting at ``start`` (the nominal start pose)."""

    def __init__(self, start: Pose, params: OdometryParams, rng: np.random.Generator):
        self.params = params
        self.rng = rng
        self._draws = NormalDraws(rng, block=4096)
        self.x, self.y, self.theta = start.x, start.y, start.theta
        self.last_motion = (0.0, 0.0)

    @property
    def pose(self) -> Pose:
        return Pose(self.x, self.y, wrap_angle(self.theta))

    def update(self, ds: float, dth: float) -> Pose:
        """Integrate one step of true motion (m, rad) and return the new odometric pose."""
        p = self.params
        n1, n2 = self._draws.floats(2)  # rng.standard_normal(2), drawn ahead in blocks
        ds_o = ds * (1.0 + p.scale_error) + p.noise * abs(ds) * n1
        dth_o = (dth * (1.0 + p.scale_error) + p.heading_drift * ds
                 + p.noise * (abs(dth) + abs(ds)) * n2)
        mid = self.theta + 0.5 * dth_o
        self.x += ds_o * math.cos(mid)
        self.y += ds_o * math.sin(mid)
        self.theta = wrap_angle(self.theta + dth_o)
        self.last_motion = (float(ds_o), float(dth_o))
        return self.pose
