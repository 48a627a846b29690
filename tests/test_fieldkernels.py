"""The compiled fields (core/fieldkernels.py) are bit-identical to the SciPy computations they
replace: the Euclidean distance transform, the intrinsic cost, Dijkstra's wavefront and its
predecessors (issue 15: speed without a change of behaviour)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from core.gradientconfig import GradientConfig
from core.wavefront import (
    Wavefront,
    cost_from_distance,
    descent_path,
    grid_graph,
    intrinsic_cost,
    navigation_function,
    obstacle_distance,
    updated_cost,
)

RES = 0.1


def scipy_distance(occ: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """obstacle_distance as it was: SciPy's distance transform."""
    if not occ.any():
        return np.full(occ.shape, np.inf)
    d = distance_transform_edt(~occ) * RES
    if margin:
        d -= margin
        np.maximum(d, 0.0, out=d)
    return d


def scipy_wavefront(cost: np.ndarray, goal: tuple[int, int], limit: float = np.inf):
    """navigation_function as it was: scipy.sparse.csgraph.dijkstra on the grid graph."""
    graph = grid_graph(cost.shape)
    graph.set_weights(cost, RES)
    return graph.distances(goal[0] * cost.shape[1] + goal[1], limit, True)


def occupancies(count: int, seed: int):
    """Random windows: scattered cells and wall pieces, some empty, some crowded."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n, m = (int(v) for v in rng.integers(4, 70, 2))
        occ = rng.random((n, m)) < rng.choice([0.0, 0.005, 0.03, 0.15, 0.4])
        for _ in range(int(rng.integers(0, 4))):
            i, j = int(rng.integers(0, n)), int(rng.integers(0, m))
            occ[i, j:j + int(rng.integers(1, m))] = True
        yield rng, occ


def test_obstacle_distance_is_scipys_distance_transform_bit_for_bit():
    for _, occ in occupancies(150, 1):
        for margin in (0.0, 0.05):
            assert np.array_equal(obstacle_distance(occ, RES, margin), scipy_distance(occ, margin))


def test_intrinsic_cost_is_the_cost_of_scipys_distances_bit_for_bit():
    for cfg in (GradientConfig(), GradientConfig(distance_margin=0.05, safe_distance=0.9)):
        for _, occ in occupancies(150, 2):
            ours = intrinsic_cost(occ, RES, cfg)
            theirs = cost_from_distance(scipy_distance(occ, cfg.distance_margin), cfg)
            assert np.array_equal(ours, theirs)


@pytest.mark.parametrize("bounded", [False, True], ids=["whole", "limited"])
def test_wavefront_field_and_predecessors_are_scipys_bit_for_bit(bounded):
    for rng, occ in occupancies(120, 3):
        cost = intrinsic_cost(occ, RES, GradientConfig())
        free = np.argwhere(np.isfinite(cost))
        goal = tuple(int(v) for v in free[rng.integers(len(free))]) if len(free) else (0, 0)
        limit = float(rng.uniform(0.3, 6.0)) if bounded else np.inf
        field, pred = navigation_function(cost, goal, RES, limit, return_predecessors=True)
        their_field, their_pred = scipy_wavefront(cost, goal, limit)
        assert np.array_equal(field, their_field)
        way = np.isfinite(field)
        assert np.array_equal(pred[way], their_pred[way])
        assert (pred[~way] < 0).all()


def test_a_descent_through_tied_cells_takes_scipys_predecessors():
    """Behind a forbidden cell on the axis through the goal the ways around it on either side
    cost the same, bit for bit: the cell behind it has two neighbours at the same distance
    offering it, and which one SciPy keeps depends on its heap (here not the scan's first)."""
    cost = np.zeros((7, 7))
    cost[3, 1] = np.inf
    wave = Wavefront(cost, (3, 3), RES)
    assert wave.ties > 0
    _, their_pred = scipy_wavefront(cost, (3, 3))
    assert np.array_equal(wave.path((3, 0)), descent_path(their_pred, (3, 0)))
    way = np.isfinite(wave.field)
    assert np.array_equal(wave.resolved_predecessors()[way], their_pred[way])


@pytest.mark.parametrize("n", [60, 61, 62])      # rows compared in words, cell by cell
def test_a_cost_updated_from_the_last_window_is_the_whole_transforms_bit_for_bit(n):
    """Windows cut from a floor as a robot moves (shifts of a cell or two) while a few cells
    change: the incremental cost equals the transform of the whole window."""
    rng = np.random.default_rng(4)
    floor = rng.random((140, 140)) < 0.01
    floor[70, 10:120] = True
    floor[20:90, 50] = True
    cfg = GradientConfig()
    i0, j0 = 30, 30
    occ = floor[i0:i0 + n, j0:j0 + n].copy()
    cost = intrinsic_cost(occ, RES, cfg)
    updated = 0
    for _ in range(60):
        di, dj = (int(v) for v in rng.integers(-2, 3, 2))
        i0, j0 = i0 + di, j0 + dj
        for _ in range(int(rng.integers(0, 4))):          # someone walks, a reading flickers
            floor[rng.integers(0, 140), rng.integers(0, 140)] ^= True
        for _ in range(int(rng.integers(0, 2))):          # and one near the window's edge
            floor[i0 + rng.choice([0, 1, n - 1]), j0 + rng.integers(0, n)] ^= True
        now = floor[i0:i0 + n, j0:j0 + n].copy()
        new = updated_cost(occ, cost, (di, dj), now, RES, cfg)
        whole = intrinsic_cost(now, RES, cfg)
        if new is not None:
            updated += 1
            assert np.array_equal(new, whole)
        occ, cost = now, whole
    assert updated > 50


def test_wavefronts_in_threads_at_once_are_each_the_one_alone():
    """The kernels release the GIL and reuse work arrays: each thread has its own."""
    from concurrent.futures import ThreadPoolExecutor

    cases = []
    for rng, occ in occupancies(24, 9):
        cost = intrinsic_cost(occ, RES, GradientConfig())
        free = np.argwhere(np.isfinite(cost))
        if len(free):
            cases.append((cost, tuple(int(v) for v in free[rng.integers(len(free))])))
    alone = [Wavefront(c, g, RES).field for c, g in cases]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda cg: Wavefront(cg[0], cg[1], RES).field, cases * 8))
    assert all(np.array_equal(f, alone[k % len(cases)]) for k, f in enumerate(together))


