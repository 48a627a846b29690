"""The sonar model of the local grid: what a sonar echo supports, and how long it is believed.

A sonar cone says only "something is at range ``r`` somewhere in this arc". The map and the
laser, which see through the same arc, say where it is *not*, so a reading is written into
the grid (:class:`SonarLayer`) in three steps:

1. **explained by the map**: some point of the cone's whole arc passes within
   ``sonar_map_gate`` of a map wall -- the echo may well be that wall; dropped;
2. **explained by the laser**: some point of the cone's whole arc lies within
   ``sonar_laser_gate`` of a live laser return -- the laser has already put that obstacle in
   the grid, where it is, not smeared over the arc; dropped. This is what keeps a chair a
   chair and not a wall across the way;
3. **the laser saw free**: of the marked arc (``sonar_half_angle_deg``), the points a laser
   beam passed (short of its return by ``laser_clear_margin``) in the scans of the last
   ``sonar_free_memory_s`` are not marked (:func:`laser_saw_free`). When the laser saw the
   *whole* arc free, the echo comes from something the laser cannot see (a bench under its
   plane, a table top above it): then the whole arc is marked -- there the sonar is the only
   sensor that matters.

Marks fade unless re-confirmed: every cell holds an evidence level, one echo adds 1 (at most
``sonar_confirm_cap``), and it halves every ``sonar_half_life_s``; a cell is occupied while
its level is at least 1/2. A single echo lasts one half-life, an echo repeated every cycle
``half_life * log2(2 * cap)``. The level is stored as the time it falls below 1/2 (the "until"
time), so cutting a window is one comparison per cell. And a cone that reaches *past* a mark
says that nothing is there (:func:`cone_interior`): the mark is erased. A mark therefore
lasts while the robot looks away from it (it must not turn back and forth because what it
saw vanished as it turned), and no longer than the next look through it. The two rows of
transducers sit at the same angles but see different heights, so a cell is erased only up to
the *shorter* of the readings at its angle: the high row's long reading over a low bench
must not erase what the low row sees. Everything is in metres, radians and
seconds; arrays are indexed ``[ix, iy]`` on the world lattice of :mod:`core.localgrid`.

Examples
--------
>>> import numpy as np
>>> until = np.full((3, 3), -np.inf)
>>> confirm(until, np.array([1]), np.array([1]), 0.0, half_life=0.25, cap=4.0)
>>> float(until[1, 1])                       # one echo lasts one half-life
0.25
>>> confirm(until, np.array([1]), np.array([1]), 0.1, half_life=0.25, cap=4.0)
>>> round(float(until[1, 1]), 3)             # a second one 0.1 s later: about 0.5 s more
0.553
"""

from __future__ import annotations

import collections
import functools
import math

import numpy as np

from core import sonarkernels as sk
from core.frames import LASER_ANGLES, SONAR_ANGLES_DEG
from core.geometry import Pose

SONAR_RAD = np.radians(np.asarray(SONAR_ANGLES_DEG, dtype=float))
"""Axis of each of the 16 transducers in the robot frame (rad)."""

_NEIGHBOURS = np.array([(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)])


def sonar_arcs(ranges: np.ndarray, pose: Pose, ring_radius: float, box_m: float,
               half_angle_deg: float, samples: int) -> np.ndarray:
    """``(K, samples, 2)`` world points (m) of the arcs of the K readings shorter than ``box_m``.

    Transducer ``k`` sits on a ring of ``ring_radius`` at ``SONAR_ANGLES_DEG[k]`` and measures
    along that direction; the arc of a reading ``r`` has radius ``r`` around the transducer and
    spans ``half_angle_deg`` either side of the axis (``samples`` points, the axis among them
    when odd).

    >>> arcs = sonar_arcs(np.array([1.0] + [np.inf] * 15), Pose(0.0, 0.0, 0.0), 0.2, 1.5,
    ...                   15.0, 3)
    >>> arcs.shape, arcs[0, 1].round(6).tolist()
    ((1, 3, 2), [0.0, 1.2])
    """
    r = np.asarray(ranges, dtype=float)
    if r.shape != SONAR_RAD.shape:
        raise ValueError(f"sonar: expected {SONAR_RAD.size} ranges, got shape {r.shape}")
    ok = np.isfinite(r) & (r > 0) & (r < box_m)
    r, ax = r[ok], SONAR_RAD[ok]
    if samples == 1:
        spread = np.zeros(1)
    else:
        h = math.radians(half_angle_deg)
        spread = np.linspace(-h, h, samples)
    ang = ax[:, None] + spread[None, :]
    rr = np.broadcast_to(r[:, None], ang.shape)
    px = ring_radius * np.cos(ax)[:, None] + rr * np.cos(ang)
    py = ring_radius * np.sin(ax)[:, None] + rr * np.sin(ang)
    wx, wy = pose.to_world(px.ravel(), py.ravel())
    return np.column_stack((wx, wy)).reshape(r.size, samples, 2)


