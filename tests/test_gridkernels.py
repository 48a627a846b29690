"""The compiled local-grid and planner kernels (core/gridkernels.py, core/pathkernels.py) give
the answers of the NumPy code they replace, bit for bit (issue 15). The former NumPy versions
are kept here as the specification."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.ndimage import distance_transform_edt

from core import stepkernels as sk
from core.frames import LASER_ANGLES
from core.geometry import Pose
from core.gradient import GradientPlanner
from core.localgrid import GridConfig, LocalGrid, laser_points, lattice_walls, near_walls
from core.steering import clearance_at, pull_string
from core.world import parse_world
from tests.rasterhelpers import numpy_walls
from tests.scanhelpers import cast_scan

WORLD = parse_world("width 8000\nheight 6000\n0 0 8000 0\n0 6000 8000 6000\n0 0 0 6000\n"
                    "8000 0 8000 6000\n3000 0 3000 2500\n3000 3500 3000 6000\n"
                    "5200 2000 6100 2000\n")


def scan(pose: Pose) -> np.ndarray:
    return cast_scan(pose.x, pose.y, pose.theta, WORLD.segments)


def numpy_add_laser(grid: LocalGrid, ranges: np.ndarray, pose: Pose, time: float) -> None:
    """LocalGrid.add_laser as it was, on the grid's laser memory."""
    cfg = grid.config
    r = np.asarray(ranges, dtype=float)
    pts = laser_points(r, pose, cfg.laser_offset, cfg.laser_max_range)
    with np.errstate(invalid="ignore"):
        reach = np.where(np.isfinite(r) & (r < cfg.laser_max_range),
                         r - cfg.laser_clear_margin, cfg.laser_clear_range)
        reach = np.where(np.isnan(r) | (r <= 0), 0.0, reach)
    reach = np.clip(reach, 0.0, cfg.laser_clear_range)
    step = 0.75 * cfg.resolution
    d = np.arange(step, cfg.laser_clear_range + step, step)
    reach = reach[::2]
    inside = d[None, :] <= reach[:, None]
    seen, pad, res = grid._seen, grid._pad, cfg.resolution

    def cells(p):
        ix = np.floor(p[:, 0] / res + 0.5).astype(np.int64) + pad
        iy = np.floor(p[:, 1] / res + 0.5).astype(np.int64) + pad
        ok = (ix >= 0) & (ix < seen.shape[0]) & (iy >= 0) & (iy < seen.shape[1])
        return ix[ok], iy[ok]

    if inside.any():
        ang = pose.theta + LASER_ANGLES[::2]
        c, sn = np.cos(ang), np.sin(ang)
        ox = pose.x + cfg.laser_offset * math.cos(pose.theta)
        oy = pose.y + cfg.laser_offset * math.sin(pose.theta)
        passed = np.column_stack(((ox + c[:, None] * d[None, :])[inside],
                                  (oy + sn[:, None] * d[None, :])[inside]))
        ix, iy = cells(passed)
        seen[ix, iy] = -np.inf
    ix, iy = cells(pts)
    seen[ix, iy] = np.maximum(seen[ix, iy], time)


