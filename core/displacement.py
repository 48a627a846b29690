"""Displaced door points: where to aim when something that stays occupies a door point.

The thesis (3.4.5) may skip an occupied intermediate point, but not a *door point* (the point
on either side of a door, centred on it): skipping it would send the robot at the door from
the side, into the wall. It removes every edge of the point instead (rule a), which cuts the
way whenever the door is the only one. A door point's purpose is to line the robot up with its
door and to bring it through straight; that purpose is kept by any position on the door's
*axis* (the line through the door centre perpendicular to its wall, on which the door points
lie) from which the straight way to the door is free. :func:`displaced_point` finds the
nearest such position to the declared point:

- on the axis, on the point's side of the door, at least ``door_min`` (m) from the door
  centre (or ``front_min``, nearer, for a position in sight: a door point may be kept right
  in front of its door, out of the way of people walking along the wall) and
  at most ``max_shift`` (m) from the declared point;
- its clearance circle free: every occupied cell of the window (map and sensors) farther
  than ``clearance`` (m), measured to the cell's square as the navigator's occupancy check
  measures it (the navigator asks the whole clearance radius, half a cell more than that
  check: the displaced point is not found occupied itself, and it keeps its distance from
  what stands beside it, which may be someone);
- the straight way along the axis from it to the door centre free for the robot: every cell
  on it has a finite intrinsic cost (no obstacle within the robot's radius);
- in sight: no occupied cell lies between the robot and it, nor between the robot and any
  point of that straight way. The grid knows what was seen, not what is free: the far side
  of a crate in front of a door is empty in the grid because no beam reached it;
- reached by the navigation function: its cell and the robot's are joined by cells of finite
  cost (8-connected, as the wavefront).

Without such a position the door's approach itself is blocked and rule a stays the answer
-- unless the point is the one after the door and the robot is already through it
(:func:`past_door`): then the point's purpose is served, and skipping it (rule b.2) cannot
send the robot into the wall.
Pure functions on one window of :mod:`core.localgrid` and its intrinsic cost
(:func:`core.wavefront.intrinsic_cost`), vectorised over the candidate positions; the
navigator calls them only when a door point is found occupied, never per cycle. Units:
metres; arrays indexed ``[ix, iy]``.

Examples
--------
A door at (2.0, 5.0) in a horizontal wall, its room-side point at (2.0, 3.5); a box covers
the point, the way from the door down to 0.35 m above it is free:

>>> from core.interpoints import Door, Orientation
>>> from core.localgrid import Window
>>> from core.wavefront import intrinsic_cost
>>> occ = np.zeros((40, 80), dtype=bool)
>>> occ[:, 50] = True; occ[15:26, 50] = False          # the wall y = 5.0, a 1 m opening
>>> occ[17:24, 31:37] = True                            # the box: x 1.65..2.35, y 3.05..3.65
>>> win = Window(occ, occ & False, occ, (-0.05, -0.05), 0.1, (0, 0), 0.0)
>>> d = displaced_point(win, intrinsic_cost(occ, 0.1), (2.0, 6.5), (2.0, 3.5),
...                     Door(2.0, 5.0, Orientation.HORIZONTAL), clearance=0.32)
>>> round(d.x, 2), round(d.y, 2), round(d.shift, 2), d.toward_door
(2.0, 4.0, 0.5, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import label

from core.frames import LASER_ANGLES
from core.geometry import Pose, wrap_angle
from core.gridkernels import nearest_square_d2
from core.interpoints import Door, Orientation
from core.localgrid import Window

__all__ = ["Aim", "Displacement", "axis_positions", "beams_reach", "displaced_point", "in_sight",
           "in_view", "past_door", "square_distance", "vantage_point"]

_EIGHT = np.ones((3, 3), dtype=bool)
_RING = np.column_stack((np.cos(np.arange(12) * np.pi / 6), np.sin(np.arange(12) * np.pi / 6)))
"""Unit directions every 30 deg: the clearance circle of a vantage point, sampled."""


@dataclass(frozen=True, slots=True)
class Displacement:
    """Where to aim instead of an occupied door point.

    Attributes
    ----------
    x, y : float
        The position on the door's axis (m, map frame).
    shift : float
        Its distance from the declared point (m).
    toward_door : bool
        Whether it lies nearer the door than the declared point.
    seen : bool
        Whether it and its straight way to the door are in sight of the robot. False: a
        *provisional* position, free in the grid only because no beam has reached it yet
        (see :func:`displaced_point`'s ``unseen``); to be looked at before it is trusted.
    """

    x: float
    y: float
    shift: float
    toward_door: bool
    seen: bool = True


@dataclass(frozen=True, slots=True)
class Aim:
    """What the navigator aims at instead of an occupied door point.

    Attributes
    ----------
    point : int
        The occupied door point.
    x, y : float
        The displaced position on its door's axis (m).
    seen : bool
        Whether that position and its way to the door were in sight when chosen; False: a
        provisional position, to be looked at (:func:`in_view`) and judged again.
    vantage : tuple of float or None
        Where the robot goes first to look at a provisional position (:func:`vantage_point`),
        None once there (or when there was none): then it aims at the position itself.
    since : float
        When it was chosen (s, simulated): a provisional position not seen within a bounded
        time is given up.

    >>> Aim(43, 16.2, 7.5, False, (16.9, 7.2)).goal, Aim(43, 16.2, 7.5, True).goal
    ((16.9, 7.2), (16.2, 7.5))
    """

    point: int
    x: float
    y: float
    seen: bool
    vantage: tuple[float, float] | None = None
    since: float = 0.0

    @property
    def goal(self) -> tuple[float, float]:
        """Where to drive now (m): the vantage point while there is one, else the position."""
        return self.vantage if self.vantage is not None else (self.x, self.y)


def axis_positions(point_xy: tuple[float, float], door: Door, *, max_shift: float,
                   door_min: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions every ``step`` (m) on the door's axis, on the point's side of the door, from
    ``door_min`` (m) off the door centre outwards, within ``max_shift`` (m) of the point.

    Returns the positions ``(K, 2)`` (m), nearest the door first, and their distances (m)
    from the door centre along the axis. None (``K = 0``) when the point lies on the door line.

    >>> from core.interpoints import Door, Orientation
    >>> xy, t = axis_positions((2.0, 3.5), Door(2.0, 5.0, Orientation.HORIZONTAL),
    ...                        max_shift=0.3, door_min=0.6, step=0.1)
    >>> xy[:, 1].round(2).tolist(), t.round(2).tolist()
    ([3.8, 3.7, 3.6, 3.5, 3.4, 3.3, 3.2], [1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8])
    """
    horizontal = door.orientation is Orientation.HORIZONTAL
    # the axis: across the wall (y for a horizontal wall), towards the point's side
    off = (point_xy[1] - door.y) if horizontal else (point_xy[0] - door.x)
    if abs(off) < 1e-9:
        return np.zeros((0, 2)), np.zeros(0)
    side = np.sign(off)
    lateral = (point_xy[0] - door.x) if horizontal else (point_xy[1] - door.y)
    reach = np.sqrt(max(max_shift ** 2 - lateral ** 2, 0.0))   # |position - point| <= max_shift
    lo = max(door_min, abs(off) - reach)
    hi = abs(off) + reach
    if hi < lo:
        return np.zeros((0, 2)), np.zeros(0)
    t = lo + step * np.arange(int(np.floor((hi - lo) / step + 1e-9)) + 1)
    if horizontal:
        xy = np.column_stack((np.full(t.size, door.x), door.y + side * t))
    else:
        xy = np.column_stack((door.x + side * t, np.full(t.size, door.y)))
    return xy, t


def past_door(robot_xy: tuple[float, float], point_xy: tuple[float, float], door: Door,
              margin: float) -> bool:
    """Whether the robot is through the door on the point's side: its centre at least
    ``margin`` (m) beyond the door's centre line, on the side of the point.

    >>> from core.interpoints import Door, Orientation
    >>> door = Door(2.0, 5.0, Orientation.HORIZONTAL)
    >>> past_door((1.8, 4.5), (2.0, 3.5), door, 0.37), past_door((2.0, 4.8), (2.0, 3.5), door, 0.37)
    (True, False)
    """
    if door.orientation is Orientation.HORIZONTAL:
        robot, point = robot_xy[1] - door.y, point_xy[1] - door.y
    else:
        robot, point = robot_xy[0] - door.x, point_xy[0] - door.x
    return bool(robot * np.sign(point) >= margin)


def square_distance(layer: np.ndarray, window: Window, xy: np.ndarray) -> np.ndarray:
    """Distance (m) from each position ``(K, 2)`` to the square of the nearest ``True`` cell
    of ``layer`` (a window's layer), as :meth:`core.localgrid.Window.nearest_obstacle`
    measures it; ``inf`` where the layer is empty.

    >>> from core.localgrid import Window
    >>> occ = np.zeros((5, 5), dtype=bool); occ[4, 2] = True      # the cell centred (0.4, 0.2)
    >>> win = Window(occ, occ, occ, (-0.05, -0.05), 0.1, (0, 0), 0.0)
    >>> square_distance(occ, win, np.array([[0.0, 0.2], [0.4, 0.2]])).round(3).tolist()
    [0.35, 0.0]
    """
    c0, c1 = window.cell0
    return np.sqrt([nearest_square_d2(layer, c0, c1, window.resolution, float(x), float(y))
                    for x, y in xy]).reshape(len(xy))


def in_sight(window: Window, origin: tuple[float, float], xy: np.ndarray) -> np.ndarray:
    """Whether each position ``(K, 2)`` (m) is in sight from ``origin``: no occupied cell of
    the window lies on the straight line between them, sampled every half cell (the cell of
    the position itself not counted); False outside the window.

    >>> from core.localgrid import Window
    >>> occ = np.zeros((20, 5), dtype=bool); occ[10, 2] = True    # a post at (1.0, 0.2)
    >>> win = Window(occ, occ, occ, (-0.05, -0.05), 0.1, (0, 0), 0.0)
    >>> in_sight(win, (0.2, 0.2), np.array([[1.5, 0.2], [1.5, 0.4], [1.0, 0.2]])).tolist()
    [False, True, True]
    """
    res = window.resolution
    n, m = window.occ.shape
    o = np.asarray(origin, dtype=float)
    d = xy - o
    length = np.hypot(d[:, 0], d[:, 1])
    steps = 0.5 * res * np.arange(int(np.ceil(length.max(initial=0.0) / (0.5 * res))) + 1)
    px = o[0] + d[:, :1] / np.maximum(length[:, None], 1e-12) * steps[None, :]
    py = o[1] + d[:, 1:] / np.maximum(length[:, None], 1e-12) * steps[None, :]
    i = np.floor(px / res + 0.5).astype(np.int64) - window.cell0[0]
    j = np.floor(py / res + 0.5).astype(np.int64) - window.cell0[1]
    ti = np.floor(xy[:, 0] / res + 0.5).astype(np.int64) - window.cell0[0]
    tj = np.floor(xy[:, 1] / res + 0.5).astype(np.int64) - window.cell0[1]
    on = (steps[None, :] <= length[:, None]) & ~((i == ti[:, None]) & (j == tj[:, None]))
    inside = (i >= 0) & (i < n) & (j >= 0) & (j < m)
    hit = np.zeros(i.shape, dtype=bool)
    hit[inside] = window.occ[i[inside], j[inside]]
    target_inside = (ti >= 0) & (ti < n) & (tj >= 0) & (tj < m)
    return ~np.any(on & (hit | ~inside), axis=1) & target_inside


def _lane(door: Door, xy: np.ndarray, t: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The door's axis from its centre out to the farthest position of ``xy`` (``t``: their
    distances from the centre), every ``step`` (m): the points ``(L, 2)`` and their distances."""
    lane_t = np.arange(0.0, t[-1] + 1e-9, step)
    dx, dy = (xy[-1] - (door.x, door.y)) / t[-1]
    return np.column_stack((door.x + lane_t * dx, door.y + lane_t * dy)), lane_t


def displaced_point(window: Window, cost: np.ndarray, robot_xy: tuple[float, float],
                    point_xy: tuple[float, float], door: Door, *, clearance: float,
                    max_shift: float = 1.2, door_min: float = 0.6,
                    unseen: bool = False, scan: tuple[np.ndarray, Pose] | None = None,
                    front_min: float | None = None) -> Displacement | None:
    """The nearest position to the occupied door point ``point_xy`` on its door's axis that
    keeps the point's purpose (see the module doc), or None when there is none.

    Parameters
    ----------
    window : Window
        The local grid's window around the robot (its ``occ``: map and sensors).
    cost : ndarray
        The intrinsic cost of ``window.occ`` (``inf``: the robot would touch something).
    robot_xy : tuple of float
        The robot's estimated position (m).
    point_xy : tuple of float
        The declared door point (m).
    door : Door
        The door whose point it is.
    clearance : float
        The clearance circle (m) that must be free, measured to cell squares.
    max_shift : float
        Farthest distance (m) from the declared point.
    door_min : float
        Least distance (m) from the door centre along the axis.
    unseen : bool
        When no position is in sight, take the nearest one that meets every other condition
        (``seen=False``: free in the grid, which holds the map and what was seen, but hidden
        from the robot, typically beyond the very box that covers the point). It is a
        provisional aim: the robot drives towards it, which brings it into view, and looks
        again (:func:`in_view`). False: only positions in sight.
    scan : tuple of (ndarray, Pose), optional
        The last laser scan's ranges and the pose (map frame) it was taken at: in sight then
        also means seen free by it (:func:`beams_reach`); the grid forgets a box face the
        laser has turned away from, and a line across the forgotten face is no sight.
    front_min : float, optional
        A nearer least distance (m) from the door centre for positions *in sight* (the robot
        may stand right in front of the door, on either side). A provisional
        position stays ``door_min`` off: nearer the door, the grid's free cells behind a seen
        box face are most often the unseen rest of the box.

    Returns
    -------
    Displacement or None
        Of equally near positions the one nearer the door; a position in sight before any
        hidden one.

    Examples
    --------
    A box covers the point and reaches 0.1 m past it towards the door; the robot stands
    below the box, which hides the axis beyond it:

    >>> from core.interpoints import Door, Orientation
    >>> from core.localgrid import Window
    >>> from core.wavefront import intrinsic_cost
    >>> occ = np.zeros((40, 80), dtype=bool)
    >>> occ[:, 50] = True; occ[15:26, 50] = False          # the wall y = 5.0, a 1 m opening
    >>> occ[17:24, 32:37] = True                            # the box: x 1.65..2.35, y 3.15..3.65
    >>> win = Window(occ, occ & False, occ, (-0.05, -0.05), 0.1, (0, 0), 0.0)
    >>> args = (win, intrinsic_cost(occ, 0.1), (2.0, 1.5), (2.0, 3.5),
    ...         Door(2.0, 5.0, Orientation.HORIZONTAL))
    >>> displaced_point(*args, clearance=0.32) is None
    True
    >>> d = displaced_point(*args, clearance=0.32, unseen=True)
    >>> round(d.y, 2), d.toward_door, d.seen
    (4.0, True, False)
    """
    res = window.resolution
    near_min = door_min if front_min is None else min(door_min, front_min)
    xy, t = axis_positions(point_xy, door, max_shift=max_shift, door_min=near_min,
                           step=0.5 * res)
    if t.size == 0:
        return None
    n, m = cost.shape
    free = np.isfinite(cost)
    # the axis from the door centre out to the farthest candidate, every half cell
    lane_xy, lane_t = _lane(door, xy, t, 0.5 * res)
    li, lj = _cells(window, lane_xy)
    inside = (li >= 0) & (li < n) & (lj >= 0) & (lj < m)
    lane_free = np.zeros(lane_t.size, dtype=bool)
    lane_free[inside] = free[li[inside], lj[inside]]
    lane_seen = lane_free & in_sight(window, robot_xy, lane_xy)
    if scan is not None:
        lane_seen &= beams_reach(scan[0], scan[1], lane_xy)
    at = np.minimum(np.searchsorted(lane_t, t - 1e-9), lane_t.size - 1)
    # free (and in sight) from the door out to here
    seen_out = np.logical_and.accumulate(lane_seen)[at]  # seen free from the door out to here
    ok = np.logical_and.accumulate(lane_free)[at] if unseen else seen_out.copy()
    ok &= square_distance(window.occ, window, xy) > clearance
    ci, cj = _cells(window, xy)
    ok &= (ci >= 0) & (ci < n) & (cj >= 0) & (cj < m)
    ri = int(np.floor(robot_xy[0] / res + 0.5)) - window.cell0[0]
    rj = int(np.floor(robot_xy[1] / res + 0.5)) - window.cell0[1]
    if not (0 <= ri < n and 0 <= rj < m) or not free[ri, rj] or not ok.any():
        return None
    labels, _ = label(free, structure=_EIGHT)            # what the wavefront can join
    ok &= labels[np.clip(ci, 0, n - 1), np.clip(cj, 0, m - 1)] == labels[ri, rj]
    if not ok.any():
        return None
    seen = seen_out & in_sight(window, robot_xy, xy)
    if scan is not None:
        seen &= beams_reach(scan[0], scan[1], xy)
    ok &= seen | (t >= door_min - 1e-9)                  # in front of the door: only in sight
    if not ok.any():
        return None
    if unseen and (ok & seen).any():
        ok &= seen                                       # in sight before hidden
    shift = np.hypot(xy[:, 0] - point_xy[0], xy[:, 1] - point_xy[1])
    k = int(np.argmin(np.where(ok, shift, np.inf)))      # first minimum: nearer the door
    horizontal = door.orientation is Orientation.HORIZONTAL
    here = abs(point_xy[1] - door.y) if horizontal else abs(point_xy[0] - door.x)
    return Displacement(float(xy[k, 0]), float(xy[k, 1]), float(shift[k]),
                        bool(float(t[k]) < here), bool(seen[k]))


def in_view(window: Window, robot_xy: tuple[float, float], xy: tuple[float, float],
            door: Door, scan: tuple[np.ndarray, Pose] | None = None) -> bool:
    """Whether the position ``xy`` (m) on ``door``'s axis and the straight way along the axis
    from it to the door centre are in sight from ``robot_xy`` (:func:`in_sight`, every half
    cell) -- and seen free by the laser ``scan`` (ranges, pose in the map frame;
    :func:`beams_reach`) when one is given: a provisional displacement (``seen=False``) can
    be judged now.

    >>> from core.interpoints import Door, Orientation
    >>> from core.localgrid import Window
    >>> occ = np.zeros((40, 80), dtype=bool)
    >>> occ[:, 50] = True; occ[15:26, 50] = False          # the wall y = 5.0, a 1 m opening
    >>> occ[17:24, 32:37] = True                            # a box below the position
    >>> win = Window(occ, occ & False, occ, (-0.05, -0.05), 0.1, (0, 0), 0.0)
    >>> door = Door(2.0, 5.0, Orientation.HORIZONTAL)
    >>> in_view(win, (2.0, 1.5), (2.0, 4.0), door), in_view(win, (3.2, 3.6), (2.0, 4.0), door)
    (False, True)
    """
    p = np.array([xy], dtype=float)
    t = np.array([np.hypot(xy[0] - door.x, xy[1] - door.y)])
    if t[0] < 1e-9:
        return bool(in_sight(window, robot_xy, p)[0])
    lane_xy, _ = _lane(door, p, t, 0.5 * window.resolution)
    every = np.vstack((lane_xy, p))
    seen = in_sight(window, robot_xy, every)
    if scan is not None:
        seen &= beams_reach(scan[0], scan[1], every)
    return bool(seen.all())


def beams_reach(ranges: np.ndarray, pose: Pose, xy: np.ndarray) -> np.ndarray:
    """Whether the laser scan ``ranges`` (along :data:`core.frames.LASER_ANGLES`, ``inf``: no
    return) taken at ``pose`` (map frame) saw each
    position ``(K, 2)`` (m) free: it lies in the field of view and the beam nearest its
    bearing ends beyond it. What the grid holds is what was seen at some time; this is what
    the laser sees now.

    >>> from core.frames import LASER_ANGLES
    >>> from core.geometry import Pose
    >>> r = np.full(LASER_ANGLES.size, np.inf); r[180] = 1.0      # a return 1 m straight ahead
    >>> beams_reach(r, Pose(0.0, 0.0, 0.0), np.array([[0.5, 0.0], [2.0, 0.0], [1.0, 1.0],
    ...                                                [-1.0, 0.0]])).tolist()
    [True, False, True, False]
    """
    dx, dy = xy[:, 0] - pose.x, xy[:, 1] - pose.y
    bearing = wrap_angle(np.arctan2(dy, dx) - pose.theta)
    step = (LASER_ANGLES[-1] - LASER_ANGLES[0]) / (LASER_ANGLES.size - 1)
    k = np.rint((bearing - LASER_ANGLES[0]) / step).astype(np.int64)
    inside = (k >= 0) & (k < LASER_ANGLES.size)
    reach = np.zeros(len(xy), dtype=bool)
    reach[inside] = np.asarray(ranges)[k[inside]] >= np.hypot(dx, dy)[inside]
    return reach


def vantage_point(window: Window, cost: np.ndarray, robot_xy: tuple[float, float],
                  xy: tuple[float, float], door: Door, *, clearance: float,
                  reach: float = 2.5, side_margin: float = 0.3,
                  scan: tuple[np.ndarray, Pose] | None = None) -> tuple[float, float] | None:
    """Where to look from at the hidden position ``xy`` (m) on ``door``'s axis: a position
    in sight of the robot (known free: seen now) from which ``xy`` and its straight way to
    the door are in sight as far as the grid knows (what hides them now, typically the box
    on the door point, is in the grid by its seen face), with the least detour (distance
    from the robot plus distance on to ``xy``); None when there is none. With ``scan`` (the
    last laser scan's ranges and pose, map frame) "in sight of the robot" also means seen
    free by it (:func:`beams_reach`).

    A position hidden behind a box lies straight behind it, and the two ways round the box
    cost about the same: aimed at directly, the robot turns to and fro in front of the box.
    The vantage point lies to one side, in view of the axis beyond the box.

    Candidates, every other cell: a finite intrinsic cost (the robot does not touch
    anything there), its clearance circle free (every occupied cell farther than
    ``clearance``, m, to its square: the navigator checks a goal's circle as it comes) and
    wholly in sight of the robot (its centre and 12 points of its rim: not in the shadow of
    the box's seen face, where the grid is empty only because no beam reached it and where
    the rest of the box is), joined to the robot's cell (8-connected), within ``reach`` (m) of
    ``xy`` (the laser then sees it well) and not nearer than one cell to it, on ``xy``'s side
    of the door at least ``side_margin`` (m) off the door line. Vectorised over candidates
    and sight lines; run only when a provisional position is chosen.

    >>> from core.interpoints import Door, Orientation
    >>> from core.localgrid import Window
    >>> from core.wavefront import intrinsic_cost
    >>> occ = np.zeros((40, 80), dtype=bool)
    >>> occ[:, 50] = True; occ[15:26, 50] = False          # the wall y = 5.0, a 1 m opening
    >>> occ[17:24, 32] = True                               # the seen face of a box, y = 3.2
    >>> win = Window(occ, occ & False, occ, (-0.05, -0.05), 0.1, (0, 0), 0.0)
    >>> v = vantage_point(win, intrinsic_cost(occ, 0.1), (2.0, 1.5), (2.0, 4.0),
    ...                   Door(2.0, 5.0, Orientation.HORIZONTAL), clearance=0.32)
    >>> round(v[0], 2), round(v[1], 2)                  # beside the face's end, not behind it
    (1.4, 2.9)
    """
    res = window.resolution
    n, m = cost.shape
    free = np.isfinite(cost)
    ri = int(np.floor(robot_xy[0] / res + 0.5)) - window.cell0[0]
    rj = int(np.floor(robot_xy[1] / res + 0.5)) - window.cell0[1]
    if not (0 <= ri < n and 0 <= rj < m) or not free[ri, rj]:
        return None
    labels, _ = label(free, structure=_EIGHT)
    ii, jj = np.meshgrid(np.arange(ri % 2, n, 2), np.arange(rj % 2, m, 2), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    cx, cy = (ii + window.cell0[0]) * res, (jj + window.cell0[1]) * res
    d = np.hypot(cx - xy[0], cy - xy[1])
    horizontal = door.orientation is Orientation.HORIZONTAL
    side = np.sign((xy[1] - door.y) if horizontal else (xy[0] - door.x))
    across = ((cy - door.y) if horizontal else (cx - door.x)) * side
    ok = free[ii, jj] & (labels[ii, jj] == labels[ri, rj]) & (d <= reach) & (d > res) & \
        (across >= side_margin)
    if not ok.any():
        return None
    cx, cy, d = cx[ok], cy[ok], d[ok]
    here = np.column_stack((cx, cy))
    roomy = square_distance(window.occ, window, here) > clearance
    cx, cy, d, here = cx[roomy], cy[roomy], d[roomy], here[roomy]
    # the whole clearance circle in sight: what is unseen of the box lies in its seen face's
    # shadow, and a circle out of the shadow keeps clear of it
    ring = here[:, None, :] + clearance * _RING[None, :, :]
    ring = np.concatenate((here[:, None, :], ring), axis=1).reshape(-1, 2)
    known = _lines_clear(window, np.broadcast_to(np.asarray(robot_xy, dtype=float), ring.shape),
                         ring)
    if scan is not None:
        known &= beams_reach(scan[0], scan[1], ring)
    known = known.reshape(here.shape[0], -1).all(axis=1)
    cx, cy, d = cx[known], cy[known], d[known]
    if cx.size == 0:
        return None
    p = np.array([xy], dtype=float)
    t = np.array([np.hypot(xy[0] - door.x, xy[1] - door.y)])
    targets = np.vstack((_lane(door, p, t, 0.5 * res)[0], p)) if t[0] > 1e-9 else p
    k, q = cx.size, targets.shape[0]
    seen = _lines_clear(window, np.repeat(np.column_stack((cx, cy)), q, axis=0),
                        np.tile(targets, (k, 1))).reshape(k, q).all(axis=1)
    if not seen.any():
        return None
    detour = np.hypot(cx - robot_xy[0], cy - robot_xy[1]) + d
    best = int(np.argmin(np.where(seen, detour, np.inf)))
    return float(cx[best]), float(cy[best])


def _lines_clear(window: Window, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether no occupied cell of the window lies on each straight line from ``a[k]`` to
    ``b[k]`` (m), sampled every half cell, the cells of both ends not counted; False when a
    sample leaves the window. :func:`in_sight` for many origins."""
    res = window.resolution
    n, m = window.occ.shape
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    steps = 0.5 * res * np.arange(int(np.ceil(length.max(initial=0.0) / (0.5 * res))) + 1)
    u = d / np.maximum(length[:, None], 1e-12)
    i = np.floor((a[:, :1] + u[:, :1] * steps) / res + 0.5).astype(np.int64) - window.cell0[0]
    j = np.floor((a[:, 1:] + u[:, 1:] * steps) / res + 0.5).astype(np.int64) - window.cell0[1]
    ai, aj = _cells(window, a)
    bi, bj = _cells(window, b)
    on = (steps[None, :] <= length[:, None]) & ~((i == bi[:, None]) & (j == bj[:, None])) & \
        ~((i == ai[:, None]) & (j == aj[:, None]))
    inside = (i >= 0) & (i < n) & (j >= 0) & (j < m)
    hit = np.zeros(i.shape, dtype=bool)
    hit[inside] = window.occ[i[inside], j[inside]]
    return ~np.any(on & (hit | ~inside), axis=1)


def _cells(window: Window, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The window indices of the cells holding the positions ``(K, 2)`` (m); may lie outside."""
    res = window.resolution
    return (np.floor(xy[:, 0] / res + 0.5).astype(np.int64) - window.cell0[0],
            np.floor(xy[:, 1] / res + 0.5).astype(np.int64) - window.cell0[1])