_AXES, _AXIS_OF = np.unique(SONAR_RAD, return_inverse=True)   # the transducer axes, shared


@functools.lru_cache(maxsize=8)
def _interior_table(ring_radius: float, box_m: float, half_angle_deg: float,
                    step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Robot-frame points ``(A, S, D)`` x and y on every axis' rays (``step`` apart along and
    across at ``box_m``), and their distances ``(D,)`` from the transducer."""
    d = np.arange(step, box_m, step)
    h = math.radians(half_angle_deg)
    rays = max(int(math.ceil(2.0 * h * box_m / step)) + 1, 1)
    spread = np.zeros(1) if rays == 1 else np.linspace(-h, h, rays)
    ang = _AXES[:, None, None] + spread[None, :, None]
    px = ring_radius * np.cos(_AXES)[:, None, None] + d[None, None, :] * np.cos(ang)
    py = ring_radius * np.sin(_AXES)[:, None, None] + d[None, None, :] * np.sin(ang)
    for a in (px, py, d):
        a.setflags(write=False)
    return px, py, d


def laser_saw_free(points: np.ndarray, scans, time: float, memory_s: float, config
                   ) -> np.ndarray:
    """Whether a beam of one of ``scans`` passed each world point ``(..., 2)`` (m).

    ``scans`` holds ``(ranges, x, y, theta, stamp)`` of recent laser scans (the laser's own
    position and heading, m and rad); those older than ``memory_s`` at ``time`` are ignored.
    The beam nearest in bearing to a point passed it when the point lies short of the beam's
    return by ``laser_clear_margin`` -- or within ``laser_clear_range`` for a beam without a
    return; a beam that says nothing (``nan``, ``<= 0``) passes nothing.

    >>> from core.localgrid import GridConfig
    >>> r = np.full(361, np.inf); r[180] = 2.0          # straight ahead: a return at 2 m
    >>> pts = np.array([[1.0, 0.0], [1.9, 0.0], [0.0, -1.0], [-1.0, 0.0]])
    >>> laser_saw_free(pts, [(r, 0.0, 0.0, 0.0, 0.0)], 0.1, 0.5, GridConfig()).tolist()
    [True, False, True, False]
    """
    free = np.zeros(points.shape[:-1], dtype=bool)
    n = LASER_ANGLES.size
    step = (LASER_ANGLES[-1] - LASER_ANGLES[0]) / (n - 1)
    for ranges, ox, oy, theta, stamp in scans:
        if not time - stamp < memory_s:
            continue
        dx, dy = points[..., 0] - ox, points[..., 1] - oy
        bearing = np.mod(np.arctan2(dy, dx) - theta + math.pi, 2.0 * math.pi) - math.pi
        k = np.rint((bearing - LASER_ANGLES[0]) / step).astype(np.int64)
        valid = (k >= 0) & (k < n)
        r = ranges[np.clip(k, 0, n - 1)]
        with np.errstate(invalid="ignore"):
            reach = np.where(np.isfinite(r) & (r < config.laser_max_range),
                             r - config.laser_clear_margin, config.laser_clear_range)
            reach = np.where(np.isnan(r) | (r <= 0), 0.0, reach)
        free |= valid & (np.hypot(dx, dy) <= np.minimum(reach, config.laser_clear_range))
    return free


def cone_interior(ranges: np.ndarray, pose: Pose, ring_radius: float, box_m: float,
                  margin: float, half_angle_deg: float, step: float) -> np.ndarray:
    """``(K, 2)`` world points (m) inside the cones, short of their echoes: seen empty.

    For each transducer axis the shortest reading of the transducers on it (``inf`` for none)
    is taken; the points every ``step`` (m) from the transducer out to that range less
    ``margin`` -- or to ``box_m`` less ``margin`` when it is longer -- on rays spanning
    ``half_angle_deg`` either side of the axis, at most ``step`` apart at ``box_m``. Readings
    that say nothing (``nan``, ``<= 0``) erase nothing on their axis.

    >>> pts = cone_interior(np.array([1.0] + [np.inf] * 15), Pose(0.0, 0.0, 0.0), 0.2, 1.5,
    ...                     0.15, 0.0, 0.25)
    >>> left = pts[(pts[:, 0] < 0.01) & (pts[:, 1] > 0)]   # +90 deg: 0.25, 0.5, 0.75 m out
    >>> left.round(2).tolist()
    [[0.0, 0.45], [0.0, 0.7], [0.0, 0.95]]
    """
    r = np.asarray(ranges, dtype=float)
    if r.shape != SONAR_RAD.shape:
        raise ValueError(f"sonar: expected {SONAR_RAD.size} ranges, got shape {r.shape}")
    px, py, d = _interior_table(ring_radius, box_m, half_angle_deg, step)
    reach = np.full(_AXES.size, np.inf)
    np.minimum.at(reach, _AXIS_OF, np.where(np.isnan(r) | (r <= 0), 0.0, r))
    reach = np.minimum(reach, box_m) - margin
    inside = np.broadcast_to((d[None, :] <= reach[:, None])[:, None, :], px.shape)
    wx, wy = pose.to_world(px[inside], py[inside])
    return np.column_stack((wx, wy))


@functools.lru_cache(maxsize=8)
def _spreads(cone_half_deg: float, cone_samples: int, mark_half_deg: float,
             mark_samples: int) -> np.ndarray:
    """Angles (rad) off the axis of the cone's test points, then of the marked arc's."""
    def one(half, n):
        return np.zeros(1) if n == 1 else np.linspace(-math.radians(half), math.radians(half), n)
    out = np.concatenate((one(cone_half_deg, cone_samples), one(mark_half_deg, mark_samples)))
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=8)
def _arc_table(ring_radius: float, cone_half_deg: float, cone_samples: int,
               mark_half_deg: float, mark_samples: int) -> tuple[np.ndarray, ...]:
    """Robot-frame geometry of every transducer's arcs: the transducer's position on the ring
    ``(16,)`` x and y (m), and the cosines and sines ``(16, S)`` of the angles of its arcs'
    points (the cone's ``cone_samples``, then the marked part's ``mark_samples``)."""
    ang = SONAR_RAD[:, None] + _spreads(cone_half_deg, cone_samples, mark_half_deg,
                                        mark_samples)[None, :]
    out = (ring_radius * np.cos(SONAR_RAD), ring_radius * np.sin(SONAR_RAD), np.cos(ang),
           np.sin(ang))
    for a in out:
        a.setflags(write=False)
    return out


def lattice_index(points: np.ndarray, resolution: float, pad: int,
                  shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Cell indices of world points ``(..., 2)`` in a padded lattice array, clipped into it."""
    gi = np.floor(points[..., 0] / resolution + 0.5).astype(np.int64) + pad
    gj = np.floor(points[..., 1] / resolution + 0.5).astype(np.int64) + pad
    return np.clip(gi, 0, shape[0] - 1), np.clip(gj, 0, shape[1] - 1)