def poses(count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield rng, Pose(float(rng.uniform(0.5, 7.5)), float(rng.uniform(0.5, 5.5)),
                        float(rng.uniform(-math.pi, math.pi)))


def test_laser_insertion_marks_and_clears_the_cells_the_numpy_code_did():
    cfg = GridConfig(laser_offset=0.1)
    ours, theirs = LocalGrid(WORLD, cfg), LocalGrid(WORLD, cfg)
    for k, (rng, pose) in enumerate(poses(40, 5)):
        ranges = scan(pose)
        ranges[rng.random(ranges.size) < 0.05] = np.nan          # readings that say nothing
        ranges[rng.random(ranges.size) < 0.05] = 0.0
        ranges[rng.random(ranges.size) < 0.05] = np.inf           # no return
        if k == 25:   # a large pose correction: every sensor obstacle forgotten
            ours.clear_sensors()
            theirs.clear_sensors()
        ours.add_laser(ranges, pose, 0.2 * k)
        numpy_add_laser(theirs, ranges, pose, 0.2 * k)
        assert np.array_equal(ours._seen, theirs._seen)
        # the kernel forgets only the cells it knows to hold a return
        assert np.array_equal(ours._seen_live == 1, np.isfinite(ours._seen))


def test_a_scan_forgets_returns_close_to_the_laser_as_the_numpy_code_did():
    # returns a few cells from the laser, at every distance the kernel's free square around
    # the laser may end at
    rng = np.random.default_rng(31)
    cfg = GridConfig()
    for k in range(60):
        ours, theirs = LocalGrid(WORLD, cfg), LocalGrid(WORLD, cfg)
        pose = Pose(float(rng.uniform(1.5, 6.5)), float(rng.uniform(1.0, 5.0)),
                    float(rng.uniform(-math.pi, math.pi)))
        near = rng.normal(0.0, 0.15 + 0.05 * (k % 10), (int(rng.integers(1, 6)), 2))
        for grid in (ours, theirs):
            i = np.floor((pose.x + near[:, 0]) / cfg.resolution + 0.5).astype(int) + grid._pad
            j = np.floor((pose.y + near[:, 1]) / cfg.resolution + 0.5).astype(int) + grid._pad
            grid._seen[i, j] = 0.5
            grid._seen_live[i, j] = 1
        ranges = scan(pose)
        ours.add_laser(ranges, pose, 1.0)
        numpy_add_laser(theirs, ranges, pose, 1.0)
        assert np.array_equal(ours._seen, theirs._seen)


def numpy_nearest_obstacle(win, layer: np.ndarray, x: float, y: float) -> float:
    """Window.nearest_obstacle as it was."""
    ii, jj = np.nonzero(layer)
    if ii.size == 0:
        return math.inf
    h = 0.5 * win.resolution
    dx = np.maximum(np.abs((win.cell0[0] + ii) * win.resolution - x) - h, 0.0)
    dy = np.maximum(np.abs((win.cell0[1] + jj) * win.resolution - y) - h, 0.0)
    return float(np.sqrt((dx * dx + dy * dy).min()))


def test_window_cut_and_nearest_obstacle_agree_with_the_numpy_code():
    grid = LocalGrid(WORLD, GridConfig(size_m=4.0))
    layers_differ = 0
    for k, (rng, pose) in enumerate(poses(30, 6)):
        grid.add_laser(scan(pose), pose, 0.2 * k)
        grid.add_points(rng.uniform(0.0, 8.0, (5, 2)), 0.2 * k)
        grid.time = 0.2 * k
        win = grid.window((pose.x, pose.y), grid.time)
        seen_young = (grid.time - grid._seen) < grid.config.laser_memory_s - 1e-9
        hit_young = (grid.time - grid._hit) < grid.config.memory_s - 1e-9
        i0, j0 = win.cell0[0] + grid._pad, win.cell0[1] + grid._pad
        n = win.shape[0]
        assert np.array_equal(win.map_occ, grid._map[i0:i0 + n, j0:j0 + n])
        assert np.array_equal(win.sensor_occ, (seen_young | hit_young)[i0:i0 + n, j0:j0 + n])
        assert np.array_equal(win.occ, win.map_occ | win.sensor_occ)
        for _ in range(3):
            x, y = float(rng.uniform(-0.5, 8.5)), float(rng.uniform(-0.5, 6.5))
            small = grid._cut_window(grid._index(x), grid._index(y), 15, grid.time)
            near = {}
            for which, layer in (("all", small.occ), ("map", small.map_occ),
                                 ("sensor", small.sensor_occ)):
                near[which] = small.nearest_obstacle(x, y, which)
                assert near[which] == numpy_nearest_obstacle(small, layer, x, y)
            layers_differ += len(set(near.values())) > 1
    assert layers_differ > 0


def test_occupied_near_is_the_circle_test_of_the_window_cut_around_the_point():
    grid = LocalGrid(WORLD, GridConfig(size_m=4.0))
    rng = np.random.default_rng(8)
    answers = set()
    for k, (_, pose) in enumerate(poses(20, 9)):
        t = 0.2 * k
        grid.add_laser(scan(pose), pose, t)
        grid.add_points(rng.uniform(0.0, 8.0, (5, 2)), t)
        marks = rng.integers(0, grid._sonar.until.shape, (40, 2))
        grid._sonar.until[marks[:, 0], marks[:, 1]] = t + rng.uniform(-0.3, 0.3, 40)
        grid._sonar.last_until = float(grid._sonar.until.max())   # as SonarLayer.add keeps it
        grid.time = t
        for _ in range(5):
            x, y = float(rng.uniform(-0.5, 8.5)), float(rng.uniform(-0.5, 6.5))
            radius = float(rng.uniform(0.1, 0.6))
            n = 2 * (int(math.ceil(radius / grid.config.resolution)) + 1) + 1
            win = grid._cut_window(grid._index(x), grid._index(y), n, grid.time)
            for which in ("all", "map", "sensor"):
                expected = win.circle_occupied(x, y, radius, which)
                assert grid.occupied_near(x, y, radius, which) == expected
                answers.add((which, expected))
    assert len(answers) == 6


def numpy_cut(grid: LocalGrid, i0: int, j0: int, n: int, time: float):
    """The window's layers as NumPy cut them: outside the lattice map cells, no sensor."""
    cfg = grid.config
    sensor = ((time - grid._hit) < cfg.memory_s - 1e-9) | \
        ((time - grid._seen) < cfg.laser_memory_s - 1e-9) | (grid._sonar.until > time + 1e-9)
    big_map = np.pad(grid._map, n, constant_values=True)
    big_sensor = np.pad(sensor, n, constant_values=False)
    cut = (slice(i0 + n, i0 + 2 * n), slice(j0 + n, j0 + 2 * n))
    return big_map[cut], big_sensor[cut]


def test_window_cut_agrees_with_numpy_inside_and_across_the_lattice_border():
    grid = LocalGrid(WORLD, GridConfig(size_m=4.0))
    rng = np.random.default_rng(12)
    for k, (_, pose) in enumerate(poses(12, 13)):
        t = 0.2 * k
        grid.add_laser(scan(pose), pose, t)
        marks = rng.integers(0, grid._sonar.until.shape, (60, 2))
        grid._sonar.until[marks[:, 0], marks[:, 1]] = t + rng.uniform(-0.3, 0.3, 60)
        grid._sonar.last_until = float(grid._sonar.until.max())   # as SonarLayer.add keeps it
        for _ in range(4):
            x, y = float(rng.uniform(-4.0, 12.0)), float(rng.uniform(-4.0, 10.0))
            win = grid.window((x, y), t)
            i0, j0 = win.cell0[0] + grid._pad, win.cell0[1] + grid._pad
            map_occ, sensor = numpy_cut(grid, i0, j0, win.shape[0], t)
            assert np.array_equal(win.map_occ, map_occ)
            assert np.array_equal(win.sensor_occ, sensor)
            assert np.array_equal(win.occ, map_occ | sensor)


def test_window_cut_holds_the_live_sonar_marks_as_sensor_cells():
    grid = LocalGrid(WORLD, GridConfig(size_m=2.0))
    i, j = grid._index(4.0), grid._index(3.0)
    grid._sonar.until[i, j] = 1.0             # live until t = 1 s
    grid._sonar.until[i + 1, j] = 0.5         # faded at t = 0.7 s
    grid._sonar.last_until = 1.0              # the latest written, as SonarLayer.add keeps it
    win = grid.window((4.0, 3.0), 0.7)
    a, b = i - grid._pad - win.cell0[0], j - grid._pad - win.cell0[1]
    assert win.sensor_occ[a, b] and win.occ[a, b] and not win.map_occ[a, b]
    assert not win.sensor_occ[a + 1, b]
    assert int(win.sensor_occ.sum()) == 1


def test_window_cut_skips_the_contacts_and_marks_only_once_all_of_them_are_stale():
    grid = LocalGrid(WORLD, GridConfig(size_m=3.0))
    rng = np.random.default_rng(21)
    pose = Pose(4.0, 3.0, 0.3)
    grid.add_laser(scan(pose), pose, 0.0)
    grid.add_points(rng.uniform(3.0, 5.0, (30, 2)), 0.0)       # young until t = 1 s
    grid.add_points(rng.uniform(3.0, 5.0, (30, 2)), 0.6)       # ... until t = 1.6 s
    sonar = np.full(16, np.inf)
    sonar[[0, 3, 7, 12]] = [0.6, 0.9, 0.5, 1.1]                # echoes of nothing: marks
    grid.add_sonar(sonar, pose, 0.6)
    assert grid._sonar.last_until > 0.6
    sensed = []
    for t in (0.3, 0.9, 1.2, 1.59, 1.7, 3.0, 4.5):
        win = grid.window((pose.x, pose.y), t)
        i0, j0 = win.cell0[0] + grid._pad, win.cell0[1] + grid._pad
        map_occ, sensor = numpy_cut(grid, i0, j0, win.shape[0], t)
        assert np.array_equal(win.sensor_occ, sensor) and np.array_equal(win.occ,
                                                                          map_occ | sensor)
        sensed.append(int(sensor.sum()))
    assert sensed[0] > sensed[-1] and len(set(sensed)) >= 4    # contacts and marks faded


def numpy_line_free(cost, a, b, zero):
    n, m = cost.shape
    k = int(math.ceil(2.0 * math.hypot(b[0] - a[0], b[1] - a[1]))) + 1
    t = np.linspace(0.0, 1.0, k)
    ii = np.rint(a[0] + t * (b[0] - a[0])).astype(np.int64)
    jj = np.rint(a[1] + t * (b[1] - a[1])).astype(np.int64)
    if ii.min() < 0 or jj.min() < 0 or ii.max() >= n or jj.max() >= m:
        return False
    c = cost[ii, jj]
    return bool(np.all(c == 0.0)) if zero else bool(np.all(np.isfinite(c)))


def numpy_pull_string(cost, start, path):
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
    hits = np.flatnonzero(np.isfinite(seg) & (seg <= way + 1e-9))
    return int(hits[-1]) + 1 if hits.size else 0


def test_line_of_sight_pulled_string_and_clearance_answer_as_the_numpy_code_did():
    grid = LocalGrid(WORLD, GridConfig(size_m=6.0))
    planner = GradientPlanner()
    agreed = {True: 0, False: 0}
    for _, (rng, pose) in enumerate(poses(40, 7)):
        grid.add_laser(scan(pose), pose, 0.0)
        res = planner.update(grid, pose, (float(rng.uniform(0.5, 7.5)), 3.0))
        cost, win = res.cost, res.window
        u, v = win.to_cell(pose.x, pose.y)
        for _ in range(10):
            b = (float(rng.uniform(-5, 65)), float(rng.uniform(-5, 65)))
            for zero in (False, True):
                want = numpy_line_free(cost, (u, v), b, zero)
                assert sk.line_of_sight(cost, u, v, b[0], b[1], zero) == want
                agreed[want] += 1
        cells = np.rint((res.path - np.asarray(win.centre(0, 0))) / win.resolution)
        cells = cells.astype(np.int64)[:16]
        assert pull_string(cost, (u, v), cells) == numpy_pull_string(cost, (u, v), cells)
        for reach in (0.5, 1.5):
            n = win.shape[0]
            k = int(math.ceil(reach / win.resolution))
            i0, j0 = max(round(u) - k, 0), max(round(v) - k, 0)
            ii, jj = np.nonzero(win.occ[i0:round(u) + k + 1, j0:round(v) + k + 1])
            want = math.inf
            if ii.size:
                d = math.sqrt(float(((ii + i0 - u) ** 2 + (jj + j0 - v) ** 2).min()))
                want = d * win.resolution if d * win.resolution <= reach else math.inf
            assert clearance_at(win, pose.x, pose.y, reach) == want, n
    assert agreed[True] and agreed[False]


def numpy_split_index(pts, i, j, alpha, d, sigma, params):
    """core.lines._split_index as it was."""
    inner = pts[i + 1:j]
    dist = np.abs(inner[:, 0] * math.cos(alpha) + inner[:, 1] * math.sin(alpha) - d)
    k = int(np.argmax(dist))
    if sigma <= params.sigma_max and dist[k] <= params.split_distance:
        return None
    k += i + 1
    m = params.min_points
    if k - i >= m and j - k >= m:
        return k
    (x0, y0), (x1, y1) = pts[i], pts[j]
    ex, ey = x1 - x0, y1 - y0
    chord = np.abs((inner[:, 0] - x0) * ey - (inner[:, 1] - y0) * ex)
    return i + 1 + int(np.argmax(chord))


def test_line_split_points_are_the_numpy_codes():
    from core.lines import DEFAULT_LINE_PARAMS, _Moments, _split_index

    rng = np.random.default_rng(8)
    kinds = set()
    for _ in range(300):
        pts = np.cumsum(rng.normal(0.0, 0.05, (int(rng.integers(3, 60)), 2)), axis=0)
        pts[:, 0] += np.linspace(0.0, 2.0, pts.shape[0])
        i, j = 0, pts.shape[0] - 1
        alpha, d, sigma = _Moments(pts).fit(i, j)
        want = numpy_split_index(pts, i, j, alpha, d, sigma, DEFAULT_LINE_PARAMS)
        assert _split_index(pts, i, j, alpha, d, sigma, DEFAULT_LINE_PARAMS) == want
        kinds.add(want is None)
    assert kinds == {True, False}


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-1.0, 9.0) for _ in range(4)]), min_size=1, max_size=8),
       st.sampled_from([0.05, 0.1, 0.25]), st.integers(0, 3))
