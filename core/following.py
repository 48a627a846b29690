"""Following the waypoint sequence: where the robot is in it, and the checkers of each leg.

A *leg* is the way from one point of the sequence to the next. Each cycle of a leg the
:class:`Follower` asks, in this order: is the final point close enough for the exact approach,
is an intermediate point reached (the cyan circle), is the next point occupied (its magenta
clearance circle, for ``occupied_for_s``), is there a free path (the gradient method; none
for ``no_path_s``), and is the robot making progress (``progress_min_m`` closer, straight or
along the way, within ``progress_window_s``). The checkers are small objects in the manner of
navigation2's progress and goal checkers: ``reset`` at the start of a leg, one question per
cycle.

Units: metres, seconds.

Examples
--------
>>> p = ProgressChecker(min_m=0.3, window_s=25.0)
>>> p.reset(0.0)
>>> p.stuck(5.0, 1.0), p.stuck(4.9, 20.0), p.stuck(4.8, 26.5)
(False, False, True)
>>> o = OccupancyChecker(hold_s=2.0)
>>> o.occupied(True, 0.0), o.occupied(True, 1.0), o.occupied(True, 2.0)
(False, False, True)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

import numpy as np

from core.alternatives import Situation
from core.frames import STOP, VelocityCommand
from core.geometry import Pose, wrap_angle
from core.gradient import GradientPlanner
from core.interpoints import Point
from core.localgrid import LocalGrid, Window
from core.navconfig import NavConfig


class ProgressChecker:
    """Whether the robot got ``min_m`` closer to the goal within ``window_s``.

    The best distance so far and when it was reached are kept; ``stuck`` is True once
    ``window_s`` passed without a new best that beats the old one by ``min_m``.
    """

    def __init__(self, min_m: float, window_s: float) -> None:
        self.min_m = min_m
        self.window_s = window_s
        self.best = math.inf
        self.since = 0.0

    def reset(self, time: float) -> None:
        """A new leg at ``time`` (s): no distance known yet."""
        self.best = math.inf
        self.since = time

    def restart(self, time: float) -> None:
        """Give the robot a new window from ``time`` (s), keeping the best distance (after a
        bumper contact trying around gets its own time)."""
        self.since = time

    def stuck(self, distance: float, time: float) -> bool:
        if distance < self.best - self.min_m:
            self.best = distance
            self.since = time
            return False
        return time - self.since > self.window_s


class WayProgressChecker(ProgressChecker):
    """A :class:`ProgressChecker` of the way left to the goal (the navigation function at the
    robot), which starts over from the way as it is now when that grows by more than
    ``min_m`` above the best: what was seen since (a box's side, out of view a moment ago)
    made the old way longer, and its best is no longer a way the robot could drive. The
    window goes on from when the last progress was made.

    >>> p = WayProgressChecker(min_m=0.3, window_s=25.0)
    >>> p.reset(0.0)
    >>> p.stuck(4.0, 1.0), p.stuck(6.0, 5.0), p.stuck(5.6, 20.0), p.stuck(5.5, 46.0)
    (False, False, False, True)
    """

    def stuck(self, distance: float, time: float) -> bool:
        if math.isfinite(self.best) and distance > self.best + self.min_m:
            self.best = distance
        return super().stuck(distance, time)


class _HeldChecker:
    """True once a condition has held without a break for ``hold_s`` (the first cycle it
    holds only starts the clock)."""

    def __init__(self, hold_s: float) -> None:
        self.hold_s = hold_s
        self.since: float | None = None

    def reset(self) -> None:
        self.since = None

    def _held(self, condition: bool, time: float) -> bool:
        if not condition:
            self.since = None
            return False
        if self.since is None:
            self.since = time
            return False
        return time - self.since >= self.hold_s


class OccupancyChecker(_HeldChecker):
    """Whether the next point's clearance circle has been occupied for ``hold_s``."""

    def occupied(self, seen: bool, time: float) -> bool:
        return self._held(seen, time)


class NoPathChecker(_HeldChecker):
    """Whether the gradient method has found no free path for ``hold_s``."""

    def blocked(self, path_exists: bool, time: float) -> bool:
        return self._held(not path_exists, time)


class Leg(Enum):
    """What one cycle of following found."""

    DRIVE = "drive"                # go on with the command
    APPROACH = "approach"          # the final point is close: the exact approach takes over
    REACHED = "reached"            # the intermediate point is reached
    OCCUPIED = "occupied"          # the next point is occupied
    NO_PATH = "no path"            # no free path for too long
    NO_PROGRESS = "no progress"    # no progress for too long


_TROUBLE = {  # what ends following: the event (kind, text) and the alternative's situation
    Leg.OCCUPIED: ("occupied", "point {} is occupied", Situation.POINT_OCCUPIED),
    Leg.NO_PATH: ("blocked", "no free path towards {}", Situation.WAY_BLOCKED),
    Leg.NO_PROGRESS: ("blocked", "no progress towards {}", Situation.WAY_BLOCKED),
}


@dataclass(frozen=True, slots=True)
class Verdict:
    """The cycle's finding: ``leg``, the command, the distance (m) to the next point
    ``point``; for the findings that call for an alternative also the ``event`` (kind,
    text) that tells it and the ``situation``."""

    leg: Leg
    command: VelocityCommand = STOP
    distance: float = math.inf
    point: int = 0

    @property
    def situation(self) -> Situation | None:
        return _TROUBLE[self.leg][2] if self.leg in _TROUBLE else None

    @property
    def event(self) -> tuple[str, str]:
        kind, text, _ = _TROUBLE[self.leg]
        return kind, text.format(self.point)

    @property
    def distance_to_target(self) -> float:
        """What the alternative rules are told: the distance for an occupied point."""
        return self.distance if self.leg is Leg.OCCUPIED else math.inf


def nearest_point(points: Mapping[int, Point], pose: Pose) -> int:
    """The point nearest to ``pose`` (of equally near ones the lowest number)."""
    return min(points.values(),
               key=lambda p: (math.hypot(p.x - pose.x, p.y - pose.y), p.number)).number


def point_at(points: Mapping[int, Point], pose: Pose, radius: float) -> int | None:
    """The nearest point within ``radius`` (m) of ``pose``, or None."""
    if not points:
        return None
    n = nearest_point(points, pose)
    p = points[n]
    return n if math.hypot(p.x - pose.x, p.y - pose.y) <= radius else None


def escape_command(window: Window, est: Pose, distance: float, speed: float) -> VelocityCommand:
    """No free path from here: when an obstacle is closer than ``distance`` (m) (someone
    stepped up to the robot), creep away from it at ``speed`` (m/s) -- if the other side is
    free -- so that the wavefront can find a way again; else stand."""
    ii, jj = np.nonzero(window.occ)
    if ii.size == 0:
        return STOP
    cx = window.origin[0] + (ii + 0.5) * window.resolution
    cy = window.origin[1] + (jj + 0.5) * window.resolution
    d2 = (cx - est.x) ** 2 + (cy - est.y) ** 2
    k = int(np.argmin(d2))
    if d2[k] > distance ** 2:
        return STOP
    bearing = wrap_angle(math.atan2(cy[k] - est.y, cx[k] - est.x) - est.theta)
    ahead = abs(bearing) < math.pi / 2
    # only if the other side is free for a while: look at the cells behind (or ahead)
    v = -speed if ahead else speed
    px, py = est.to_world(math.copysign(0.45, v), 0.0)
    i, j = window.cell_of(px, py)
    if not window.inside(i, j) or window.occ[i, j]:
        return STOP
    return VelocityCommand(v, 0.0)


def backoff_clear(window: Window, est: Pose, v: float, distance: float, radius: float) -> bool:
    """Whether backing off at speed ``v`` (m/s; its sign: forward or back) for ``distance`` (m)
    keeps the robot's circle of ``radius`` (m) off every occupied cell of ``window`` on that
    side: no cell centre within ``radius`` of the segment the robot's centre sweeps, ahead of
    the centre in the direction of travel. A contact on one side is no reason to drive blind
    into what the grid holds on the other (a door jamb, a wall). Cells within ``radius`` of
    the centre and less than a cell ahead of it are left out: they are what the robot touches
    (the contact's own mark, :func:`core.contacts.contact_marks`, whose cells can round to just
    behind the centre); a cell within ``radius`` farther ahead is a wall the robot's front is
    against, and moving away towards it would drive into it.

    >>> from core.localgrid import Window
    >>> occ = np.zeros((40, 40), bool); occ[25, 18:22] = True     # a wall 0.5 m ahead (+x)
    >>> win = Window(occ, occ, np.zeros_like(occ), (0.0, 0.0), 0.1, (0, 0), 0.0)
    >>> here = Pose(2.0, 2.0, 0.0)
    >>> backoff_clear(win, here, 0.15, 0.18, 0.27), backoff_clear(win, here, 0.15, 0.3, 0.27)
    (True, False)
    >>> backoff_clear(win, here, -0.15, 0.3, 0.27)                 # backwards: free
    True
    >>> backoff_clear(win, Pose(2.3, 2.0, 0.0), 0.15, 0.18, 0.27)   # its front against it
    False
    """
    ii, jj = np.nonzero(window.occ)
    if ii.size == 0 or v == 0.0:
        return True
    dx = window.origin[0] + (ii + 0.5) * window.resolution - est.x
    dy = window.origin[1] + (jj + 0.5) * window.resolution - est.y
    u = math.copysign(1.0, v) * (dx * math.cos(est.theta) + dy * math.sin(est.theta))
    w = -dx * math.sin(est.theta) + dy * math.cos(est.theta)
    along = np.clip(u, 0.0, distance)
    r2 = radius * radius
    hit = (u > 0.0) & ((u - along) ** 2 + w ** 2 < r2) & \
        ((u * u + w * w >= r2) | (u >= window.resolution))
    return not bool(hit.any())


class Follower:
    """The sequence being followed, the robot's place in it, and the leg's checkers.

    Attributes
    ----------
    sequence : tuple[int, ...]
        The planned points, the one the robot starts from first.
    index : int
        The next point's index in ``sequence``.
    last_point : int | None
        The point reached last (also between GoTos).
    leg_started : float
        When the leg towards the next point began (s): it makes no progress after
        ``leg_limit_s``, whatever its checkers say.
    bumps : int
        Bumper contacts the robot made since the GoTo (or Resume): those that count towards
        ``bump_limit`` (:mod:`core.contacts`).
    """

    def __init__(self, config: NavConfig) -> None:
        self.config = config
        self.sequence: tuple[int, ...] = ()
        self.index = 0
        self.last_point: int | None = None
        self.leg_started = 0.0
        self.bumps = 0
        self.progress = ProgressChecker(config.progress_min_m, config.progress_window_s)
        self.way_progress = WayProgressChecker(config.progress_min_m, config.progress_window_s)
        self.occupancy = OccupancyChecker(config.occupied_for_s)
        self.no_path = NoPathChecker(config.no_path_s)

    @property
    def next_point(self) -> int | None:
        return self.sequence[self.index] if self.index < len(self.sequence) else None

    @property
    def final(self) -> bool:
        return self.index == len(self.sequence) - 1

    def start_point(self, points: Mapping[int, Point], pose: Pose) -> int:
        """Where a plan starts: the last point reached, else the point nearest to ``pose``."""
        return self.last_point if self.last_point is not None else nearest_point(points, pose)

    def start(self, sequence: tuple[int, ...], time: float) -> None:
        """Follow ``sequence`` from its first point (where the robot is) at ``time`` (s)."""
        self.sequence = sequence
        self.index = 1 if len(sequence) > 1 else 0
        self.last_point = sequence[0]
        self.leg_started = time
        self.reset_leg(time)

    def advance(self, time: float) -> None:
        """The next point is reached: the leg after it starts."""
        self.last_point = self.sequence[self.index]
        self.index += 1
        self.leg_started = time
        self.reset_leg(time)

    def skip_to(self, index: int, time: float) -> None:
        self.index = index
        self.leg_started = time
        self.reset_leg(time)

    def clear(self) -> None:
        self.sequence = ()
        self.index = 0

    def reset_leg(self, time: float) -> None:
        self.occupancy.reset()
        self.no_path.reset()
        self.progress.reset(time)
        self.way_progress.reset(time)

    def step(self, est: Pose, goal: Point, grid: LocalGrid, gradient: GradientPlanner,
             time: float) -> Verdict:
        """One cycle towards ``goal`` (the next point) from the estimate ``est``."""
        cfg = self.config
        d = math.hypot(goal.x - est.x, goal.y - est.y)
        final, n = self.final, goal.number
        if final and d < cfg.approach_radius:
            return Verdict(Leg.APPROACH, STOP, d, n)
        if not final and d < cfg.reach_radius:
            return Verdict(Leg.REACHED, STOP, d, n)
        # a sensor cell holds a return anywhere in it: measured to its square, a chair 0.45 m
        # off would be in the 0.35 m circle; half a cell less measures about to its centre
        seen = d < cfg.clearance_check_range and grid.occupied_near(
            goal.x, goal.y, cfg.clearance_radius - 0.5 * grid.config.resolution, "sensor")
        if self.occupancy.occupied(seen, time):
            return Verdict(Leg.OCCUPIED, STOP, d, n)
        result = gradient.update(grid, est, (goal.x, goal.y))
        if self.no_path.blocked(result.path_exists, time):
            return Verdict(Leg.NO_PATH, STOP, d, n)
        if not result.path_exists:
            return Verdict(Leg.DRIVE, escape_command(result.window, est, cfg.escape_distance,
                                                     cfg.escape_speed), d, n)
        # the leg's checkers start over after every wait and whenever the way grew (a box's
        # side came into view): a robot dithering between two ways resets them for ever
        if self._stuck(d, result, time) or time - self.leg_started > cfg.leg_limit_s:
            return Verdict(Leg.NO_PROGRESS, STOP, d, n)
        return Verdict(Leg.DRIVE, result.command, d, n)

    def _stuck(self, d: float, result, time: float) -> bool:
        """No progress: neither the straight distance ``d`` (m) to the point nor the way left
        to it (the navigation function at the robot; not known while the point lies outside
        the window) came ``progress_min_m`` closer within ``progress_window_s``. A way around
        boxes first leads away from the point: the straight distance grows while the robot
        drives on along it."""
        straight = self.progress.stuck(d, time)
        along = result.goal_clipped or self.way_progress.stuck(result.cost_at_robot, time)
        return straight and along

    def bumped(self, bumpers: tuple[bool, ...], time: float, count: bool = True,
               ) -> tuple[bool, float]:
        """A bumper contact at ``time`` (s), one more towards ``bump_limit`` when ``count``
        (a contact the robot made, :mod:`core.contacts`): whether the limit is reached (the
        way is blocked), and the speed (m/s) to back off at -- away from the pressed side."""
        self.bumps += int(count)
        self.progress.restart(time)  # trying around gets its own time
        self.way_progress.restart(time)
        speed = self.config.backoff_speed
        return self.bumps >= self.config.bump_limit, -speed if any(bumpers[:5]) else speed

    def keep_last_point(self, points: Mapping[int, Point], pose: Pose | None) -> None:
        """New waypoints: forget a last point they do not have; without one take the point
        within 0.5 m of ``pose`` (when the robot has started)."""
        if self.last_point is not None and self.last_point not in points:
            self.last_point = None
        if pose is not None and self.last_point is None:
            self.last_point = point_at(points, pose, 0.5)
