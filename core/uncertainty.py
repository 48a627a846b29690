"""How far off the pose estimate can be: per-axis bounds grown by driving, shrunk by fixes.

The estimate (:mod:`core.estimate`) is odometry since the last fix. Odometry errs in a known
way (the odometry error model, :class:`OdometryErrorModel`): a distance off by a scale error,
a heading that drifts per metre driven and a turn off by the same scale error. From the model,
every step driven widens the interval in which the truth lies around the estimate:

- heading: ``u_theta += scale * |dtheta| + drift * |ds|``;
- position: the step's own length error ``scale * |ds|`` along the heading, and the heading
  bound turned into a sideways error ``u_theta * |ds|``, both projected on the map's x and y.

These are worst-case bounds (the model's errors are systematic, so they add up linearly, not
as a random walk). A fix sets the bound of every component it determines (a wall: one
coordinate and the heading; a corner: all three; a door opening: the coordinate along its
wall) to the fix's own accuracy, and leaves the others as they were.

The bound gates the fixes: a fix that moves the estimate, in one of the components it
determines, by more than the bound plus the fix's own tolerance is not a fix of this robot but
a wrong match (a cabinet in front of the declared wall, another corner), and is rejected
(:meth:`Uncertainty.refuses`).

Units: metres and radians.

Examples
--------
Three metres straight along x after a fix that knew the pose to 2 cm and 1 degree:

>>> import math
>>> u = Uncertainty(0.02, 0.02, math.radians(1.0))
>>> model = OdometryErrorModel(scale_error=0.03, drift_per_m=math.radians(1.5))
>>> for _ in range(30):
...     u = u.grown(0.1, 0.0, 0.0, model)
>>> round(u.x, 3), round(u.y, 3), round(math.degrees(u.theta), 1)
(0.11, 0.19, 5.5)
>>> u.refuses(("y", "theta"), (0.0, 0.35, 0.0), Uncertainty(0.05, 0.05, math.radians(2.0)))
'y by 0.35 m where the estimate is good to 0.24 m'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["AXES", "OdometryErrorModel", "Uncertainty"]

AXES = ("x", "y", "theta")
"""The pose components, in the order of :class:`Uncertainty`'s fields."""


@dataclass(frozen=True, slots=True)
class OdometryErrorModel:
    """The largest systematic errors the odometry is expected to make.

    Attributes
    ----------
    scale_error : float
        Fraction by which a distance and a turn may be off (0.05: 5 %).
    drift_per_m : float
        Heading drift (rad) per metre driven.
    """

    scale_error: float = 0.05
    drift_per_m: float = math.radians(2.5)


@dataclass(frozen=True, slots=True)
class Uncertainty:
    """Half-widths of the interval around the estimate in which the true pose lies.

    Attributes
    ----------
    x, y : float
        Map-frame position bounds (m).
    theta : float
        Heading bound (rad).
    """

    x: float
    y: float
    theta: float

    def grown(self, ds: float, dth: float, heading: float,
              model: OdometryErrorModel) -> Uncertainty:
        """The bound after the odometry drove ``ds`` (m, forward) and turned ``dth`` (rad) at
        mid-step ``heading`` (rad)."""
        ads = abs(ds)
        if ads == 0.0 and dth == 0.0:
            return self
        dtheta = model.scale_error * abs(dth) + model.drift_per_m * ads
        theta = min(self.theta + dtheta, math.pi)
        mid = self.theta + 0.5 * dtheta            # the heading bound during the step
        along, aside = model.scale_error * ads, min(mid, 1.0) * ads
        c, s = abs(math.cos(heading)), abs(math.sin(heading))
        return Uncertainty(self.x + along * c + aside * s, self.y + along * s + aside * c, theta)

    def after_fix(self, fixed: tuple[str, ...], accuracy: Uncertainty) -> Uncertainty:
        """The bound after a fix that determined the components ``fixed`` (names of
        :data:`AXES`) to ``accuracy``; the other components keep their bound."""
        return Uncertainty(*(getattr(accuracy if a in fixed else self, a) for a in AXES))

    def refuses(self, fixed: tuple[str, ...], correction: tuple[float, float, float],
                tolerance: Uncertainty) -> str:
        """Why a fix correcting the estimate by ``correction`` ``(dx, dy, dtheta)`` (m, m,
        rad) in its components ``fixed`` is a wrong match: it moves one of them by more than
        the bound plus ``tolerance`` (the fix's own error). Empty when it is consistent."""
        for axis, delta in zip(AXES, correction, strict=True):
            if axis not in fixed:
                continue
            allowed = getattr(self, axis) + getattr(tolerance, axis)
            if abs(delta) > allowed:
                if axis == "theta":
                    return (f"heading by {math.degrees(abs(delta)):.1f} deg where the estimate "
                            f"is good to {math.degrees(allowed):.1f} deg")
                return f"{axis} by {abs(delta):.2f} m where the estimate is good to {allowed:.2f} m"
        return ""

    def as_list(self) -> list[float]:
        """``[x, y, theta]`` in millimetres and degrees, rounded, for an event's data."""
        return [round(self.x * 1000.0, 1), round(self.y * 1000.0, 1),
                round(math.degrees(self.theta), 2)]
