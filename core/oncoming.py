"""What comes at the robot: the nearest return in the lane ahead and how fast it closes in.

Someone who does not give way may walk straight at the robot. The motion map
(:mod:`core.movers`) marks the cells something *came* into, where a beam passed and no return
fell for a while; a walker who comes back along the line they walked a moment before steps
into cells their own back was seen in seconds ago, and is not marked (seed 8059 of the
nightly ``people_rude`` family: a person walking laps along the corridor came at the robot
unmarked, and the robot, still at 0.39 m/s when the laser had them 1.8 m ahead, was rolling
at 0.05 m/s when they met). The laser says it more directly: the nearest return ahead, in
the robot's lane, is where the scan before saw through, and is nearer along the robot's
heading than the nearest return of that scan. :class:`OncomingWatch` keeps that return from
scan to scan in the world frame (a wall, a box or a chair stays where it is, whatever the
robot does; the returns within the map gate of a wall are the wall) and
:func:`oncoming_speed` is the highest forward speed from which the robot stops before the
gap is gone.

The same comparison, with the scan ``lag`` scans before, tells who walks near the robot from
any side: :attr:`OncomingWatch.arrived` holds the returns within ``near`` of the laser, off
the walls, that came where that scan saw through (a surface that stands was there; a walker
has moved on by more than ``still`` since, whichever way, even into a place where someone was
seen a moment before, which the motion map cannot tell from a surface seen all along).
:func:`core.movers.walker_speed` keeps the robot slow enough near them.

Everything in metres, radians and seconds.

Examples
--------
>>> from core.frames import LASER_ANGLES
>>> walls = (np.zeros((200, 200), dtype=bool), 0.1, 2)  # no wall near
>>> watch = OncomingWatch(walls, robot_radius=0.27, lane=0.35, reach=4.0)
>>> ranges = np.full(LASER_ANGLES.shape, np.inf)
>>> ranges[175:186] = 3.0                                 # someone 3 m ahead ...
>>> watch.update(ranges, Pose(0.0, 0.0, 0.0), 0.0)
>>> ranges[175:186] = 2.8                                 # ... 0.2 m nearer 0.2 s later
>>> watch.update(ranges, Pose(0.0, 0.0, 0.0), 0.2)
>>> ranges[175:186] = 2.6
>>> watch.update(ranges, Pose(0.0, 0.0, 0.0), 0.4)
>>> round(watch.gap, 2), round(watch.closing, 2)          # edge to them (m), their speed (m/s)
(2.33, 1.0)
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from numba import njit

from core.forwardguard import stopping_speed
from core.frames import LASER_ANGLES, LASER_MAX_RANGE
from core.geometry import Pose

_COS, _SIN = np.cos(LASER_ANGLES), np.sin(LASER_ANGLES)
_FIRST, _STEP = float(LASER_ANGLES[0]), float(LASER_ANGLES[1] - LASER_ANGLES[0])


@njit(cache=True, nogil=True)
def scan_front(ranges, ca, sa, ox, oy, c, s, front, lane, reach, wall_near, res, pad, wx,
               wy):  # pragma: no cover - compiled
    """One scan taken at ``(ox, oy)`` heading ``(c, s)``: the world points of its returns
    within ``reach + lane`` into ``wx, wy``, and the nearest return in the lane ahead (more
    than ``front`` forward, at most ``reach``, less than ``lane`` aside) off the walls (its
    cell of the lattice ``(res, pad)`` not ``wall_near``). Returns how many points were
    written, the index of that return among them (-1 for none) and its forward distance (m)."""
    n, m = wall_near.shape
    k, best, best_fx = 0, -1, np.inf
    for b in range(ranges.shape[0]):
        r = ranges[b]
        if not (math.isfinite(r) and 0.0 < r < LASER_MAX_RANGE) or r > reach + lane:
            continue
        lx, ly = r * ca[b], r * sa[b]
        x, y = ox + c * lx - s * ly, oy + s * lx + c * ly
        wx[k], wy[k] = x, y
        if front < lx <= reach and abs(ly) < lane and lx < best_fx:
            i = math.floor(x / res + 0.5) + pad
            j = math.floor(y / res + 0.5) + pad
            if 0 <= i < n and 0 <= j < m and not wall_near[i, j]:
                best, best_fx = k, lx
        k += 1
    return k, best, best_fx


@njit(cache=True, nogil=True)
def came_into(x, y, wx, wy, count, ox, oy, theta, ranges, still, first,
              step):  # pragma: no cover - compiled
    """Whether the return at ``(x, y)`` came where the scan before (its returns ``wx, wy``
    up to ``count``, its ``ranges``, taken at ``(ox, oy)`` heading ``theta``) saw through:
    none of its returns within ``still`` of the point, and its beam towards the point went
    on beyond it by more than ``still`` (or had no return)."""
    for q in range(count):
        if math.hypot(wx[q] - x, wy[q] - y) < still:
            return False
    d = math.hypot(x - ox, y - oy)
    a = math.atan2(y - oy, x - ox) - theta
    a -= 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))
    b = int(round((a - first) / step))
    if b < 0 or b >= ranges.shape[0]:
        return False
    r = ranges[b]
    return r == np.inf or (math.isfinite(r) and r > d + still)


@njit(cache=True, nogil=True)
def beam_points(ranges, ca, sa, ox, oy, c, s, bx, by):  # pragma: no cover - compiled
    """Every beam's return of a scan taken at ``(ox, oy)`` heading ``(c, s)`` as a world
    point into ``bx, by`` (``nan`` for a beam without a return), beam by beam."""
    for b in range(ranges.shape[0]):
        r = ranges[b]
        if math.isfinite(r) and 0.0 < r < LASER_MAX_RANGE:
            lx, ly = r * ca[b], r * sa[b]
            bx[b], by[b] = ox + c * lx - s * ly, oy + s * lx + c * ly
        else:
            bx[b], by[b] = np.nan, np.nan


@njit(cache=True, nogil=True)
def arrivals(wx, wy, count, x, y, near, wall_near, res, pad, bx, by, pox, poy, ptheta, pranges,
             still, first, step, ax, ay):  # pragma: no cover - compiled
    """The returns ``wx, wy`` (up to ``count``) within ``near`` of ``(x, y)``, off the walls
    (their cells of the lattice ``(res, pad)`` not ``wall_near``), that came where an earlier
    scan (its returns beam by beam ``bx, by``, :func:`beam_points`, its ``pranges``, taken
    at ``(pox, poy)`` heading ``ptheta``) saw through, as :func:`came_into` tells: into
    ``ax, ay``. Returns how many. The earlier returns within ``still`` of a point lie on the
    beams within ``asin(still / d)`` of its bearing from there: only those are looked at."""
    n, m = wall_near.shape
    beams = pranges.shape[0]
    k = 0
    for q in range(count):
        px, py = wx[q], wy[q]
        if math.hypot(px - x, py - y) > near:
            continue
        i = math.floor(px / res + 0.5) + pad
        j = math.floor(py / res + 0.5) + pad
        if not (0 <= i < n and 0 <= j < m) or wall_near[i, j]:
            continue
        d = math.hypot(px - pox, py - poy)
        a = math.atan2(py - poy, px - pox) - ptheta
        a -= 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))
        b = int(round((a - first) / step))
        if b < 0 or b >= beams:
            continue
        r = pranges[b]
        if not (r == np.inf or (math.isfinite(r) and r > d + still)):
            continue
        half = beams if d <= still else int(math.asin(still / d) / step) + 2
        stood = False
        for e in range(max(b - half, 0), min(b + half + 1, beams)):
            if math.hypot(bx[e] - px, by[e] - py) < still:   # nan compares False
                stood = True
                break
        if not stood:
            ax[k], ay[k] = px, py
            k += 1
    return k


class OncomingWatch:
    """The nearest return in the robot's lane ahead and the speed it comes closer at.

    Parameters
    ----------
    walls : tuple
        The cells within the map gate of a wall (``bool``, where a return is the wall), their
        resolution (m) and padding (cells): :attr:`core.movers.MotionMap.walls`.
    robot_radius : float
        The robot's radius (m); the lane is ``robot_radius + lane`` to either side of its
        line and starts ``robot_radius / 2`` ahead of its centre.
    lane : float
        Lane beyond the robot's side (m).
    reach : float
        Farthest return that counts (m ahead).
    still : float
        A return within this (m) of one of the scan before is where something was: a surface
        that stands, or someone too slow to matter.
    max_closing : float
        A return that came nearer faster than this (m/s) between two scans is something new
        in the lane (someone stepped in from the side), not one walking at the robot.
    near : float
        Returns this near the laser (m) count for :attr:`arrived` ...
    lag : int
        ... compared with the scan this many scans before.

    Attributes
    ----------
    gap : float
        Distance (m) from the robot's edge to the nearest return ahead off the walls,
        ``inf`` for none.
    closing : float
        The speed (m/s) it came at the robot since the scan before, 0 when it stands, moves
        away or is new in the lane.
    arrived : numpy.ndarray
        World points ``(K, 2)`` (m) of this scan's returns within ``near``, off the walls,
        where the scan ``lag`` scans before saw through: someone walking, from any side.
    """

    def __init__(self, walls: tuple[np.ndarray, float, int], robot_radius: float,
                 lane: float, reach: float, still: float = 0.08,
                 max_closing: float = 2.5, near: float = 2.0, lag: int = 2) -> None:
        self._walls = walls
        self.robot_radius = robot_radius
        self.lane = robot_radius + lane
        self.reach = reach
        self.still = still
        self.max_closing = max_closing
        self.near = near
        self.gap = math.inf
        self.closing = 0.0
        self.arrived = np.zeros((0, 2))
        self._ax, self._ay = np.empty(LASER_ANGLES.shape), np.empty(LASER_ANGLES.shape)
        # the scans before, oldest first: pose, time, ranges, returns' world points and how
        # many, nearest return ahead (or None), returns' world points beam by beam
        self._before: deque[tuple[Pose, float, np.ndarray, np.ndarray, np.ndarray, int,
                                  tuple[float, float] | None, np.ndarray, np.ndarray]] = \
            deque(maxlen=lag)

    def shifted(self) -> None:
        """The pose estimate jumped: the scans before were placed with the old estimate, and
        what stands would look as if it came."""
        self._before.clear()

    def update(self, ranges: np.ndarray, pose: Pose, time: float) -> None:
        """Take a laser scan (``LASER_ANGLES`` ranges, m) taken at ``pose`` (the laser's,
        map frame) and simulated ``time`` (s)."""
        r = np.array(ranges, dtype=np.float64)      # a copy: kept for the scans after
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        wall_near, res, pad = self._walls
        wx, wy = np.empty(LASER_ANGLES.shape), np.empty(LASER_ANGLES.shape)
        count, best, fx = scan_front(r, _COS, _SIN, pose.x, pose.y, c, s,
                                     0.5 * self.robot_radius, self.lane, self.reach, wall_near,
                                     res, pad, wx, wy)
        ahead = (float(wx[best]), float(wy[best])) if best >= 0 else None
        self.gap = fx - self.robot_radius if best >= 0 else math.inf
        self.closing = 0.0
        if ahead is not None and self._before:
            lpose, ltime, lranges, px, py, pcount, before, _, _ = self._before[-1]
            if before is not None and time > ltime:
                speed = ((before[0] - ahead[0]) * c + (before[1] - ahead[1]) * s) / (time - ltime)
                if 0.0 < speed <= self.max_closing and came_into(
                        ahead[0], ahead[1], px, py, pcount, lpose.x, lpose.y, lpose.theta,
                        lranges, self.still, _FIRST, _STEP):
                    self.closing = speed
        self.arrived = np.zeros((0, 2))
        if len(self._before) == self._before.maxlen:
            opose, otime, oranges, *_, obx, oby = self._before[0]
            if time > otime:
                k = arrivals(wx, wy, count, pose.x, pose.y, self.near, wall_near, res, pad, obx,
                             oby, opose.x, opose.y, opose.theta, oranges, self.still, _FIRST,
                             _STEP, self._ax, self._ay)
                self.arrived = np.column_stack((self._ax[:k], self._ay[:k]))
        bx, by = np.empty(LASER_ANGLES.shape), np.empty(LASER_ANGLES.shape)
        beam_points(r, _COS, _SIN, pose.x, pose.y, c, s, bx, by)
        self._before.append((pose, time, r, wx, wy, count, ahead, bx, by))


def oncoming_speed(gap: float, closing: float, decel: float, latency_s: float, margin: float,
                   v_max: float) -> float:
    """The highest forward speed (m/s) from which the robot stops before something coming
    at it at ``closing`` (m/s) reaches ``margin`` (m) of its edge, ``gap`` (m) away now.

    Driving at ``v`` the robot goes on for ``latency_s`` (s) before it brakes at ``decel``
    (m/s^2): it covers ``v * latency_s + v**2 / (2 * decel)`` while the other covers
    ``closing * (latency_s + v / decel)``; their sum must stay within ``gap - margin``.

    >>> oncoming_speed(3.0, 0.0, 0.5, 0.2, 0.15, 0.4)          # nothing comes
    0.4
    >>> round(oncoming_speed(1.2, 1.0, 0.5, 0.2, 0.15, 0.4), 3)
    0.335
    >>> oncoming_speed(0.3, 1.0, 0.5, 0.2, 0.15, 0.4)          # too late to do better: stop
    0.0
    """
    if closing <= 0.0:
        return v_max
    # v**2 / (2 a) + v (latency + closing / a) = room: the robot's stop within what is left
    room = gap - margin - closing * latency_s
    return min(v_max, stopping_speed(room, decel, latency_s + closing / decel))