def neighbourhood(a: np.ndarray, gi: np.ndarray, gj: np.ndarray) -> np.ndarray:
    """The values of ``a`` at each cell ``(gi, gj)`` and its 8 neighbours (a last axis of 9).

    >>> m = np.zeros((4, 4)); m[2, 2] = 7.0
    >>> neighbourhood(m, np.array([1, 0]), np.array([1, 0])).max(axis=-1).tolist()
    [7.0, 0.0]
    """
    ni = np.clip(gi[..., None] + _NEIGHBOURS[:, 0], 0, a.shape[0] - 1)
    nj = np.clip(gj[..., None] + _NEIGHBOURS[:, 1], 0, a.shape[1] - 1)
    return a[ni, nj]


def confirm(until: np.ndarray, gi: np.ndarray, gj: np.ndarray, time: float, half_life: float,
            cap: float) -> None:
    """Add one echo at simulated ``time`` (s) to cells ``(gi, gj)`` of the "until" array.

    The level of a cell at ``t`` is ``0.5 * 2 ** ((until - t) / half_life)`` (0 for ``-inf``);
    the echo adds 1 (a cell named twice in one call counts once), capped at ``cap``, and the
    new "until" is when that level has halved down to 1/2 again.
    """
    if gi.size == 0:
        return
    flat = np.unique(gi * until.shape[1] + gj)
    ci, cj = np.divmod(flat, until.shape[1])
    with np.errstate(over="ignore"):
        level = 0.5 * np.exp2((until[ci, cj] - time) / half_life)
    level = np.minimum(np.where(level >= 0.5, level, 0.0) + 1.0, cap)
    until[ci, cj] = time + half_life * np.log2(2.0 * level)


