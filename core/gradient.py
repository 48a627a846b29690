"""Konolige's gradient method ("A gradient method for realtime robot control", IROS 2000).

Every 100 ms cycle, on the robot-centred window of :mod:`core.localgrid`:

1. **Intrinsic cost** of each cell from its distance ``d`` to the nearest obstacle: infinite
   when ``d < robot_radius`` (the robot would touch it), falling smoothly to zero at
   ``safe_distance``: ``cost = cost_scale * ((safe - d) / (safe - radius)) ** cost_exponent``.
2. **Navigation function** ``N``: the cheapest cost of a path from each cell to the goal cell,
   over the 8-connected grid, where a step of length ``L`` between cells ``a`` and ``b`` costs
   ``L * (1 + (cost[a] + cost[b]) / 2)`` -- path length plus intrinsic cost along the way. It
   is a wavefront from the goal (Dijkstra over a cached grid graph; only the weights change).
3. **Gradient**: the robot descends ``N``. By default it heads for the farthest point of the
   descent path (the predecessors of the wavefront) within ``lookahead`` that a straight line
   reaches without more risk (``steering="path"``); ``steering="gradient"`` uses ``-grad N``
   interpolated at its position, which on an 8-connected grid points in 22.5 deg sectors. A
   heading controller turns the direction into a :class:`core.frames.VelocityCommand`: on the
   spot when far off, slower near obstacles, stopped without a path.

A goal outside the window is replaced by the point where the line towards it leaves the
window (``goal_margin`` inside the border). Units: metres, radians, seconds; arrays are
indexed ``[ix, iy]`` like :class:`core.localgrid.Window`.

Examples
--------
>>> occ = np.zeros((30, 30), dtype=bool)
>>> occ[15, 5:25] = True                                    # a wall across the middle
>>> cost = intrinsic_cost(occ, 0.1)
>>> bool(np.isinf(cost[15, 10])), float(cost[2, 10])        # on the wall; far from it
(True, 0.0)
>>> field = navigation_function(cost, (5, 15), resolution=0.1)
>>> bool(field[25, 15] > 2.0)                               # around the wall, not through it
True
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from core.frames import STOP, VelocityCommand
from core.geometry import Pose, wrap_angle
from core.localgrid import LocalGrid, Window

_SQRT2 = math.sqrt(2.0)
_OFFSETS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
_STEP = np.array([math.hypot(di, dj) for di, dj in _OFFSETS])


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
    approach_radius, approach_speed, k_approach : float
        Exact approach: within ``approach_radius`` (m) of the goal drive straight at it at most
        ``approach_speed`` (m/s), ``k_approach`` (1/s) times the remaining distance.
    position_tolerance, heading_tolerance : float
        Exact approach: the goal is reached within this distance (m), then the robot turns to
        the final heading within this angle (rad).
    """

    robot_radius: float = 0.27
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
    approach_radius: float = 0.5
    approach_speed: float = 0.1
    k_approach: float = 0.8
    position_tolerance: float = 0.02
    heading_tolerance: float = math.radians(1.0)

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


# --------------------------------------------------------------------------- intrinsic cost
def obstacle_distance(occ: np.ndarray, resolution: float, margin: float = 0.0) -> np.ndarray:
    """Distance (m) from each cell centre to the nearest occupied cell centre, less ``margin``.

    The Euclidean distance transform (floored at 0 after the margin); occupied cells are 0,
    and all cells are ``inf`` when nothing is occupied. An obstacle may lie anywhere in its
    cell: a ``margin`` of half a cell makes the distance a lower bound along the axes.

    >>> occ = np.zeros((1, 7), dtype=bool); occ[0, 0] = True
    >>> obstacle_distance(occ, 0.1).round(3).tolist()
    [[0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]]
    """
    occ = np.asarray(occ, dtype=bool)
    if not occ.any():
        return np.full(occ.shape, np.inf)
    d = distance_transform_edt(~occ)
    d *= resolution
    if margin:
        d -= margin
        np.maximum(d, 0.0, out=d)
    return d


