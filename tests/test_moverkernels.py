"""The compiled motion map (core/moverkernels.py) gives the answers of the NumPy code it
replaces, bit for bit (issue 15). The former NumPy versions are kept here as the
specification, and both are driven through the same scans: a walker crossing a room past a
box, from a robot that drives and turns, with beams that say nothing (``nan``, 0) and jumps
of the estimate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import distance_transform_edt

from core.frames import LASER_ANGLES, LASER_MAX_RANGE
from core.geometry import Pose
from core.movers import MotionMap, passerby_speed, standing_speed
from core.world import parse_world
from tests.rasterhelpers import numpy_walls
from tests.scanhelpers import box, cast_scan

WORLD = parse_world("width 8000\nheight 6000\n0 0 8000 0\n0 6000 8000 6000\n0 0 0 6000\n"
                    "8000 0 8000 6000\n3000 0 3000 2500\n3000 3500 3000 6000\n")
BOX = np.array(box(5.0, 1.0, 5.6, 1.5))      # a box the map does not know


class NumpyMotionMap:
    """MotionMap as it was (NumPy), on the same lattice."""

    def __init__(self, world, config) -> None:
        self.config = config
        res = config.resolution
        self._pad = 2
        shape = (int(math.ceil(world.width / res)) + 2 * self._pad + 1,
                 int(math.ceil(world.height / res)) + 2 * self._pad + 1)
        self._shape = shape
        walls = numpy_walls(world.segments, res, self._pad, shape)
        self._wall_dist = distance_transform_edt(~walls) * res
        self._free = np.full(shape, -np.inf)
        self._hit = np.full(shape, -np.inf)
        self._moved = np.full(shape, -np.inf)
        self._recent = np.zeros(0, dtype=np.int64)
        step = 0.75 * res
        self._d = np.arange(step, config.pass_range + step, step)
        self._ang = LASER_ANGLES[::3]

    def _cells(self, xy):
        res = self.config.resolution
        i = np.floor(xy[:, 0] / res + 0.5).astype(np.int64) + self._pad
        j = np.floor(xy[:, 1] / res + 0.5).astype(np.int64) + self._pad
        ok = (i >= 0) & (i < self._shape[0]) & (j >= 0) & (j < self._shape[1])
        return i, j, ok

    def shifted(self) -> None:
        self._free.fill(-np.inf)
        self._hit.fill(-np.inf)

    def update(self, ranges, pose, time) -> None:
        cfg = self.config
        r = np.asarray(ranges, dtype=float)
        c, s = np.cos(pose.theta), np.sin(pose.theta)
        ox, oy = pose.x + cfg.laser_offset * c, pose.y + cfg.laser_offset * s
        with np.errstate(invalid="ignore"):
            hit = np.isfinite(r) & (r > 0) & (r < LASER_MAX_RANGE)
        ang = pose.theta + LASER_ANGLES[hit]
        rh = r[hit]
        pts = np.column_stack((ox + rh * np.cos(ang), oy + rh * np.sin(ang)))
        i, j, ok = self._cells(pts)
        i, j = i[ok], j[ok]
        off_wall = self._wall_dist[i, j] > cfg.map_gate
        i, j = i[off_wall], j[off_wall]
        came = (self._free[i, j] > time - cfg.free_window_s) & \
            (self._hit[i, j] < time - cfg.hit_window_s)
        self._hit[i, j] = time
        if came.any():
            self._moved[i[came], j[came]] = time
            flat = np.ravel_multi_index((i[came], j[came]), self._free.shape)
            self._recent = np.union1d(self._recent, flat)
        with np.errstate(invalid="ignore"):
            reach = np.where(hit, r - cfg.clear_margin, cfg.pass_range)
            reach = np.where(np.isnan(r) | (r <= 0), 0.0, reach)
        reach = np.clip(reach[::3], 0.0, cfg.pass_range)
        inside = self._d[None, :] <= reach[:, None]
        if inside.any():
            a = pose.theta + self._ang
            px = (ox + np.cos(a)[:, None] * self._d[None, :])[inside]
            py = (oy + np.sin(a)[:, None] * self._d[None, :])[inside]
            fi, fj, fok = self._cells(np.column_stack((px, py)))
            self._free[fi[fok], fj[fok]] = time
        if self._recent.size:
            self._recent = self._recent[self._alive(self._recent, time)]

    def _alive(self, flat, time):
        moved = self._moved.flat[flat]
        return (moved > time - self.config.memory_s) & (self._free.flat[flat] < moved)

    def movers(self, time, within_s=None):
        flat = self._recent[self._alive(self._recent, time)]
        if within_s is not None:
            flat = flat[self._moved.flat[flat] > time - within_s]
        i, j = np.unravel_index(flat, self._free.shape)
        res = self.config.resolution
        return np.column_stack(((i - self._pad) * res, (j - self._pad) * res))

    def timed(self, time, within_s):
        flat = self._recent[self._alive(self._recent, time)]
        moved = self._moved.flat[flat]
        keep = moved > time - within_s
        flat, moved = flat[keep], moved[keep]
        i, j = np.unravel_index(flat, self._free.shape)
        res = self.config.resolution
        return np.column_stack(((i - self._pad) * res, (j - self._pad) * res)), moved

    def standing(self, x, y, radius, time, within_s):
        res = self.config.resolution
        n = int(math.ceil(radius / res)) + 1
        ci, cj = int(round(x / res)) + self._pad, int(round(y / res)) + self._pad
        i0, i1 = max(ci - n, 0), min(ci + n + 1, self._shape[0])
        j0, j1 = max(cj - n, 0), min(cj + n + 1, self._shape[1])
        if i0 >= i1 or j0 >= j1:
            return np.zeros((0, 2))
        i, j = np.nonzero(self._hit[i0:i1, j0:j1] > time - within_s)
        xy = np.column_stack(((i + i0 - self._pad) * res, (j + j0 - self._pad) * res))
        return xy[np.hypot(xy[:, 0] - x, xy[:, 1] - y) <= radius]

    def near(self, x, y, radius, time):
        xy = self.movers(time)
        return bool((np.hypot(xy[:, 0] - x, xy[:, 1] - y) <= radius).any())


def numpy_passerby_speed(movers, est, robot_radius, stop_gap, slow_gap, lane, v_max):
    if movers.shape[0] == 0:
        return v_max
    dx, dy = movers[:, 0] - est.x, movers[:, 1] - est.y
    c, s = math.cos(est.theta), math.sin(est.theta)
    fx, fy = c * dx + s * dy, -s * dx + c * dy
    ahead = (fx > 0.5 * robot_radius) & (np.abs(fy) < robot_radius + lane)
    if not ahead.any():
        return v_max
    gap = float(np.hypot(fx[ahead], fy[ahead]).min()) - robot_radius
    if gap >= slow_gap:
        return v_max
    if gap <= stop_gap:
        return 0.0
    return v_max * (gap - stop_gap) / (slow_gap - stop_gap)


def numpy_standing_speed(cells, est, robot_radius, decel, walk_speed, latency_s, creep, v_max):
    if cells.shape[0] == 0:
        return v_max
    dx, dy = cells[:, 0] - est.x, cells[:, 1] - est.y
    fx = math.cos(est.theta) * dx + math.sin(est.theta) * dy
    front = fx > 0.0
    if not front.any():
        return v_max
    gap = float(np.hypot(dx[front], dy[front]).min()) - robot_radius
    v = decel * max(gap / walk_speed - latency_s, 0.0)
    return min(v_max, max(v, creep))


def _disc(ranges, pose, cx, cy, r):
    """``ranges`` shortened by a disc of radius ``r`` at ``(cx, cy)`` (m)."""
    a = pose.theta + LASER_ANGLES
    ux, uy = np.cos(a), np.sin(a)
    dx, dy = cx - pose.x, cy - pose.y
    along = ux * dx + uy * dy
    off2 = dx * dx + dy * dy - along * along
    hit = (along > 0) & (off2 < r * r)
    return np.minimum(ranges, np.where(hit, along - np.sqrt(np.maximum(r * r - off2, 0.0)),
                                       np.inf))


def _same(a, b) -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype
    assert a.tobytes() == b.tobytes()


def test_a_walk_past_a_box_leaves_the_maps_and_answers_of_the_numpy_code():
    rng = np.random.default_rng(7)
    ours = MotionMap(WORLD)
    ref = NumpyMotionMap(WORLD, ours.config)
    _same(ours._wall_near, ~(ref._wall_dist > ours.config.map_gate))
    segs = np.vstack((np.asarray(WORLD.segments, dtype=float), BOX))
    for k in range(120):
        t = 0.1 * (k + 1)
        pose = Pose(1.0 + 0.03 * k + rng.normal(0, 0.01), 2.8 + 0.3 * math.sin(0.05 * k),
                    0.4 * math.sin(0.07 * k))
        ranges = cast_scan(pose.x, pose.y, pose.theta, segs, rng)
        ranges = _disc(ranges, pose, 4.5, 0.5 + 0.08 * k % 5.0, 0.2)   # someone walking north
        ranges[rng.integers(0, ranges.size, 6)] = np.nan                 # readings that say
        ranges[rng.integers(0, ranges.size, 3)] = 0.0                    # nothing
        if k % 10 == 0:  # a small integer time, and ranges handed in as a list
            t = float(k // 10)
        if k == 77:
            ours.shifted()
            ref.shifted()
        ours.update(ranges.tolist() if k == 5 else ranges, pose, t)
        ref.update(ranges, pose, t)
        for a in ("_free", "_hit", "_moved", "_recent"):
            _same(getattr(ours, a), getattr(ref, a))
        _same(ours.movers(t), ref.movers(t))
        _same(ours.movers(t, 0.3), ref.movers(t, 0.3))
        for x, y in zip(ours.timed(t, 0.6), ref.timed(t, 0.6), strict=True):
            _same(x, y)
        _same(ours.standing(pose.x, pose.y, 1.5, t, 0.3), ref.standing(pose.x, pose.y, 1.5, t,
                                                                        0.3))
        assert ours.near(pose.x, pose.y, 1.2, t) == ref.near(pose.x, pose.y, 1.2, t)
    assert ref._recent.size > 0 and (np.isfinite(ref._moved).sum() > 10)  # the walk was seen


def test_a_standing_query_at_the_lattice_edge_or_off_it_is_the_numpy_codes():
    ours = MotionMap(WORLD)
    ref = NumpyMotionMap(WORLD, ours.config)
    ours._hit[:] = ref._hit[:] = np.random.default_rng(3).uniform(0, 10, ours._hit.shape)
    for x, y in ((0.0, 0.0), (-0.3, 3.0), (7.95, 5.9), (-5.0, -5.0), (20.0, 3.0)):
        _same(ours.standing(x, y, 0.8, 10.0, 4.0), ref.standing(x, y, 0.8, 10.0, 4.0))


_cells = st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), max_size=12)


@settings(max_examples=200, deadline=None)
@given(_cells, st.floats(-math.pi, math.pi), st.floats(-1, 1), st.floats(-1, 1))
def test_the_speeds_near_cells_are_the_numpy_codes(cells, theta, x, y):
    xy = np.array(cells, dtype=float).reshape(-1, 2)
    est = Pose(x, y, theta)
    assert passerby_speed(xy, est, 0.27, 0.45, 1.5, 0.35, 0.4) == \
        numpy_passerby_speed(xy, est, 0.27, 0.45, 1.5, 0.35, 0.4)
    assert standing_speed(xy, est, 0.27, 0.5, 0.8, 0.2, 0.06, 0.4) == \
        numpy_standing_speed(xy, est, 0.27, 0.5, 0.8, 0.2, 0.06, 0.4)


def test_laser_ranges_of_the_wrong_length_are_a_clear_error():
    with pytest.raises(ValueError, match="expected 361 ranges"):
        MotionMap(WORLD).update(np.ones(LASER_ANGLES.size - 1), Pose(1.0, 1.0, 0.0), 0.1)