class SonarLayer:
    """The sonar marks of one lattice: an "until" time per cell (see :func:`confirm`).

    Parameters
    ----------
    shape : tuple[int, int]
        The padded world lattice of the local grid.
    resolution : float
        Cell side (m).
    pad : int
        Cells of padding below and left of the world's cell ``(0, 0)``.
    """

    def __init__(self, shape: tuple[int, int], resolution: float, pad: int) -> None:
        self.until = np.full(shape, -np.inf)
        self.last_until = -np.inf
        """The latest "until" ever written: no mark is live from then on."""
        self.scans: collections.deque = collections.deque(maxlen=4)
        """The last laser scans ``(ranges, x, y, theta, stamp)`` (see :meth:`note_laser`)."""
        self.resolution = resolution
        self.pad = pad
        # work arrays of the kernels (core.sonarkernels): each axis' reach, the world points
        # of the arcs of the readings inside the box, and whether each is explained
        self._res = float(resolution)
        self._reach = np.empty(_AXES.size)
        self._wx = self._wy = np.empty((0, 0))
        self._explained = np.empty(SONAR_RAD.shape, dtype=bool)

    def clear(self) -> None:
        self.until.fill(-np.inf)
        self.last_until = -np.inf
        self.scans.clear()

    def note_laser(self, ranges: np.ndarray, pose: Pose, time: float, config) -> None:
        """Keep a laser scan taken at ``pose`` (map frame) at ``time`` (s): the last few tell
        which points of a sonar arc the laser saw free (:func:`laser_saw_free`)."""
        ox = pose.x + config.laser_offset * math.cos(pose.theta)
        oy = pose.y + config.laser_offset * math.sin(pose.theta)
        self.scans.append((np.array(ranges, dtype=float), ox, oy, pose.theta, float(time)))

    def add(self, ranges: np.ndarray, pose: Pose, time: float, config, near_map: np.ndarray,
            laser_seen: np.ndarray) -> np.ndarray:
        """Add 16 sonar ranges read at ``pose`` (map frame) at simulated ``time`` (s).

        ``config`` is the grid's :class:`core.localgrid.GridConfig`; ``near_map`` whether
        each lattice cell lies within ``sonar_map_gate`` of a map wall; ``laser_seen`` the
        time (s) of every cell's last laser return (live for ``laser_memory_s``); the scans
        noted with :meth:`note_laser` say where the laser saw free. Returns the ``(K, 2)``
        world points marked.
        """
        cfg = config
        shape = self.until.shape
        r = np.ascontiguousarray(ranges, dtype=float)
        if r.shape != SONAR_RAD.shape:
            raise ValueError(f"sonar: expected {SONAR_RAD.size} ranges, got shape {r.shape}")
        # the loops are compiled (core.sonarkernels); the trigonometry is NumPy's (tables of
        # the fixed angles) and the pose's is Pose.to_world's, as before
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        x, y, t = float(pose.x), float(pose.y), float(time)
        if time < self.last_until:  # some mark may still be live: the cones erase theirs
            px, py, d = _interior_table(cfg.sonar_ring_radius, cfg.sonar_box_m,
                                        cfg.sonar_half_angle_deg, 0.75 * self.resolution)
            sk.erase_cones(r, _AXIS_OF, self._reach, px, py, d, float(cfg.sonar_box_m),
                           float(cfg.sonar_clear_margin), x, y, c, s, self._res, int(self.pad),
                           self.until)
        ring_c, ring_s, arc_c, arc_s = _arc_table(
            cfg.sonar_ring_radius, cfg.sonar_cone_half_angle_deg, cfg.sonar_cone_samples,
            cfg.sonar_half_angle_deg, cfg.sonar_arc_samples)
        if self._wx.shape != arc_c.shape:
            self._wx, self._wy = np.empty(arc_c.shape), np.empty(arc_c.shape)
        # the cone's whole arc (for the tests) and the marked part of it, in one go
        rows, left = sk.unexplained(r, float(cfg.sonar_box_m), ring_c, ring_s, arc_c, arc_s,
                                    int(cfg.sonar_cone_samples), x, y, c, s, self._res,
                                    int(self.pad), near_map, laser_seen, t,
                                    float(cfg.laser_memory_s), self._wx,
                                    self._wy, self._explained)
        if left == 0:
            return np.zeros((0, 2))
        explained = self._explained[:rows]
        both = np.stack((self._wx[:rows], self._wy[:rows]), axis=-1)
        marks = both[~explained, cfg.sonar_cone_samples:]
        mi, mj = lattice_index(marks, self.resolution, self.pad, shape)
        free = laser_saw_free(marks, self.scans, time, cfg.sonar_free_memory_s, cfg)
        # an arc the laser saw wholly free is of something the laser cannot see: mark it all
        keep = ~free | free.all(axis=1, keepdims=True)
        mi, mj = mi[keep], mj[keep]
        confirm(self.until, mi, mj, time, cfg.sonar_half_life_s, cfg.sonar_confirm_cap)
        if mi.size:
            self.last_until = max(self.last_until, float(self.until[mi, mj].max()))
        return marks[keep]
