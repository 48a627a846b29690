"""Door closed detection: is the expected opening there in the laser scan?"""

from __future__ import annotations

import numpy as np

from core.doors import DoorGap
from core.frames import LASER_ANGLES
from core.geometry import Pose


def door_blocked_fraction(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, margin: float = 0.3, shrink: float = 0.15,
    max_range: float = 6.0,
) -> float | None:
    """Fraction of the beams through a door's opening that stop short of it.

    Parameters
    ----------
    ranges : ndarray
        Laser ranges (m) at ``core.frames.LASER_ANGLES``, ``inf`` for no return.
    pose : Pose
        The estimated pose at which the scan was taken (world frame).
    gap : DoorGap
        The door's opening; its outer ``shrink`` fraction on each side is ignored (the jambs).
    margin : float
        A beam is blocked when it ends before passing the door line by this much (m): an
        open door lets the beam through into the room behind it.

    Returns
    -------
    float or None
        ``None`` when no beam passes through the opening within ``max_range`` (the door is not
        in view), else the blocked fraction in ``[0, 1]``.
    """
    (ax, ay), (bx, by) = gap.endpoints
    ax, ay, bx, by = (ax + (bx - ax) * shrink, ay + (by - ay) * shrink,
                      bx - (bx - ax) * shrink, by - (by - ay) * shrink)
    ang = LASER_ANGLES + pose.theta
    dx, dy = np.cos(ang), np.sin(ang)
    sx, sy = bx - ax, by - ay
    qx, qy = ax - pose.x, ay - pose.y
    den = dx * sy - dy * sx
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qx * sy - qy * sx) / den
        u = (qx * dy - qy * dx) / den
    through = (np.abs(den) > 1e-9) & (t > 0.05) & (t < max_range) & (u >= 0.0) & (u <= 1.0)
    if not np.any(through):
        return None
    blocked = ranges[through] < t[through] + margin
    return float(np.count_nonzero(blocked)) / float(np.count_nonzero(through))
