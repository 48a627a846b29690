"""The final approach at a station (thesis 3.4.3.4): the exact position, then the heading.

Once the robot is within ``approach_radius`` of the station, the gradient method hands over:
the robot drives straight at the station point (forwards or backwards, whichever needs the
smaller turn) until it is within ``aim`` of it -- or within ``tolerance`` with the point
beside it (driving on would not bring it closer) -- or ``max_s`` has passed, and then turns on
the spot to the station's final heading, to within ``heading_aim``. Aiming well inside the
tolerances leaves room for what the next fix finds. The navigator localizes after each pass
(:class:`core.events.NavState` ``VERIFYING``) and, when the corrected estimate is off the
station by more than ``tolerance`` or ``heading_tolerance`` (:meth:`FinalApproach.off`),
drives or turns again.

Units: metres, radians, seconds.

Examples
--------
>>> from core.geometry import Pose
>>> a = FinalApproach(tolerance=0.02, heading_tolerance=math.radians(1.0))
>>> a.start(0.0)
>>> a.in_position(Pose(0.99, 2.0, 0.0), (1.0, 2.0), 0.5)          # 1 cm ahead: on
False
>>> a.in_position(Pose(0.995, 2.0, 0.0), (1.0, 2.0), 0.5)
True
>>> a.drive_command(Pose(0.5, 2.0, 0.0), (1.0, 2.0)).v         # straight on, at most 0.15
0.15
>>> a.turn_command(Pose(1.0, 2.0, 0.0), math.pi / 2).w          # turn left, at most 0.8
0.8
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.frames import VelocityCommand
from core.geometry import Pose, wrap_angle


def turn_command(err: float, turn_speed: float) -> VelocityCommand:
    """Turn on the spot to reduce the heading error ``err`` (rad): ``2 err`` rad/s, at most
    ``turn_speed`` and at least 0.1 rad/s.

    >>> turn_command(0.01, 0.8).w, turn_command(-1.0, 0.8).w
    (0.1, -0.8)
    """
    w = max(-turn_speed, min(turn_speed, 2.0 * err))
    if abs(w) < 0.1:
        w = math.copysign(0.1, err)
    return VelocityCommand(0.0, w)


@dataclass
class FinalApproach:
    """Drive to an exact point, then turn to its heading; counts its passes.

    Parameters
    ----------
    tolerance : float
        The point is reached within this distance (m).
    heading_tolerance : float
        The heading is reached within this angle (rad).
    speed : float
        Highest speed of the approach (m/s); it slows down to 0.8 m/s per metre left.
    turn_speed : float
        Highest turn rate (rad/s).
    max_s : float
        Give the drive this long (s), then turn anyway.
    aim : float
        The drive stops this close to the point (m).
    heading_aim : float
        The turn stops this close to the heading (rad).
    """

    tolerance: float = 0.03
    heading_tolerance: float = math.radians(1.5)
    speed: float = 0.15
    turn_speed: float = 0.8
    max_s: float = 40.0
    aim: float = 0.008
    heading_aim: float = math.radians(0.6)
    since: float = 0.0
    passes: int = 0

    def begin(self, time: float) -> None:
        """A new station at simulated ``time`` (s): no pass made yet, start driving."""
        self.passes = 0
        self.since = time

    def start(self, time: float) -> None:
        """Start (or start again) driving to the point at simulated ``time`` (s)."""
        self.since = time

    def in_position(self, pose: Pose, goal_xy: tuple[float, float], time: float) -> bool:
        """Within ``aim`` of ``goal_xy`` (m); or within ``tolerance`` with the point beside
        the robot (less than ``aim`` ahead or behind: driving straight brings it no closer);
        or the time for the drive is up."""
        dx, dy = goal_xy[0] - pose.x, goal_xy[1] - pose.y
        d = math.hypot(dx, dy)
        ahead = dx * math.cos(pose.theta) + dy * math.sin(pose.theta)
        return d <= self.aim or (d <= self.tolerance and abs(ahead) <= self.aim) or \
            time - self.since > self.max_s

    def drive_command(self, pose: Pose, goal_xy: tuple[float, float]) -> VelocityCommand:
        """Straight at ``goal_xy``, forwards or backwards, whichever needs the smaller turn;
        on the spot first when that turn is over 25 degrees."""
        dx, dy = goal_xy[0] - pose.x, goal_xy[1] - pose.y
        d = math.hypot(dx, dy)
        err = wrap_angle(math.atan2(dy, dx) - pose.theta)
        sign = 1.0
        if abs(err) > math.pi / 2:
            err, sign = wrap_angle(err - math.pi), -1.0
        if abs(err) > math.radians(25):
            return turn_command(err, self.turn_speed)
        v = sign * min(self.speed, max(0.8 * d, 0.03))
        w = max(-self.turn_speed, min(self.turn_speed, 1.5 * err)) if d > 0.08 else 0.0
        return VelocityCommand(v, w)

    def turn_command(self, pose: Pose, heading: float) -> VelocityCommand | None:
        """Turn towards ``heading`` (rad); None once it is within ``heading_aim`` (which
        counts as one more pass)."""
        err = wrap_angle(heading - pose.theta)
        if abs(err) > self.heading_aim:
            return turn_command(err, self.turn_speed)
        self.passes += 1
        return None

    def off(self, pose: Pose, goal_xy: tuple[float, float], heading: float
            ) -> tuple[float, float] | None:
        """How far ``pose`` is off the station -- ``(metres, radians)`` -- when beyond
        ``tolerance`` or ``heading_tolerance``; None when within both.

        >>> a = FinalApproach(tolerance=0.03, heading_tolerance=math.radians(1.5))
        >>> a.off(Pose(1.01, 2.0, 0.01), (1.0, 2.0), 0.0) is None
        True
        >>> [round(v, 2) for v in a.off(Pose(1.0, 2.12, 0.2), (1.0, 2.0), 0.0)]
        [0.12, 0.2]
        """
        d = math.hypot(goal_xy[0] - pose.x, goal_xy[1] - pose.y)
        dth = abs(wrap_angle(heading - pose.theta))
        return None if d <= self.tolerance and dth <= self.heading_tolerance else (d, dth)