def cost_from_distance(dist: np.ndarray, config: GradientConfig | None = None) -> np.ndarray:
    """The intrinsic cost of cells at obstacle distance ``dist`` (m).

    ``inf`` below ``robot_radius``, ``cost_scale`` at it, falling as a power to 0 at
    ``safe_distance`` and beyond.

    >>> cost_from_distance(np.array([0.1, 0.27, 0.485, 0.7, 3.0])).round(3).tolist()
    [inf, 4.0, 1.0, 0.0, 0.0]
    """
    cfg = config or GradientConfig()
    r, s = cfg.robot_radius, cfg.safe_distance
    x = np.clip((s - np.asarray(dist, dtype=float)) / (s - r), 0.0, None)
    cost = cfg.cost_scale * x ** cfg.cost_exponent
    cost[np.asarray(dist) < r] = np.inf
    return cost


def intrinsic_cost(occ: np.ndarray, cell: float,
                   config: GradientConfig | None = None) -> np.ndarray:
    """Intrinsic cost of each cell of the occupancy ``occ`` with cells of side ``cell`` (m).

    ``cost_from_distance(obstacle_distance(occ, cell, config.distance_margin), config)``.
    """
    cfg = config or GradientConfig()
    return cost_from_distance(obstacle_distance(occ, cell, cfg.distance_margin), cfg)


# --------------------------------------------------------------------------- navigation function
class GridGraph:
    """The 8-connected graph of an ``(n, m)`` grid as a CSR matrix whose structure is built once.

    Node ``i * m + j`` is cell ``(i, j)``; every node has 8 edge slots in the order of
    ``_OFFSETS``; slots leaving the grid point at the node itself with infinite weight (no
    edge). :meth:`navigation_function` rewrites only the weights in place.
    """

    def __init__(self, shape: tuple[int, int]) -> None:
        n, m = shape
        self.shape = (n, m)
        node = np.arange(n * m, dtype=np.int32).reshape(n, m)
        indices = np.repeat(node[:, :, None], 8, axis=2)
        self._slices = []
        for d, (di, dj) in enumerate(_OFFSETS):
            src = (slice(max(0, -di), n - max(0, di)), slice(max(0, -dj), m - max(0, dj)))
            dst = (slice(max(0, di), n - max(0, -di)), slice(max(0, dj), m - max(0, -dj)))
            indices[src + (d,)] = node[dst]
            self._slices.append((src, dst, d))
        data = np.full(n * m * 8, np.inf)
        indptr = np.arange(0, 8 * n * m + 1, 8, dtype=np.int32)
        self.matrix = csr_matrix((data, indices.ravel(), indptr), shape=(n * m, n * m))
        self._data = self.matrix.data.reshape(n, m, 8)
        if not np.shares_memory(self._data, self.matrix.data):
            raise RuntimeError("GridGraph: the CSR data array was copied")  # pragma: no cover
        self._planes = np.full((8, n, m), np.inf)      # weights per direction, contiguous

    def set_weights(self, cost: np.ndarray, resolution: float) -> None:
        """Edge weights ``L * resolution * (1 + (cost[a] + cost[b]) / 2)`` from the cell costs."""
        half = 0.5 + 0.5 * np.asarray(cost, dtype=float)
        for (src, dst, d), step in zip(self._slices, _STEP, strict=True):
            out = self._planes[d][src]
            np.add(half[src], half[dst], out=out)
            out *= step * resolution
        self._data[...] = self._planes.transpose(1, 2, 0)

    def distances(self, source: int, limit: float = np.inf, return_predecessors: bool = False):
        """Cheapest path costs from node ``source`` to every node, ``(n, m)``; ``inf``: none.

        With a finite ``limit`` only costs up to it are computed (those beyond read ``inf``).
        With ``return_predecessors`` also the ``(n, m)`` predecessor of every node on its
        cheapest path from the source (the graph is symmetric: the next node towards it).
        """
        if return_predecessors:
            dist, pred = dijkstra(self.matrix, directed=True, indices=source, limit=limit,
                                  return_predecessors=True)
            return dist.reshape(self.shape), pred.reshape(self.shape)
        dist = dijkstra(self.matrix, directed=True, indices=source, limit=limit)
        return dist.reshape(self.shape)


@functools.lru_cache(maxsize=8)
def grid_graph(shape: tuple[int, int]) -> GridGraph:
    """The cached :class:`GridGraph` of a grid shape (one structure per window size)."""
    return GridGraph(tuple(int(s) for s in shape))


