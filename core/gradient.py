"""Konolige's gradient method ("A gradient method for realtime robot control", IROS 2000).

Every 100 ms cycle, on the robot-centred window of :mod:`core.localgrid`, the
:class:`GradientPlanner` computes the intrinsic cost of the cells and the navigation function
towards the goal (:mod:`core.wavefront`), and descends it: by default it heads for the
farthest point of the descent path (the predecessors of the wavefront) within ``lookahead``
that a straight line reaches without more risk (``steering="path"``); ``steering="gradient"``
uses ``-grad N`` interpolated at its position, which on an 8-connected grid points in 22.5 deg
sectors. A heading controller (:mod:`core.steering`) turns the direction into a
:class:`core.frames.VelocityCommand`: on the spot when far off, slower near obstacles,
stopped without a path. The exact final approach at a station is :mod:`core.approach`'s.

A goal outside the window is replaced by the point where the line towards it leaves the
window (``goal_margin`` inside the border). Units: metres, radians, seconds; arrays are
indexed ``[ix, iy]`` like :class:`core.localgrid.Window`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from core import stepkernels as sk
from core.frames import STOP, VelocityCommand
from core.geometry import Pose
from core.gradientconfig import GradientConfig
from core.localgrid import LocalGrid, Window
from core.steering import clearance_speed, heading_command
from core.wavefront import Wavefront, descent_direction, intrinsic_cost, updated_cost

_SQRT2 = math.sqrt(2.0)
_NO_WAY = np.zeros((0, 2), dtype=np.int64)

__all__ = ["GradientConfig", "GradientPlanner", "GradientResult"]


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
    reused : bool
        The navigation function of the previous cycle was reused (nothing changed).
    field_limit : float
        The wavefront was stopped at this cost (``inf``: computed everywhere).
    path : np.ndarray
        ``(K, 2)`` world points (m, cell centres) of the descent path from the robot's cell to
        the goal cell; empty without a path. What the thesis' figures draw.
    window : Window
        The window planned on.
    wave : Wavefront
        The navigation function's wavefront (lazy: scanned as far as the answer needed).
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
    reused: bool
    field_limit: float
    path: np.ndarray = dataclasses.field(repr=False)
    window: Window = dataclasses.field(repr=False)
    wave: Wavefront = dataclasses.field(repr=False)
    cost: np.ndarray = dataclasses.field(repr=False)

    @property
    def field(self) -> np.ndarray:
        """The navigation function over the window (read-only), exact up to
        ``field_limit``; cells costlier than that read ``inf`` (the wavefront is completed
        on the first reading)."""
        self.wave.complete()
        return self.wave.field


class GradientPlanner:
    """The gradient method, one call per cycle.

    Keeps the last navigation function and reuses it while the window (its cells and its
    occupancy) and the goal cell stay the same, and bounds the next wavefront by the last cost
    at the robot (checked: the answer is the unbounded one). The wavefront is scanned only as
    far as the robot's cell (and last cycle's way's end): what the answer reads, the same
    values as the whole bounded field's (:class:`core.wavefront.Wavefront`, ``lazy``). The
    only history that changes an answer is the commitment to last cycle's way
    (``GradientConfig.commitment``; 0: every answer depends on its arguments alone). Same
    calls, same answers, bit for bit.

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
        self._params: tuple = (None, None)     # (config, its stepkernels.params)

    # .................................................................... fields
    def cost(self, win: Window) -> np.ndarray:
        """The intrinsic cost of ``win`` (:func:`core.wavefront.intrinsic_cost`, read-only),
        from the last window's where that holds: what :meth:`update` steers by."""
        return self._costs(win)[0]

    def _costs(self, win: Window):
        """(cost, same) of a window; reused when cells and occupancy are unchanged."""
        c = self._cache
        if c is not None and c[0] == win.cell0 and c[1].shape == win.occ.shape and \
                c[1].tobytes() == win.occ.tobytes():    # np.array_equal, faster for bools
            return c[2], True
        cost = None
        if c is not None:      # the last window's cost, redone only near what changed
            shift = (win.cell0[0] - c[0][0], win.cell0[1] - c[0][1])
            cost = updated_cost(c[1], c[2], shift, win.occ, win.resolution, self.config)
        if cost is None:
            cost = intrinsic_cost(win.occ, win.resolution, self.config)
        cost.setflags(write=False)
        return cost, False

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

    @staticmethod
    def _start_cell(wave: Wavefront, cost: np.ndarray, ri: int, rj: int) -> tuple[int, int]:
        """The cell a way starts from when the robot's own cell ``(ri, rj)`` has none though
        the robot itself is a radius clear of every occupied cell centre: of its 8 neighbours
        with a way, the one with the cheapest way (the first of equals), else the robot's
        cell. Its cell is forbidden only because the obstacle distance is measured from cell
        centres: a robot on the border of a one-cell gap's cell flipped between a way and
        none, backing out and creeping in again (obstacles seed 7040)."""
        n, m = cost.shape
        best, cell = math.inf, (ri, rj)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                i, j = ri + di, rj + dj
                if (di or dj) and 0 <= i < n and 0 <= j < m and math.isfinite(cost[i, j]):
                    wave.settle(i, j)
                    if wave.field[i, j] < best:
                        best, cell = float(wave.field[i, j]), (i, j)
        return cell

    # .................................................................... update
    def update(self, grid: LocalGrid | Window, pose: Pose,
               goal_xy: tuple[float, float]) -> GradientResult:
        """One gradient step: the command that moves the robot at ``pose`` towards ``goal_xy``.

        Parameters
        ----------
        grid : LocalGrid or Window
            A local grid (its window around ``pose`` at its current time is cut) or a window.
        pose : Pose
            The robot's pose estimate (map frame).
        goal_xy : tuple[float, float]
            The next waypoint (m).
        """
        cfg = self.config
        win = grid.window((pose.x, pose.y), grid.time) if isinstance(grid, LocalGrid) else grid
        n, m = win.occ.shape
        ru, rv = win.to_cell(pose.x, pose.y)
        ri, rj = round(ru), round(rv)
        if not (0 <= ri < n and 0 <= rj < m):
            raise ValueError(f"the robot at ({pose.x:.2f}, {pose.y:.2f}) is outside the window")
        cost, same = self._costs(win)
        goal_cell, goal_used, clipped, blocked = self._goal(win, pose, goal_xy, cost)
        # The wavefront only needs to reach a little past the robot: bound it by last cycle's
        # cost at the robot (same goal) and check the bound afterwards. The cells the gradient
        # reads lie within two steps of the robot's cell, so their values are exact whenever
        # cost_at_robot + 2 steps <= limit; otherwise the whole field is computed.
        step = _SQRT2 * win.resolution * (1.0 + cfg.cost_scale)
        goal_key = (float(goal_xy[0]), float(goal_xy[1]))

        def enough(f, lim):
            return lim == math.inf or (math.isfinite(f[ri, rj]) and f[ri, rj] + 2 * step <= lim)

        reused = same and self._cache[3] == goal_cell
        if reused:
            self._cache[4].settle(ri, rj)      # a window handed in may hold the robot elsewhere
            reused = enough(self._cache[4].field, self._cache[5])
        if reused:
            wave, limit = self._cache[4], self._cache[5]
        else:
            limit = math.inf
            if self._hint is not None and self._hint[0] == goal_key and \
                    math.isfinite(self._hint[1]):
                limit = 1.25 * self._hint[1] + 1.0 + 2 * step
            # lazy: scanned as far as the robot's cell (the way from it lies inside that)
            wave = Wavefront(cost, goal_cell, win.resolution, limit, lazy=True)
            wave.settle(ri, rj)
            if not enough(wave.field, limit):
                limit = math.inf
                wave = Wavefront(cost, goal_cell, win.resolution, limit, lazy=True)
                wave.settle(ri, rj)
        fld = wave.field
        if not math.isfinite(fld[ri, rj]) and sk.clearance_at(
                win.occ, ri, rj, ru, rv, win.resolution, cfg.robot_radius + 0.5) - \
                cfg.distance_margin >= cfg.robot_radius:
            ri, rj = self._start_cell(wave, cost, ri, rj)
        self._cache = (win.cell0, win.occ, cost, goal_cell, wave, limit)
        self._hint = (goal_key, float(fld[ri, rj]))
        at_robot = float(fld[ri, rj])
        kept = self._kept
        use_kept = cfg.commitment > 0 and kept is not None and kept[0] == goal_key
        if use_kept:
            ei, ej = int(kept[1][-1, 0]) - win.cell0[0], int(kept[1][-1, 1]) - win.cell0[1]
            if 0 <= ei < n and 0 <= ej < m:
                wave.settle(ei, ej)            # the commitment reads the field at its end
        if self._params[0] is not cfg:
            self._params = (cfg, sk.params(cfg))
        args = (cost, win.occ, fld, wave._pred, wave._tie, kept[1] if use_kept else _NO_WAY,
                use_kept, win.cell0[0], win.cell0[1], win.resolution, pose.x, pose.y,
                pose.theta, ri, rj, goal_cell[0], goal_cell[1], goal_used[0], goal_used[1],
                self._params[1])
        status, v, w, direction, clearance, way, path = sk.step(*args)
        if status == sk.TIED:                  # SciPy tells the tied cells' predecessors
            wave.resolved_predecessors()
            status, v, w, direction, clearance, way, path = sk.step(*args)
        exists = status != sk.NO_PATH
        self._kept = (goal_key, way) if exists else None
        path.setflags(write=False)
        cmd = STOP
        if status == sk.DRIVE:
            cmd = VelocityCommand(v, w)
        elif status == sk.DESCEND:             # no string to pull: down -grad N
            wave.complete()                    # the cells around the robot, all of them
            dv = descent_direction(fld, ru, rv)
            if dv is not None:
                direction = math.atan2(dv[1], dv[0])
                speed = max(clearance_speed(clearance, cfg), cfg.v_min)
                cmd = heading_command(direction, pose.theta, speed, cfg)
        if cmd is STOP:
            direction = None
        return GradientResult(cmd, exists, at_robot if exists else math.inf, direction,
                              clearance, goal_used, clipped, blocked, reused, limit, path,
                              win, wave, cost)