def test_map_raster_marks_the_cells_the_numpy_sampling_did(segs, res, pad):
    segs = np.array(segs)
    shape = (int(8.0 / res) + 2 * pad, int(6.0 / res) + 2 * pad)   # some samples fall outside
    assert (lattice_walls(segs, res, pad, shape) == numpy_walls(segs, res, pad, shape)).all()


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.floats(0.0, 0.6), st.integers(0, 2**32 - 1),
       st.sampled_from([0.05, 0.1, 0.3]), st.one_of(st.floats(-0.1, 0.7), st.integers(0, 20)))
def test_cells_near_walls_are_those_scipys_distance_transform_puts_within_the_gate(
        n, m, density, seed, res, gate):
    if isinstance(gate, int):  # a gate exactly at the distance of cells sqrt(gate) apart
        gate = math.sqrt(gate) * res
    occ = np.random.default_rng(seed).random((n, m)) < density
    want = distance_transform_edt(~occ) * res <= gate if occ.any() else np.zeros((n, m), bool)
    assert (near_walls(occ, res, gate) == want).all()


def test_the_map_gates_of_the_ias_floor_are_those_of_the_whole_distance_transform():
    from core.movers import MotionMap
    from robias_console.mapfiles import load_map

    world = load_map(None).world
    grid, movers = LocalGrid(world), MotionMap(world)
    dist = distance_transform_edt(~grid._map) * grid.config.resolution
    assert (grid._map_near == (dist <= grid.config.sonar_map_gate)).all()
    walls = numpy_walls(world.segments, 0.1, 2, movers._wall_near.shape)
    wall_dist = distance_transform_edt(~walls) * 0.1
    assert (movers._wall_near == ~(wall_dist > movers.config.map_gate)).all()