def navigation_function(cost: np.ndarray, goal_cell: tuple[int, int],
                        resolution: float = 1.0, limit: float = math.inf,
                        return_predecessors: bool = False):
    """The wavefront from ``goal_cell``: cheapest path cost from every cell to the goal.

    Parameters
    ----------
    cost : np.ndarray
        ``(n, m)`` intrinsic costs (``inf`` = forbidden), see :func:`intrinsic_cost`.
    goal_cell : tuple[int, int]
        The goal's cell index.
    resolution : float
        Cell side (m); the result is in metres of free-space path.
    limit : float
        Stop the wavefront at this cost: cells beyond it read ``inf`` (faster).
    return_predecessors : bool
        Also return, for every cell, the next cell on its cheapest way to the goal.

    Returns
    -------
    np.ndarray
        ``(n, m)`` float array, 0 at the goal, ``inf`` where the goal cannot be reached (and
        everywhere but the goal when the goal cell itself is forbidden).
    np.ndarray, optional
        ``(n, m)`` int array of flat cell indices (``i * m + j``) of the next cell towards the
        goal; negative at the goal and where there is none.

    Examples
    --------
    >>> navigation_function(np.zeros((3, 4)), (0, 0)).round(3).tolist()[2]
    [2.0, 2.414, 2.828, 3.828]
    """
    cost = np.asarray(cost, dtype=float)
    gi, gj = int(goal_cell[0]), int(goal_cell[1])
    n, m = cost.shape
    if not (0 <= gi < n and 0 <= gj < m):
        raise ValueError(f"goal cell {goal_cell} outside the {n}x{m} grid")
    graph = grid_graph(cost.shape)
    graph.set_weights(cost, resolution)
    return graph.distances(gi * m + gj, limit, return_predecessors)


# --------------------------------------------------------------------------- gradient
def _cell_gradient(f: np.ndarray, i: int, j: int) -> tuple[float, float]:
    """Finite-difference gradient of ``f`` at cell ``(i, j)`` (per cell), one-sided at infs."""
    n, m = f.shape
    c = f[i, j]
    out = []
    for lo, hi in (((i - 1, j), (i + 1, j)), ((i, j - 1), (i, j + 1))):
        a = f[lo] if lo[0] >= 0 and lo[1] >= 0 else math.inf
        b = f[hi] if hi[0] < n and hi[1] < m else math.inf
        fa, fb = math.isfinite(a), math.isfinite(b)
        if fa and fb:
            out.append(0.5 * (b - a))
        elif fb:
            out.append(min(b - c, 0.0))
        elif fa:
            out.append(max(c - a, 0.0))
        else:
            out.append(0.0)
    return out[0], out[1]


def descent_direction(f: np.ndarray, u: float, v: float) -> tuple[float, float] | None:
    """Unit vector of ``-grad f`` at continuous cell coordinates ``(u, v)`` (centres at integers).

    The gradients of the four surrounding cells are blended bilinearly (cells where ``f`` is
    infinite take no part). Where they cancel, the step to the cheapest of the 8 neighbours of
    the nearest cell is used. ``None`` when no neighbour is cheaper (the goal, or no path).

    >>> f = np.add.outer(np.arange(5.0), np.zeros(5))         # rises along +x
    >>> [round(c, 6) + 0.0 for c in descent_direction(f, 2.3, 2.0)]
    [-1.0, 0.0]
    """
    n, m = f.shape
    i0, j0 = math.floor(u), math.floor(v)
    fu, fv = u - i0, v - j0
    gx = gy = wsum = 0.0
    for di, dj, w in ((0, 0, (1 - fu) * (1 - fv)), (1, 0, fu * (1 - fv)),
                      (0, 1, (1 - fu) * fv), (1, 1, fu * fv)):
        i, j = i0 + di, j0 + dj
        if w <= 0.0 or not (0 <= i < n and 0 <= j < m) or not math.isfinite(f[i, j]):
            continue
        a, b = _cell_gradient(f, i, j)
        gx += w * a
        gy += w * b
        wsum += w
    norm = math.hypot(gx, gy)
    if wsum > 0.0 and norm > 1e-9 * wsum:
        return (float(-gx / norm), float(-gy / norm))
    i, j = min(max(round(u), 0), n - 1), min(max(round(v), 0), m - 1)
    best, arg = f[i, j], None
    for di, dj in _OFFSETS:
        a, b = i + di, j + dj
        if 0 <= a < n and 0 <= b < m and f[a, b] < best - 1e-12:
            best, arg = f[a, b], (di, dj)
    if arg is None:
        return None
    s = math.hypot(*arg)
    return (arg[0] / s, arg[1] / s)


