"""From the navigation function to a velocity command: where to head, and how fast.

:func:`pull_string` picks the farthest point of the descent path a straight line reaches
without more risk; :func:`clearance_at` and :func:`clearance_speed` slow the robot near
obstacles; :func:`heading_command` turns a direction into a
:class:`core.frames.VelocityCommand` (on the spot when far off). Units: metres, radians,
seconds; cell coordinates index ``[ix, iy]`` like :class:`core.localgrid.Window`.

>>> round(clearance_speed(0.635), 3), heading_command(0.0, 0.0, 0.4).v
(0.225, 0.4)
"""

from __future__ import annotations

import numpy as np

from core import pathkernels as pk
from core import stepkernels as sk
from core.frames import VelocityCommand
from core.gradientconfig import GradientConfig
from core.localgrid import Window


def pull_string(cost: np.ndarray, start: tuple[float, float], path: np.ndarray) -> int:
    """Index of the farthest point of ``path`` the robot can head for in a straight line.

    ``path`` holds cell coordinates ``(K, 2)`` (``path[0]`` the robot's cell), ``start`` the
    robot's continuous cell coordinates. Point ``k`` qualifies when every cell on the segment
    from ``start`` to it is finite and no costlier than the costliest cell of ``path[:k+1]``:
    the short cut takes no more risk than the way it cuts. 0 when none qualifies.

    >>> cost = np.zeros((6, 6)); cost[2:4, 2:4] = np.inf
    >>> pull_string(cost, (0.0, 0.0), np.array([[0, 0], [1, 1], [1, 2], [1, 3], [2, 4]]))
    3
    """
    if path.shape[0] < 2:
        return 0
    return int(pk.pull_string(np.ascontiguousarray(cost, dtype=float), float(start[0]),
                              float(start[1]), np.ascontiguousarray(path, dtype=np.int64)))


# --------------------------------------------------------------------------- commands
def clearance_at(win: Window, x: float, y: float, reach: float) -> float:
    """Distance (m) from ``(x, y)`` to the nearest occupied cell centre within ``reach`` (m) of
    it (looked for in a square patch), ``inf`` when there is none that close
    (:func:`core.stepkernels.clearance_at`, what a planner step measures)."""
    u, v = win.to_cell(x, y)
    return sk.clearance_at(win.occ, round(u), round(v), float(u), float(v), win.resolution,
                           float(reach))


def clearance_speed(clearance: float, config: GradientConfig | None = None) -> float:
    """Allowed speed (m/s) at ``clearance`` (m) from the nearest obstacle.

    0 inside the robot radius, ``v_min`` at it, rising linearly to ``v_max`` at
    ``slow_distance``.

    >>> [round(clearance_speed(c), 3) for c in (0.2, 0.27, 0.635, 2.0)]
    [0.0, 0.05, 0.225, 0.4]
    """
    return sk.clearance_speed(float(clearance), sk.params(config or GradientConfig()))


def heading_command(direction: float, theta: float, speed: float,
                    config: GradientConfig | None = None) -> VelocityCommand:
    """Steer heading ``theta`` towards world angle ``direction`` (rad), at most ``speed`` (m/s).

    Beyond ``turn_in_place`` of heading error the robot turns on the spot; below it the speed
    falls linearly with the error and the turn rate is ``k_heading`` times it.

    >>> heading_command(1.6, 0.0, 0.4).v, heading_command(0.1, 0.0, 0.4).v > 0.3
    (0.0, True)
    """
    v, w = sk.heading(float(direction), float(theta), float(speed),
                      sk.params(config or GradientConfig()))
    return VelocityCommand(v, w)