def test_a_lazy_wavefront_holds_the_whole_ones_values_where_it_has_scanned():
    """Settled as far as a cell, a lazy wavefront's scanned cells hold the costs,
    predecessors and ties of the complete one, the others read inf; completed, it is the
    complete one, bit for bit. Another wavefront started meanwhile (it takes the thread's work
    arrays) does not change what the first one goes on to find."""
    partial = 0
    for rng, occ in occupancies(80, 10):
        cost = intrinsic_cost(occ, RES, GradientConfig())
        free = np.argwhere(np.isfinite(cost))
        if len(free) < 2:
            continue
        goal, probe = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
        limit = float(rng.choice([np.inf, rng.uniform(0.3, 6.0)]))
        whole = Wavefront(cost, goal, RES, limit)
        lazy = Wavefront(cost, goal, RES, limit, lazy=True)
        lazy.settle(*probe)
        assert lazy.field[probe] == whole.field[probe]
        seen = np.isfinite(lazy.field)
        assert np.array_equal(lazy.field[seen], whole.field[seen])
        assert np.isinf(lazy.field[~seen]).all()
        partial += int(seen.sum() < np.isfinite(whole.field).sum())
        if rng.random() < 0.5:
            Wavefront(cost.T.copy(), goal[::-1], RES, lazy=True).settle(*probe[::-1])
        assert np.array_equal(lazy.path(probe), whole.path(probe))
        lazy.complete()
        assert np.array_equal(lazy.field, whole.field)
        way = np.isfinite(whole.field)
        assert np.array_equal(lazy.resolved_predecessors()[way], whole.resolved_predecessors()[way])
        assert lazy.ties == whole.ties
    assert partial > 20


def test_the_range_of_half_costs_is_the_one_a_loop_over_the_doubles_finds():
    """wave_start's bucket width and count come from the least and the greatest finite
    half cost, found on the costs' bits: as the plain loop over the doubles finds them, for
    costs with infinities, without a finite one, and with a sign bit set (-0.0, negative)."""
    from core.fieldkernels import _half_range

    def plain(cost):
        hmin, hmax = np.inf, 0.0
        for c in cost.ravel():
            h = 0.5 + 0.5 * c
            hmin = h if h < hmin else hmin
            hmax = h if hmax < h < np.inf else hmax
        return hmin, hmax

    rng = np.random.default_rng(15)
    for case in range(600):
        cost = rng.uniform(0.0, 5.0, (7, 9))
        if case % 5 == 1:
            cost[rng.random(cost.shape) < 0.5] = np.inf
        elif case % 5 == 2:
            cost[:] = np.inf
        elif case % 5 == 3:
            cost[0, 0] = -0.0
        elif case % 5 == 4:
            cost[1, 1] = -2.0
        assert _half_range(cost) == plain(cost)