def descent_path(pred: np.ndarray, start: tuple[int, int], max_steps: int = 100_000) -> np.ndarray:
    """The cells ``(K, 2)`` of the cheapest way from ``start`` to the goal, both included.

    Follows the predecessors of :func:`navigation_function` (``return_predecessors=True``):
    the path the robot takes by descending the navigation function. Stops after
    ``max_steps`` steps; a start without a way gives just ``[start]``.

    >>> f, pred = navigation_function(np.zeros((4, 3)), (0, 0), return_predecessors=True)
    >>> descent_path(pred, (3, 2)).tolist()
    [[3, 2], [2, 1], [1, 0], [0, 0]]
    """
    m = pred.shape[1]
    flat = pred.ravel()
    p = int(start[0]) * m + int(start[1])
    cells = [p]
    for _ in range(max_steps):
        p = int(flat[p])
        if p < 0:
            break
        cells.append(p)
    a = np.array(cells, dtype=np.int64)
    return np.column_stack((a // m, a % m))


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
    k = path.shape[0] - 1
    if k < 1:
        return 0
    n, m = cost.shape
    ends = path[1:].astype(float)
    span = np.hypot(ends[:, 0] - start[0], ends[:, 1] - start[1]).max()
    t = np.linspace(0.0, 1.0, int(math.ceil(2.0 * span)) + 2)
    su = start[0] + t[None, :] * (ends[:, 0:1] - start[0])
    sv = start[1] + t[None, :] * (ends[:, 1:2] - start[1])
    ii = np.clip(np.rint(su).astype(np.int64), 0, n - 1)
    jj = np.clip(np.rint(sv).astype(np.int64), 0, m - 1)
    seg = cost[ii, jj].max(axis=1)
    way = np.maximum.accumulate(cost[path[:, 0], path[:, 1]])[1:]
    ok = np.isfinite(seg) & (seg <= way + 1e-9)
    hits = np.flatnonzero(ok)
    return int(hits[-1]) + 1 if hits.size else 0


# --------------------------------------------------------------------------- commands
def _clearance(win: Window, x: float, y: float, reach: float) -> float:
    """Distance (m) from ``(x, y)`` to the nearest occupied cell centre within ``reach`` (m) of
    it (looked for in a square patch), ``inf`` when there is none that close."""
    n, m = win.occ.shape
    u, v = win.to_cell(x, y)
    k = int(math.ceil(reach / win.resolution))
    i0, j0 = max(round(u) - k, 0), max(round(v) - k, 0)
    ii, jj = np.nonzero(win.occ[i0:round(u) + k + 1, j0:round(v) + k + 1])
    if ii.size == 0:
        return math.inf
    d2 = ((ii + i0 - u) ** 2 + (jj + j0 - v) ** 2).min()
    d = math.sqrt(float(d2)) * win.resolution
    return d if d <= reach else math.inf


def clearance_speed(clearance: float, config: GradientConfig | None = None) -> float:
    """Allowed speed (m/s) at ``clearance`` (m) from the nearest obstacle.

    0 inside the robot radius, ``v_min`` at it, rising linearly to ``v_max`` at
    ``slow_distance``.

    >>> [round(clearance_speed(c), 3) for c in (0.2, 0.27, 0.635, 2.0)]
    [0.0, 0.05, 0.225, 0.4]
    """
    cfg = config or GradientConfig()
    if not clearance >= cfg.robot_radius:
        return 0.0
    f = min(max((clearance - cfg.robot_radius) / (cfg.slow_distance - cfg.robot_radius), 0.0), 1.0)
    return cfg.v_min + (cfg.v_max - cfg.v_min) * f


def _turn_to(err: float, cfg: GradientConfig) -> VelocityCommand:
    """Turn on the spot towards a heading error ``err`` (rad), at ``w_min .. w_max``."""
    w = math.copysign(min(cfg.w_max, max(cfg.w_min, cfg.k_heading * abs(err))), err)
    return VelocityCommand(0.0, w)


def heading_command(direction: float, theta: float, speed: float,
                    config: GradientConfig | None = None) -> VelocityCommand:
    """Steer heading ``theta`` towards world angle ``direction`` (rad), at most ``speed`` (m/s).

    Beyond ``turn_in_place`` of heading error the robot turns on the spot; below it the speed
    falls linearly with the error and the turn rate is ``k_heading`` times it.

    >>> heading_command(math.pi / 2, 0.0, 0.4).v, heading_command(0.1, 0.0, 0.4).v > 0.3
    (0.0, True)
    """
    cfg = config or GradientConfig()
    e = wrap_angle(direction - theta)
    if abs(e) > cfg.turn_in_place:
        return _turn_to(e, cfg)
    w = max(-cfg.w_max, min(cfg.w_max, cfg.k_heading * e))
    return VelocityCommand(speed * (1.0 - abs(e) / cfg.turn_in_place), w)


# --------------------------------------------------------------------------- planner
@dataclass(frozen=True, eq=False)
class GradientResult:
    """What one gradient step found.

    Attributes
    ----------
    command : VelocityCommand
        What to send to the robot this cycle (``STOP`` without a path).
    path_exists : bool
        The robot's cell has a finite navigation cost: there is a free way to the goal.
    cost_at_robot : float
        The navigation function at the robot's cell (m of free-space path; ``inf`` = none).
    direction : float | None
        World heading (rad) of the descent direction at the robot, ``None`` without one.
    clearance : float
        Distance (m) from the robot to the nearest occupied cell centre (less
        ``distance_margin``); ``inf`` when none lies within ``slow_distance + 0.5`` m.
    goal_xy : tuple[float, float]
        The goal used: the given one, or its clipped stand-in when it lies outside the window.
    goal_clipped : bool
        The given goal was outside the window.
    goal_blocked : bool
        The goal's own cell is forbidden (within the robot radius of an obstacle); the way
        then leads to the nearest free cell within ``goal_search`` (``goal_xy``), if any.
    arrived : bool
        Exact approach only: within ``position_tolerance`` and turned to the final heading.
    reused : bool
        The navigation function of the previous cycle was reused (nothing changed).
    field_limit : float
        The wavefront was stopped at this cost (``inf``: computed everywhere).
    path : np.ndarray
        ``(K, 2)`` world points (m, cell centres) of the descent path from the robot's cell to
        the goal cell; empty without a path. What the thesis' figures draw.
    window : Window
        The window planned on.
    field : np.ndarray
        The navigation function over the window (read-only), exact up to ``field_limit``;
        cells costlier than that read ``inf``.
    cost : np.ndarray
        The intrinsic cost over the window (read-only).
    """

    command: VelocityCommand
    path_exists: bool
    cost_at_robot: float
    direction: float | None
    clearance: float
    goal_xy: tuple[float, float]
    goal_clipped: bool
    goal_blocked: bool
    arrived: bool
    reused: bool
    field_limit: float
    path: np.ndarray = dataclasses.field(repr=False)
    window: Window = dataclasses.field(repr=False)
    field: np.ndarray = dataclasses.field(repr=False)
    cost: np.ndarray = dataclasses.field(repr=False)


class GradientPlanner:
    """The gradient method, one call per cycle.

    Keeps the last navigation function and reuses it while the window (its cells and its
    occupancy) and the goal cell stay the same, and bounds the next wavefront by the last cost
    at the robot (checked: the answer is the unbounded one). The only history that changes an
    answer is the commitment to last cycle's way (``GradientConfig.commitment``; 0: every
    answer depends on its arguments alone). Same calls, same answers, bit for bit.

    Examples
    --------
    >>> from core.world import parse_world
    >>> world = parse_world("width 6000\\nheight 6000\\n0 0 6000 0\\n0 6000 6000 6000")
    >>> grid = LocalGrid(world)
    >>> res = GradientPlanner().update(grid, Pose(1.0, 3.0, 0.0), (4.0, 3.0))
    >>> res.path_exists, round(res.cost_at_robot, 1), round(res.command.v, 3)
    (True, 3.0, 0.4)
    """

    def __init__(self, config: GradientConfig | None = None) -> None:
        self.config = config or GradientConfig()
        self._cache: tuple | None = None
        self._hint: tuple | None = None        # (goal given, last cost at the robot)
        self._kept: tuple | None = None        # (goal given, last path in world lattice cells)

    # .................................................................... fields
    def _costs(self, win: Window):
        """(distance, cost, same) of a window; reused when cells and occupancy are unchanged."""
        c = self._cache
        if c is not None and c[0] == win.cell0 and c[1].shape == win.occ.shape and \
                np.array_equal(c[1], win.occ):
            return c[2], c[3], True
        dist = obstacle_distance(win.occ, win.resolution, self.config.distance_margin)
        cost = cost_from_distance(dist, self.config)
        dist.setflags(write=False)
        cost.setflags(write=False)
        return dist, cost, False

    def _goal(self, win: Window, pose: Pose, goal_xy, cost: np.ndarray):
        """The goal cell and point used, whether clipped, whether the goal itself is forbidden.

        A goal (or its clipped stand-in) on a forbidden cell is replaced by the nearest free
        cell within ``goal_search``: someone standing on a waypoint should not hide the way
        to it (the navigator's clearance circle tells that the point is occupied).
        """
        cfg = self.config
        n, m = win.occ.shape
        res = win.resolution
        gu, gv = win.to_cell(*goal_xy)
        ru, rv = win.to_cell(pose.x, pose.y)
        margin = cfg.goal_margin / res
        lo_u, hi_u = margin, n - 1 - margin
        lo_v, hi_v = margin, m - 1 - margin
        clipped = not (lo_u <= gu <= hi_u and lo_v <= gv <= hi_v)
        gx, gy = goal_xy
        if clipped:
            t = 1.0
            for r0, g, lo, hi in ((ru, gu, lo_u, hi_u), (rv, gv, lo_v, hi_v)):
                if g > hi and g != r0:
                    t = min(t, (hi - r0) / (g - r0))
                elif g < lo and g != r0:
                    t = min(t, (lo - r0) / (g - r0))
            t = max(t, 0.0)
            gu, gv = ru + t * (gu - ru), rv + t * (gv - rv)
            gx, gy = win.centre(gu, gv)
        cell = (min(max(round(gu), 0), n - 1), min(max(round(gv), 0), m - 1))
        forbidden = not math.isfinite(cost[cell])
        if forbidden:
            k = int(math.ceil(cfg.goal_search / res))
            i0, j0 = max(cell[0] - k, 0), max(cell[1] - k, 0)
            patch = cost[i0:cell[0] + k + 1, j0:cell[1] + k + 1]
            ii, jj = np.nonzero(np.isfinite(patch))
            if ii.size:
                to_goal = np.hypot(ii + i0 - gu, jj + j0 - gv)
                to_robot = np.hypot(ii + i0 - ru, jj + j0 - rv)
                # nearest to the goal, on the robot's side of it among near equals
                pick = int(np.argmin(to_goal + 0.1 * to_robot))   # first minimum: deterministic
                if to_goal[pick] <= cfg.goal_search / res:
                    cell = (int(ii[pick] + i0), int(jj[pick] + j0))
                    gx, gy = win.centre(*cell)
        blocked = not math.isfinite(cost[cell]) if clipped else forbidden
        return cell, (gx, gy), clipped, blocked

    # .................................................................... update
    def update(self, grid: LocalGrid | Window, pose: Pose, goal_xy: tuple[float, float], *,
               exact: bool = False, final_heading: float | None = None) -> GradientResult:
        """One gradient step: the command that moves the robot at ``pose`` towards ``goal_xy``.

        Parameters
        ----------
        grid : LocalGrid or Window
            A local grid (its window around ``pose`` at its current time is cut) or a window.
        pose : Pose
            The robot's pose estimate (map frame).
        goal_xy : tuple[float, float]
            The next waypoint (m).
        exact : bool
            Final exact approach: slow down, drive straight at the goal within
            ``approach_radius``, stop within ``position_tolerance``, then turn to
            ``final_heading`` (if given); ``arrived`` says when done.
        final_heading : float, optional
            Heading (rad) to end with in the exact approach.
        """
        cfg = self.config
        win = grid.window((pose.x, pose.y), grid.time) if isinstance(grid, LocalGrid) else grid
        n, m = win.occ.shape
        ru, rv = win.to_cell(pose.x, pose.y)
        ri, rj = round(ru), round(rv)
        if not (0 <= ri < n and 0 <= rj < m):
            raise ValueError(f"the robot at ({pose.x:.2f}, {pose.y:.2f}) is outside the window")
        dist, cost, same = self._costs(win)
        goal_cell, goal_used, clipped, blocked = self._goal(win, pose, goal_xy, cost)
        # The wavefront only needs to reach a little past the robot: bound it by last cycle's
        # cost at the robot (same goal) and check the bound afterwards. The cells the gradient
        # reads lie within two steps of the robot's cell, so their values are exact whenever
        # cost_at_robot + 2 steps <= limit; otherwise the whole field is computed.
        step = _SQRT2 * win.resolution * (1.0 + cfg.cost_scale)
        goal_key = (float(goal_xy[0]), float(goal_xy[1]))

        def enough(f, lim):
            return lim == math.inf or (math.isfinite(f[ri, rj]) and f[ri, rj] + 2 * step <= lim)

        reused = same and self._cache[4] == goal_cell and enough(self._cache[5], self._cache[6])
        if reused:
            fld, limit, pred = self._cache[5], self._cache[6], self._cache[7]
        else:
            limit = math.inf
            if self._hint is not None and self._hint[0] == goal_key and \
                    math.isfinite(self._hint[1]):
                limit = 1.25 * self._hint[1] + 1.0 + 2 * step
            fld, pred = navigation_function(cost, goal_cell, win.resolution, limit, True)
            if not enough(fld, limit):
                limit = math.inf
                fld, pred = navigation_function(cost, goal_cell, win.resolution, limit, True)
            fld.setflags(write=False)
            pred.setflags(write=False)
        self._cache = (win.cell0, win.occ, dist, cost, goal_cell, fld, limit, pred)
        self._hint = (goal_key, float(fld[ri, rj]))
        clearance = _clearance(win, pose.x, pose.y, max(cfg.slow_distance, cfg.safe_distance) + 0.5)
        clearance = max(clearance - cfg.distance_margin, 0.0)
        at_robot = float(fld[ri, rj])
        exists = math.isfinite(at_robot) and math.isfinite(cost[goal_cell])
        cells = descent_path(pred, (ri, rj), 4 * (n + m)) if exists else np.zeros((0, 2), int)
        if exists:
            cells = self._commit(win, cost, fld, pred, cells, (ru, rv), goal_key)
        else:
            self._kept = None
        path = np.column_stack(((win.cell0[0] + cells[:, 0]) * win.resolution,
                                (win.cell0[1] + cells[:, 1]) * win.resolution))
        path.setflags(write=False)

        def result(cmd, direction=None, arrived=False):
            return GradientResult(cmd, exists, at_robot if exists else math.inf, direction,
                                  clearance, goal_used, clipped, blocked, arrived, reused,
                                  limit, path, win, fld, cost)

        if not exists:
            return result(STOP)
        # The robot's cell is free, so the descent leads away from what is too close: creep.
        speed = max(clearance_speed(clearance, cfg), cfg.v_min)
        dgx, dgy = goal_xy[0] - pose.x, goal_xy[1] - pose.y
        d_goal = math.hypot(dgx, dgy)
        if exact and not clipped and not blocked:
            if d_goal <= cfg.position_tolerance:
                if final_heading is None:
                    return result(STOP, None, True)
                err = wrap_angle(final_heading - pose.theta)
                if abs(err) <= cfg.heading_tolerance:
                    return result(STOP, None, True)
                return result(_turn_to(err, cfg))
            if d_goal <= cfg.approach_radius and self._line_free(win, cost, (ru, rv),
                                                                 win.to_cell(*goal_xy)):
                return result(self._approach(pose, goal_xy, d_goal, speed),
                              math.atan2(dgy, dgx))
            ramp = (d_goal - cfg.approach_radius) / max(cfg.slow_distance, 1e-9)
            speed = min(speed, cfg.approach_speed + (cfg.v_max - cfg.approach_speed) *
                        min(max(ramp, 0.0), 1.0))
        gu, gv = win.to_cell(*goal_used)
        near_goal = math.hypot(gu - ru, gv - rv) <= 1.5
        if near_goal or (cfg.line_of_sight and self._line_free(win, cost, (ru, rv), (gu, gv),
                                                                zero=True)):
            ex, ey = goal_used[0] - pose.x, goal_used[1] - pose.y
            if math.hypot(ex, ey) < 1e-9:
                return result(STOP, None, False)
            direction = math.atan2(ey, ex)
        else:
            direction = None
            if cfg.steering == "path":
                ahead = cells[:int(math.ceil(cfg.lookahead / win.resolution)) + 1]
                k = pull_string(cost, (ru, rv), ahead)
                if k > 0:
                    tu, tv = (gu, gv) if k == cells.shape[0] - 1 else ahead[k]
                    direction = math.atan2(tv - rv, tu - ru)
            if direction is None:
                dv = descent_direction(fld, ru, rv)
                if dv is None:
                    return result(STOP)
                direction = math.atan2(dv[1], dv[0])
        return result(heading_command(direction, pose.theta, speed, cfg), direction)

    def _commit(self, win: Window, cost: np.ndarray, fld: np.ndarray, pred: np.ndarray,
                cells: np.ndarray, robot: tuple, goal_key) -> np.ndarray:
        """Keep last cycle's way while it is free and at most ``commitment`` costlier than the
        cheapest one: two nearly equal ways (left or right around someone) must not make the
        robot turn to and fro as the readings flicker. Where the old way no longer ends at the
        goal cell (a clipped goal moves with the robot) it is continued by the descent path."""
        cfg = self.config
        chosen = cells
        kept = self._kept
        if cfg.commitment > 0 and kept is not None and kept[0] == goal_key:
            old = kept[1] - np.asarray(win.cell0)
            n, m = cost.shape
            d2 = (old[:, 0] - robot[0]) ** 2 + (old[:, 1] - robot[1]) ** 2
            k0 = int(np.argmin(d2))
            tail = old[k0:]
            if d2[k0] <= 2.0 and tail[:, 0].min() >= 0 and tail[:, 1].min() >= 0 and \
                    tail[:, 0].max() < n and tail[:, 1].max() < m:
                c = cost[tail[:, 0], tail[:, 1]]
                end = fld[tail[-1, 0], tail[-1, 1]]
                if np.isfinite(c).all() and math.isfinite(end):
                    steps = np.hypot(*np.diff(tail, axis=0).T)
                    along = float((steps * (1.0 + 0.5 * (c[:-1] + c[1:]))).sum())
                    along += math.sqrt(d2[k0]) * (1.0 + float(c[0]))
                    best = float(fld[cells[0, 0], cells[0, 1]])
                    if along * win.resolution + end <= best * (1.0 + cfg.commitment) + 0.1:
                        if end > 0.0:
                            more = descent_path(pred, (int(tail[-1, 0]), int(tail[-1, 1])),
                                                4 * (n + m))
                            tail = np.vstack((tail, more[1:]))
                        chosen = tail
        self._kept = (goal_key, chosen + np.asarray(win.cell0))
        return chosen

    def _approach(self, pose: Pose, goal_xy, d: float, speed: float) -> VelocityCommand:
        """Drive straight at a close goal, forwards or (when just past it) backwards."""
        cfg = self.config
        e = wrap_angle(math.atan2(goal_xy[1] - pose.y, goal_xy[0] - pose.x) - pose.theta)
        along = d * math.cos(e)
        if abs(e) > math.radians(30.0) and abs(e) < math.radians(150.0):
            return _turn_to(e, cfg)             # face the goal (or turn the back to it) first
        reverse = along < 0.0
        herr = wrap_angle(e - math.pi) if reverse else e
        v = min(cfg.approach_speed, speed, max(cfg.k_approach * abs(along), 0.02))
        w = max(-cfg.w_max, min(cfg.w_max, cfg.k_heading * herr)) if d > 0.05 else 0.0
        return VelocityCommand(-v if reverse else v, w)

    @staticmethod
    def _line_free(win: Window, cost: np.ndarray, a, b, zero: bool = False) -> bool:
        """Whether the cells on the straight line ``a``-``b`` (cell coordinates) are all finite
        (``zero``: all of cost zero); the line must stay inside the window."""
        n, m = cost.shape
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        k = int(math.ceil(2.0 * length)) + 1
        t = np.linspace(0.0, 1.0, k)
        ii = np.rint(a[0] + t * (b[0] - a[0])).astype(np.int64)
        jj = np.rint(a[1] + t * (b[1] - a[1])).astype(np.int64)
        if ii.min() < 0 or jj.min() < 0 or ii.max() >= n or jj.max() >= m:
            return False
        c = cost[ii, jj]
        return bool(np.all(c == 0.0)) if zero else bool(np.all(np.isfinite(c)))
