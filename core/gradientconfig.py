"""The parameters of the gradient method (:class:`GradientConfig`), in SI units.

>>> GradientConfig().robot_radius
0.27
>>> GradientConfig(robot_radius=0.8)
Traceback (most recent call last):
ValueError: GradientConfig: need 0 < robot_radius < safe_distance
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.robot import ROBOT_RADIUS


@dataclass(frozen=True, slots=True)
class GradientConfig:
    """Parameters of the gradient method (SI units).

    Attributes
    ----------
    robot_radius : float
        Cells closer than this to an obstacle are forbidden (infinite cost).
    safe_distance : float
        Cells this far from every obstacle cost nothing extra.
    distance_margin : float
        Subtracted from the cell-centre obstacle distances (m); 0 trusts the cell centres (the
        map's walls lie on them, see :mod:`core.localgrid`), ``resolution / 2`` is cautious.
    cost_scale, cost_exponent : float
        Intrinsic cost at the robot radius (per metre of path) and the shape of its fall.
    v_max, v_min : float
        Cruise speed in free space and the creeping speed just outside the robot radius (m/s);
        the planner creeps even closer than that while the robot's cell still has a way.
    slow_distance : float
        Clearance (m) from which the robot cruises; below it the speed falls towards ``v_min``.
    w_max, w_min : float
        Largest turn rate, and the least one used when turning on the spot (rad/s).
    k_heading : float
        Turn rate per radian of heading error (1/s).
    turn_in_place : float
        Heading error (rad) beyond which the robot turns on the spot.
    goal_margin : float
        How far inside the window border a goal outside the window is placed (m).
    goal_search : float
        A goal (or its clipped stand-in) on a forbidden cell moves to the nearest free cell
        within this distance (m); without one there is no path.
    steering : str
        ``"path"``: head for the farthest point, within ``lookahead`` along the descent path,
        that a straight line reaches without more risk (:func:`pull_string`); ``"gradient"``:
        along the interpolated gradient at the robot. The 8-connected wavefront's gradient
        points in multiples of 22.5 deg far from obstacles (a robot 5 cm beside the straight
        way is sent off at 12 deg); its descent path does not have that bias.
    lookahead : float
        How far along the descent path the ``"path"`` steering looks (m).
    commitment : float
        Keep last cycle's path while it is free and at most this fraction (plus 0.1 m) costlier
        than the cheapest: no dithering between two nearly equal ways. 0 turns it off.
    line_of_sight : bool
        Head straight for the goal when the straight line to it crosses only zero-cost cells.
    """

    robot_radius: float = ROBOT_RADIUS
    safe_distance: float = 0.7
    distance_margin: float = 0.0
    cost_scale: float = 4.0
    cost_exponent: float = 2.0
    v_max: float = 0.4
    v_min: float = 0.05
    slow_distance: float = 1.0
    w_max: float = 1.0
    w_min: float = 0.05
    k_heading: float = 2.0
    turn_in_place: float = math.radians(50.0)
    goal_margin: float = 1.0
    goal_search: float = 0.8
    steering: str = "path"
    lookahead: float = 1.5
    commitment: float = 0.15
    line_of_sight: bool = True

    def __post_init__(self) -> None:
        if not 0 < self.robot_radius < self.safe_distance:
            raise ValueError("GradientConfig: need 0 < robot_radius < safe_distance")
        if not 0 <= self.v_min <= self.v_max:
            raise ValueError("GradientConfig: need 0 <= v_min <= v_max")
        if not self.slow_distance > self.robot_radius:
            raise ValueError("GradientConfig: need slow_distance > robot_radius")
        if self.steering not in ("path", "gradient"):
            raise ValueError(f"GradientConfig: steering must be 'path' or 'gradient', got "
                             f"{self.steering!r}")
