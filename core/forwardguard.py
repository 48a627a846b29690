"""The forward-motion guard: never drive the robot's circle into what the laser sees.

The gradient method plans on 0.1 m cells: an obstacle anywhere in a cell counts as at its
centre, and the way it plans keeps the robot's radius from the *centres*. A box corner 5 cm
inside its cell is 5 cm nearer than the plan believes; in a gap hardly wider than the robot
(the obstacles family's boxes beside a door point, seeds 9202, 7040, 1004: 0.60-0.66 m
between a box corner and a wall corner for a robot 0.54 m across) the plan's way touches the
corner, and the planner's creeping speed (``v_min``) carries the robot into it.

:class:`ForwardGuard` keeps the returns of the last two laser scans in the odometry frame
(static things stay where they are in it for the seconds that matter; the pose estimate's
jumps do not move them) and, for a command ``(v, w)``, sweeps the robot's circle of
``radius`` along the commanded arc in the robot's own frame (:func:`free_travel`): how far
it can go and still be ``margin`` (along the way) short of touching a return, the circle
grown by the laser's noise (``GRAZE``). The command's speed is capped so that the robot,
going on for ``latency`` and then braking at ``decel``, stops within that distance
(:func:`stopping_speed`). When the cap cuts the speed, the other turn rates are tried
(:func:`guarded_command`): the robot slides along the corner into the gap instead of
creeping into it; when none lets it go on, it turns on the spot (a circle that turns in
place touches nothing new) towards a heading whose way ahead is free, or stands, and the
leg's checkers decide.

Units: metres, radians, seconds.

Examples
--------
>>> import numpy as np
>>> pts = np.array([[0.5, 0.2]])                   # a corner 0.5 m ahead, 0.2 m to the left
>>> round(float(free_travel(pts, 0.3, np.array([0.0]), 0.27, 0.02, 0.6)[0]), 2)
0.29
>>> round(stopping_speed(0.29, 0.5, 0.1), 3), stopping_speed(0.0, 0.5, 0.1)
(0.491, 0.0)
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from core.geometry import Pose
from core.localgrid import laser_points

SAMPLE_STEP = 0.01
"""Spacing (m) of the poses along an arc at which the circle is checked."""

GRAZE = 0.005
"""The circle grows by this much (m, the laser's range noise) for the sweep: what passes
beside the robot farther than that is no obstacle, however close."""


GO = 0.1
"""How far (m) the way straight ahead must be free for a heading the robot turns to on the
spot (:func:`guarded_command`)."""


def free_travel(points: np.ndarray, v: float, w: np.ndarray, radius: float, margin: float,
                horizon: float) -> np.ndarray:
    """How far (m) the robot can travel along each arc ``(v, w[k])`` and still be ``margin``
    (m, along the arc) short of where its circle of ``radius`` first comes within ``GRAZE``
    of one of ``points``; at most ``horizon``, at least 0.

    ``points`` are ``(N, 2)`` in the robot's frame (x ahead, y to the left, the centre at the
    origin), ``v`` > 0 the forward speed (m/s) and ``w`` the turn rates (rad/s) of the arcs.
    The circle is checked at poses ``SAMPLE_STEP`` apart along each arc. The margin lies
    along the way only: a wall the robot drives along 1.5 cm off is passed. A point already
    within ``radius + GRAZE`` of the centre stops the robot only if the arc brings it
    nearer (by ``GRAZE``, or to within 2 mm of the circle, or at all nearer than that):
    moving away from, or along past,
    what the robot stands beside is free.

    >>> pts = np.array([[0.4, -0.1], [0.0, 0.275]])   # ahead to the right; beside, left
    >>> [round(float(f), 2) for f in free_travel(pts, 0.1, np.array([0.0, 1.0]), 0.27, 0.02,
    ...                                          0.5)]
    [0.12, 0.01]
    """
    w = np.asarray(w, dtype=float)
    if points.shape[0] == 0 or v <= 0.0:
        return np.full(w.shape, horizon)
    look = horizon + margin
    s = np.arange(1, int(math.ceil(look / SAMPLE_STEP)) + 1) * SAMPLE_STEP       # (S,)
    k = (w / v)[:, None]                                                          # (K, 1)
    ks = k * s[None, :]
    small = np.abs(k) < 1e-6
    safe = np.where(small, 1.0, k)
    x = np.where(small, s[None, :], np.sin(ks) / safe)                            # (K, S)
    y = np.where(small, 0.0, (1.0 - np.cos(ks)) / safe)
    px, py = points[:, 0], points[:, 1]
    d0 = np.hypot(px, py)                                                         # (N,)
    floor = np.minimum(d0 - 1e-4, radius + 0.002)
    limit = np.minimum(radius + GRAZE, np.maximum(d0 - GRAZE, floor))
    d = np.hypot(x[:, :, None] - px, y[:, :, None] - py)                          # (K, S, N)
    hit = (d < limit).any(axis=2)                                                 # (K, S)
    first = np.argmax(hit, axis=1)
    travel = np.where(hit.any(axis=1), first * SAMPLE_STEP - margin, horizon)
    return np.clip(travel, 0.0, horizon)


def stopping_speed(distance: float, decel: float, latency: float) -> float:
    """The highest speed (m/s) from which the robot, going on for ``latency`` (s) and then
    braking at ``decel`` (m/s^2), stops within ``distance`` (m): the root of
    ``v * latency + v**2 / (2 * decel) = distance``.

    >>> round(stopping_speed(0.2, 0.5, 0.1), 3), round(stopping_speed(0.01, 0.5, 0.1), 3)
    (0.4, 0.062)
    """
    if distance <= 0.0:
        return 0.0
    return decel * (-latency + math.sqrt(latency * latency + 2.0 * distance / decel))


def guarded_command(points: np.ndarray, v: float, w: float, radius: float, margin: float,
                    decel: float, latency: float, w_max: float, stand: float = 0.01,
                    turn: float = math.radians(60.0), go: float = GO,
                    ) -> tuple[float, float]:
    """The command ``(v, w)`` (m/s, rad/s) made safe against ``points`` (robot frame, see
    :func:`free_travel`).

    Unchanged while the robot stops in time along its arc (:func:`stopping_speed` of the free
    travel, braking at ``decel`` after ``latency``). Else the turn rate within ``w_max`` that
    lets it go on fastest, of equally fast ones the nearest to ``w``, at the speed that stops
    in time. When no arc lets it go on at ``stand`` (m/s) or more, it stands and turns on the
    spot (a circle turning in place touches nothing new) towards the nearest heading within
    ``turn`` (rad) from which the way straight ahead is free for ``go`` (m); of two equally
    near, the side ``w`` turns to. Without one it stands, turning at ``w``.

    >>> corner = np.array([[0.22, -0.17]])      # just ahead, to the right (9202's box corner)
    >>> v, w = guarded_command(corner, 0.06, 0.0, 0.27, 0.02, 0.5, 0.1, 1.0)
    >>> v, w > 0.0                              # stands, turning left of it
    (0.0, True)
    >>> guarded_command(np.array([[0.29, 0.0], [0.0, 0.29], [0.0, -0.29]]), 0.06, 0.2, 0.27,
    ...                 0.02, 0.5, 0.1, 1.0)    # in a dead end
    (0.0, 0.2)
    """
    if v <= 0.0 or points.shape[0] == 0:
        return v, w
    horizon = v * latency + v * v / (2.0 * decel) + SAMPLE_STEP
    reach = max(horizon, go) + margin + SAMPLE_STEP + radius + GRAZE   # what a sweep can meet
    near = np.einsum("ij,ij->i", points, points) < reach * reach
    points = points[near]
    if points.shape[0] == 0:
        return v, w
    cap = stopping_speed(float(free_travel(points, v, np.array([w]), radius, margin,
                                           horizon)[0]), decel, latency)
    if cap >= v:
        return v, w
    ws = np.concatenate(([w], np.linspace(-w_max, w_max, 17)))
    caps = np.array([stopping_speed(float(f), decel, latency)
                     for f in free_travel(points, v, ws[1:], radius, margin, horizon)])
    caps = np.concatenate(([cap], caps))
    speed = np.minimum(caps, v)
    best = float(speed.max())
    if best >= stand:
        good = np.nonzero(speed >= best - 1e-3)[0]
        k = int(good[np.argmin(np.abs(ws[good] - w))])
        return best, float(ws[k])
    # no arc goes on: turn on the spot towards a heading with the way ahead free
    angles = np.linspace(-turn, turn, 25)
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    px, py = points[:, 0][None, :], points[:, 1][None, :]
    rx, ry = c * px + s * py, -s * px + c * py                      # (A, N) turned frames
    free = np.array([free_travel(np.column_stack((rx[a], ry[a])), 1.0, np.zeros(1), radius,
                                 margin, go)[0] for a in range(angles.size)])
    ok = np.nonzero(free >= go - 1e-9)[0]
    if ok.size == 0:
        return 0.0, w
    side = 1.0 if w >= 0.0 else -1.0
    order = np.lexsort((-side * angles[ok], np.abs(angles[ok])))
    a = float(angles[ok[order[0]]])
    rate = min(w_max, max(0.3, 2.0 * abs(a)))
    return 0.0, math.copysign(rate, a)


class ForwardGuard:
    """The returns of the last ``keep`` laser scans in the odometry frame, within ``reach``
    (m) of where each was taken, and the guarded command (:func:`guarded_command`).

    ``reach`` bounds what a sweep can meet: at the planner's 0.4 m/s the robot stops within
    0.21 m, the sweep looks ``margin`` and a sample beyond and the circle reaches 0.275 m
    aside (0.52 m in all), and the robot drove up to 0.16 m since the older scan was taken
    (0.4 s before): 0.8 m keeps every return that matters. A scan with none that near costs
    one ``min``; the returns are placed only when a command asks for them.

    >>> g = ForwardGuard(radius=0.27, margin=0.02, decel=0.5, latency=0.1, w_max=1.0)
    >>> from core.frames import LASER_ANGLES
    >>> ranges = np.full(LASER_ANGLES.shape, np.inf); ranges[180] = 0.29  # 0.29 m ahead
    >>> g.see(ranges, Pose(1.0, 1.0, 0.0))
    >>> g.command(0.1, 0.0, Pose(1.0, 1.0, 0.0))[0]
    0.0
    >>> g.command(0.1, 0.0, Pose(1.0, 1.0, math.pi))   # turned round: free
    (0.1, 0.0)
    """

    def __init__(self, radius: float, margin: float, decel: float, latency: float,
                 w_max: float, reach: float = 0.8, keep: int = 2) -> None:
        self.radius, self.margin, self.decel, self.latency = radius, margin, decel, latency
        self.w_max, self.reach = w_max, reach
        self._scans: deque[tuple[np.ndarray, Pose, float] | None] = deque(maxlen=keep)
        self._world: np.ndarray | None = None   # the kept returns placed, (N, 2); None: not yet
        self.acted = 0     # cycles whose command the guard changed (what tests and traces read)

    def see(self, ranges: np.ndarray, pose: Pose) -> None:
        """A scan taken at the odometric ``pose``: kept if a return lies within ``reach``."""
        nearest = float(ranges.min())
        self._scans.append((ranges, pose, nearest) if nearest < self.reach else None)
        self._world = None

    def _placed(self) -> np.ndarray:
        """The kept returns within ``reach`` in the odometry frame, (N, 2)."""
        if self._world is None:
            parts = []
            for scan in self._scans:
                if scan is None:
                    continue
                ranges, pose, _ = scan
                parts.append(laser_points(ranges, pose, max_range=self.reach))
            self._world = np.concatenate(parts) if parts else np.zeros((0, 2))
        return self._world

    def points(self, pose: Pose) -> np.ndarray:
        """The kept returns in the frame of the robot at the odometric ``pose``, (N, 2)."""
        p = self._placed()
        if p.shape[0] == 0:
            return p
        dx, dy = p[:, 0] - pose.x, p[:, 1] - pose.y
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        return np.column_stack((c * dx + s * dy, -s * dx + c * dy))

    def command(self, v: float, w: float, pose: Pose) -> tuple[float, float]:
        """``(v, w)`` guarded for the robot at the odometric ``pose``; at once unchanged when
        no kept scan's nearest return can be within what :func:`guarded_command` looks at
        (its nearest range less the way driven since)."""
        if v <= 0.0:
            return v, w
        look = max(v * self.latency + v * v / (2.0 * self.decel) + SAMPLE_STEP, GO) + \
            self.margin + SAMPLE_STEP + self.radius + GRAZE
        if not any(scan is not None and scan[2] - math.hypot(pose.x - scan[1].x,
                                                             pose.y - scan[1].y) < look
                   for scan in self._scans):
            return v, w
        out = guarded_command(self.points(pose), v, w, self.radius, self.margin, self.decel,
                              self.latency, self.w_max)
        self.acted += out != (v, w)
        return out


__all__ = ["ForwardGuard", "free_travel", "guarded_command", "stopping_speed"]
