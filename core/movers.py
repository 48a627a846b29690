"""What moves on the floor: laser returns that appeared where an earlier scan saw through.

A passer-by is seen by the laser where, a moment before, the beams passed freely; a wall, a
box or a chair is seen where it always was. The :class:`MotionMap` keeps two times per cell
of one world lattice (the local grid's: cell centres at the multiples of the resolution):

- ``free_at``: when a beam last passed through the cell (stopping ``clear_margin`` short of
  its return, as the local grid clears);
- ``hit_at``: when a return last fell into the cell;
- ``moved_at``: when a return last *appeared* in the cell: a beam had passed through it
  within ``free_window_s`` before and no return had fallen into it for ``hit_window_s``
  (something came where there was nothing).

Returns within ``map_gate`` of a map wall are the wall and never count. A cell stays a
*mover cell* until a later scan sees through it again, ``memory_s`` at most: someone who
walked up and stands still is still someone who came, and someone who walked on is gone. The
navigator slows down near mover cells ahead (:func:`passerby_speed`) and waits for them
before it edits its graph (:mod:`core.navigator`, state ``waiting``), and keeps to the speed
from which it stops before someone walking near it could walk into it
(:func:`walker_speed`). Everything in metres, radians and seconds; the loops over beams,
samples and cells are compiled (:mod:`core.moverkernels`).

Examples
--------
>>> from core.world import parse_world
>>> from core.frames import LASER_ANGLES
>>> w = parse_world("width 10000\\nheight 10000\\n0 0 10000 0")
>>> m = MotionMap(w)
>>> free = np.full(LASER_ANGLES.shape, np.inf)           # nothing in sight
>>> m.update(free, Pose(2.0, 5.0, 0.0), 0.2)
>>> ahead = free.copy(); ahead[170:191] = 2.0             # someone steps in 2 m ahead
>>> m.update(ahead, Pose(2.0, 5.0, 0.0), 0.4)
>>> xy = m.movers(0.4); len(xy) > 0, bool(np.all(np.abs(xy[:, 0] - 4.0) < 0.11))
(True, True)
>>> m.update(free, Pose(2.0, 5.0, 0.0), 0.6)              # and walks away
>>> len(m.movers(0.6))
0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core import moverkernels as mk
from core.contacts import BUMPER_BEARING
from core.frames import LASER_ANGLES, LASER_MAX_RANGE
from core.geometry import Pose
from core.localgrid import lattice_walls, near_walls
from core.world import World

_EMPTY = np.zeros((0, 2))
_FRONT_BUMPERS = BUMPER_BEARING[:5]
_EVERY = 3
"""Every this many beams free the cells they pass through."""


@dataclass(frozen=True, slots=True)
class MotionConfig:
    """Parameters of the :class:`MotionMap` (m, s).

    Attributes
    ----------
    resolution : float
        Cell side (m); the local grid's.
    free_window_s : float
        A return appears in a cell a beam passed through at most this long before (s) ...
    hit_window_s : float
        ... and that no return fell into for this long (s).
    memory_s : float
        Longest time a mover cell is kept without a new appearance (s).
    map_gate : float
        Returns this close to a map wall (m) are the wall.
    clear_margin : float
        A beam frees the cells it passes up to this short of its return (m).
    pass_range : float
        Beams free cells up to this range (m); farther movers do not matter.
    laser_offset : float
        Forward distance of the laser from the robot centre (m).
    """

    resolution: float = 0.1
    free_window_s: float = 1.5
    hit_window_s: float = 3.0
    memory_s: float = 30.0
    map_gate: float = 0.2
    clear_margin: float = 0.15
    pass_range: float = 3.5
    laser_offset: float = 0.0


class MotionMap:
    """Cells where something appeared that was not there a moment before (see module doc).

    Parameters
    ----------
    world : World
        Its segments are the walls whose returns never count as movers.
    config : MotionConfig
    """

    def __init__(self, world: World, config: MotionConfig = MotionConfig()) -> None:
        self.config = config
        res = config.resolution
        self._pad = 2
        shape = (int(math.ceil(world.width / res)) + 2 * self._pad + 1,
                 int(math.ceil(world.height / res)) + 2 * self._pad + 1)
        self._shape = shape
        walls = lattice_walls(world.segments, res, self._pad, shape)
        self._wall_near = near_walls(walls, res, config.map_gate)   # returns there: the wall
        self._free = np.full(shape, -np.inf)
        self._hit = np.full(shape, -np.inf)
        self._moved = np.full(shape, -np.inf)
        self._res = float(res)                         # the kernels take floats
        self._free_flat = self._free.reshape(-1)       # views: the kernels' flat indices
        self._moved_flat = self._moved.reshape(-1)
        self._recent = np.zeros(0, dtype=np.int64)     # flat indices of candidate mover cells
        step = 0.75 * res
        self._d = np.arange(step, config.pass_range + step, step)
        # work arrays of a scan (core.moverkernels): world angles, their cosines and sines,
        # the flat indices of the cells something came into
        self._angles = np.empty(LASER_ANGLES.shape)
        self._cos = np.empty(LASER_ANGLES.shape)
        self._sin = np.empty(LASER_ANGLES.shape)
        self._came = np.empty(LASER_ANGLES.shape, dtype=np.int64)

    @property
    def lattice(self) -> tuple[np.ndarray, int, float]:
        """When something last came into each cell (``moved_at``, s), with the lattice's
        padding (cells) and resolution (m): what :func:`core.contacts.came_near` reads."""
        return self._moved, self._pad, self._res

    @property
    def walls(self) -> tuple[np.ndarray, float, int]:
        """The cells (this map's lattice, ``bool``) within the map gate of a wall, where a
        return is the wall, with the lattice's resolution (m) and padding (cells)."""
        return self._wall_near, self._res, self._pad

    def shifted(self) -> None:
        """The pose estimate jumped: what was seen free or occupied was placed with the old
        estimate and must not make what is seen next look as if it came. The mover cells stay
        (until seen through)."""
        self._free.fill(-np.inf)
        self._hit.fill(-np.inf)

    def update(self, ranges: np.ndarray, pose: Pose, time: float) -> None:
        """Take a laser scan (``LASER_ANGLES`` ranges, m) taken at ``pose`` (map frame) and
        simulated ``time`` (s): mark the returns that appeared, then the cells seen through."""
        cfg = self.config
        r = np.ascontiguousarray(ranges, dtype=float)
        if r.shape != LASER_ANGLES.shape:
            raise ValueError(f"laser: expected {LASER_ANGLES.size} ranges, got shape {r.shape}")
        c, s = np.cos(pose.theta), np.sin(pose.theta)
        ox, oy = pose.x + cfg.laser_offset * c, pose.y + cfg.laser_offset * s
        # the loops are compiled (core.moverkernels); the trigonometry is NumPy's, as before
        np.add(pose.theta, LASER_ANGLES, out=self._angles)
        np.cos(self._angles, out=self._cos)
        np.sin(self._angles, out=self._sin)
        # came: seen through a moment ago and not seen occupied for a while before (a static
        # surface is hit scan after scan; beams grazing it may pass its cells in between);
        # then the cells the beams pass through (every third beam: 1.5 deg apart, 9 cm at
        # 3.5 m) are freed
        came = mk.scan_update(r, self._cos, self._sin, float(ox), float(oy), LASER_MAX_RANGE,
                              _EVERY, self._d, float(cfg.clear_margin), float(cfg.pass_range),
                              self._res, self._pad, self._wall_near,
                              self._free, self._hit, self._moved, float(time),
                              float(time - cfg.free_window_s), float(time - cfg.hit_window_s),
                              self._came)
        if came:
            self._recent = np.union1d(self._recent, self._came[:came])
        if self._recent.size:
            keep = mk.alive_count(self._recent, self._moved_flat, self._free_flat, float(time),
                                  float(cfg.memory_s))
            self._recent = self._recent[:keep]

    def _alive_cells(self, time: float, within: float) -> tuple[np.ndarray, np.ndarray]:
        """The mover cells alive at ``time`` that something came into after ``within`` (s):
        world coordinates ``(K, 2)`` (m, cell centres) and times ``(K,)`` (s), in the order
        of their flat indices."""
        k = self._recent.size
        xy, at = np.empty((k, 2)), np.empty(k)
        k = mk.alive_cells(self._recent, self._moved_flat, self._free_flat, float(time),
                           float(self.config.memory_s), float(within), self._pad, self._res,
                           self._shape[1], xy, at)
        return xy[:k], at[:k]

    def movers(self, time: float, within_s: float | None = None) -> np.ndarray:
        """World coordinates ``(K, 2)`` (m, cell centres) of the mover cells at ``time``;
        with ``within_s`` only those that something came into within that long (s)."""
        if self._recent.size == 0:
            return _EMPTY
        return self._alive_cells(time, -math.inf if within_s is None else time - within_s)[0]

    def timed(self, time: float, within_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The mover cells something came into within ``within_s`` (s) of ``time``: their
        world coordinates ``(K, 2)`` (m) and the times ``(K,)`` (s) it came."""
        if self._recent.size == 0:
            return _EMPTY, np.zeros(0)
        return self._alive_cells(time, time - within_s)

    def standing(self, x: float, y: float, radius: float, time: float,
                 within_s: float) -> np.ndarray:
        """World coordinates ``(K, 2)`` (m) of the cells within ``radius`` (m) of ``(x, y)``
        that a return off the map's walls fell into within ``within_s`` (s) of ``time``:
        whatever stands there that the map does not know (a chair, or someone who may walk)."""
        res = self.config.resolution
        n = int(math.ceil(radius / res)) + 1
        ci, cj = int(round(x / res)) + self._pad, int(round(y / res)) + self._pad
        i0, i1 = max(ci - n, 0), min(ci + n + 1, self._shape[0])
        j0, j1 = max(cj - n, 0), min(cj + n + 1, self._shape[1])
        if i0 >= i1 or j0 >= j1:
            return _EMPTY
        xy = np.empty(((i1 - i0) * (j1 - j0), 2))
        k = mk.standing_cells(self._hit, i0, i1, j0, j1, float(time - within_s), self._pad,
                              self._res, float(x), float(y), float(radius), xy)
        return xy[:k]

    def near(self, x: float, y: float, radius: float, time: float) -> bool:
        """Whether a mover cell lies within ``radius`` (m) of ``(x, y)``."""
        if self._recent.size == 0:
            return False
        return bool(mk.any_within(self._recent, self._moved_flat, self._free_flat, float(time),
                                  float(self.config.memory_s), self._pad, self._res,
                                  self._shape[1], float(x), float(y), float(radius)))


def _cells_of(xy: np.ndarray) -> np.ndarray:
    """``xy`` as the C-ordered ``(K, 2)`` float array the kernels take (no copy when it is)."""
    return np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)


def passerby_speed(movers: np.ndarray, est: Pose, robot_radius: float, stop_gap: float,
                   slow_gap: float, lane: float, v_max: float) -> float:
    """The highest forward speed (m/s) that keeps the robot clear of the mover cells ahead.

    A mover cell is *ahead* when it lies in front of the robot's centre (``est``) by more
    than half the robot's radius and within ``robot_radius + lane`` of its line of travel
    (someone may step in from the side; someone coming at the robot's side is left behind
    by driving on, not by stopping in their way). With
    ``gap`` the distance from the robot's edge to the nearest cell ahead, the speed is
    ``v_max`` beyond ``slow_gap``, falls linearly to 0 at ``stop_gap`` and is 0 within it.

    >>> cells = np.array([[3.0, 0.0]])
    >>> passerby_speed(cells, Pose(0.0, 0.0, 0.0), 0.27, 0.45, 1.5, 0.35, 0.4)
    0.4
    >>> round(passerby_speed(cells, Pose(2.0, 0.0, 0.0), 0.27, 0.45, 1.5, 0.35, 0.4), 3)
    0.107
    >>> passerby_speed(cells, Pose(2.0, 0.0, math.pi), 0.27, 0.45, 1.5, 0.35, 0.4)
    0.4
    """
    if movers.shape[0] == 0:
        return v_max
    nearest = mk.nearest_ahead(_cells_of(movers), float(est.x), float(est.y), math.cos(est.theta),
                               math.sin(est.theta), 0.5 * robot_radius, robot_radius + lane)
    if nearest == math.inf:
        return v_max
    gap = nearest - robot_radius
    if gap >= slow_gap:
        return v_max
    if gap <= stop_gap:
        return 0.0
    return v_max * (gap - stop_gap) / (slow_gap - stop_gap)


def mover_motion(xy: np.ndarray, moved_at: np.ndarray, time: float) -> tuple[np.ndarray,
                                                                           np.ndarray] | None:
    """Where the mover cells ``xy`` ``(K, 2)`` (m) are heading: a least-squares line through
    their positions against the times ``moved_at`` ``(K,)`` (s) something came into them (a
    walker's leading edge comes into new cells as it goes). Returns the position the line
    gives at ``time`` (m) and the velocity (m/s), or ``None`` for fewer than two distinct
    times (no motion to tell).

    >>> xy = np.array([[1.0, 0.0], [1.0, 0.1], [1.0, 0.2], [1.1, 0.2]])
    >>> p, v = mover_motion(xy, np.array([0.0, 0.1, 0.2, 0.2]), 0.3)
    >>> np.round(p, 2).tolist(), np.round(v, 2).tolist()
    ([1.07, 0.3], [0.27, 1.0])
    """
    if xy.shape[0] < 2:
        return None
    dt = moved_at - moved_at.mean()
    var = float(dt @ dt)
    if var < 1e-9:
        return None
    mean = xy.mean(axis=0)
    vel = (dt @ (xy - mean)) / var
    return mean + vel * (time - moved_at.mean()), vel


def crossing_ahead(position: np.ndarray, velocity: np.ndarray, est: Pose, robot_radius: float,
                   lane: float, reach: float, horizon_s: float) -> bool:
    """Whether a mover at ``position`` (m) walking at ``velocity`` (m/s) will cross the
    robot's way in front of its centre within ``horizon_s`` (s): its straight path enters
    the lane within ``robot_radius + lane`` (m) of the robot's line of travel, between the
    robot's centre and ``robot_radius + reach`` (m) ahead, while it walks towards that line
    (one who has crossed it and walks off is passing: drive on).

    >>> est = Pose(0.0, 0.0, 0.0)
    >>> crossing_ahead(np.array([0.6, -1.5]), np.array([0.0, 0.8]), est, 0.27, 0.35, 1.0, 2.0)
    True
    >>> crossing_ahead(np.array([0.6, 0.3]), np.array([0.0, 0.8]), est, 0.27, 0.35, 1.0, 2.0)
    False
    >>> crossing_ahead(np.array([0.6, -1.5]), np.array([0.8, 0.0]), est, 0.27, 0.35, 1.0, 2.0)
    False
    """
    c, s = math.cos(est.theta), math.sin(est.theta)
    dx, dy = position[0] - est.x, position[1] - est.y
    fx, fy = c * dx + s * dy, -s * dx + c * dy
    vx, vy = c * velocity[0] + s * velocity[1], -s * velocity[0] + c * velocity[1]
    if fy * vy >= 0.0:
        return False
    tau = np.linspace(0.0, horizon_s, 21)
    px, py = fx + vx * tau, fy + vy * tau
    inside = (px > 0.0) & (px < robot_radius + reach) & (np.abs(py) < robot_radius + lane)
    return bool(inside.any())


def standing_speed(cells: np.ndarray, est: Pose, robot_radius: float, decel: float,
                   walk_speed: float, latency_s: float, creep: float, v_max: float) -> float:
    """The highest forward speed (m/s) from which the robot stops before someone standing
    at ``cells`` ``(K, 2)`` (m; off-map returns beside or ahead of its centre) could walk
    into it: with ``gap`` the nearest cell's distance from the robot's edge, someone walking
    at ``walk_speed`` (m/s) closes it in ``gap / walk_speed`` s, of which ``latency_s`` go
    by before the robot can tell they walk; the rest the robot brakes at ``decel`` (m/s^2).
    Never below ``creep`` (a crawl whose side contact is no contact driven into).

    >>> cells = np.array([[0.1, -0.65]])
    >>> round(standing_speed(cells, Pose(0.0, 0.0, 0.0), 0.27, 0.5, 0.8, 0.2, 0.06, 0.4), 3)
    0.142
    >>> standing_speed(cells, Pose(0.0, 0.0, math.pi), 0.27, 0.5, 0.8, 0.2, 0.06, 0.4)
    0.4
    """
    if cells.shape[0] == 0:
        return v_max
    nearest = mk.nearest_in_front(_cells_of(cells), float(est.x), float(est.y), math.cos(est.theta),
                                  math.sin(est.theta))
    if nearest == math.inf:
        return v_max
    gap = nearest - robot_radius
    v = decel * max(gap / walk_speed - latency_s, 0.0)
    return min(v_max, max(v, creep))


def walker_speed(points: np.ndarray, est: Pose, robot_radius: float, decel: float,
                 walk_speed: float, latency_s: float, harmless: float, v_max: float) -> float:
    """The highest forward speed (m/s) from which the robot is all but stopped when someone
    at ``points`` ``(K, 2)`` (m; returns of someone walking,
    :attr:`core.oncoming.OncomingWatch.arrived`; those in front of its centre count) could
    have walked into it, whichever way they turn.

    With ``gap`` a point's distance from the robot's edge, someone walking at ``walk_speed``
    (m/s) closes it in ``gap / walk_speed`` s; the robot goes on for ``latency_s`` (s: the
    scan's age, the command's cycle, and the cycle before a contact, whose speed tells who
    made it) and brakes at ``decel`` (m/s^2) the rest. It need not stop: it may still move
    at a speed that carries the bumper on the point's side (:data:`core.contacts.BUMPER_BEARING`)
    towards them at ``harmless`` (m/s) at most -- ``harmless`` straight ahead, more beside
    (0.0485 m/s at the 72 deg bumpers for 0.015). Unlike :func:`standing_speed` nothing
    bounds the gap that counts: the cap is ``v_max`` wherever the braking leaves room.

    >>> points = np.array([[0.1, -0.9]])                   # 0.64 m off its right side
    >>> round(walker_speed(points, Pose(0.0, 0.0, 0.0), 0.27, 0.5, 1.0, 0.3, 0.015, 0.4), 3)
    0.168
    >>> points = np.array([[0.5, 0.0]])                     # 0.23 m ahead
    >>> walker_speed(points, Pose(0.0, 0.0, 0.0), 0.27, 0.5, 1.0, 0.3, 0.015, 0.4)
    0.015
    """
    if points.shape[0] == 0:
        return v_max
    c, s = math.cos(est.theta), math.sin(est.theta)
    dx, dy = points[:, 0] - est.x, points[:, 1] - est.y
    fx, fy = c * dx + s * dy, -s * dx + c * dy
    front = fx > 0.0
    if not front.any():
        return v_max
    fx, fy = fx[front], fy[front]
    gap = np.hypot(fx, fy) - robot_radius
    brake = decel * np.maximum(gap / walk_speed - latency_s, 0.0)
    # the front bumper nearest each point's bearing: the one a contact from there presses
    bearing = np.arctan2(fy, fx)
    bumper = _FRONT_BUMPERS[np.argmin(np.abs(bearing[:, None] - _FRONT_BUMPERS[None, :]), axis=1)]
    return min(v_max, float(np.min(np.maximum(brake, harmless / np.cos(bumper)))))
