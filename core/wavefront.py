"""The gradient method's fields: intrinsic cost, navigation function and its descent.

On the robot-centred window of :mod:`core.localgrid` (arrays indexed ``[ix, iy]``):

1. **Intrinsic cost** of each cell from its distance ``d`` to the nearest obstacle: infinite
   when ``d < robot_radius`` (the robot would touch it), falling smoothly to zero at
   ``safe_distance``: ``cost = cost_scale * ((safe - d) / (safe - radius)) ** cost_exponent``.
2. **Navigation function** ``N``: the cheapest cost of a path from each cell to the goal cell,
   over the 8-connected grid, where a step of length ``L`` between cells ``a`` and ``b`` costs
   ``L * (1 + (cost[a] + cost[b]) / 2)`` -- path length plus intrinsic cost along the way. It
   is a wavefront from the goal (Dijkstra over a cached grid graph; only the weights change).
3. **Descent**: the direction of ``-grad N`` at a point, and the descent path along the
   wavefront's predecessors.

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

import functools
import math
import threading
import weakref

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from core import fieldkernels as fk
from core.gradientconfig import GradientConfig

OFFSETS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
"""The 8 neighbours of a cell, in the order of a :class:`GridGraph`'s edge slots."""
_STEP = np.array([math.hypot(di, dj) for di, dj in OFFSETS])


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
    occ = np.ascontiguousarray(occ, dtype=bool)
    if not occ.any():
        return np.full(occ.shape, np.inf)
    sq = np.empty(occ.shape, dtype=np.int64)
    fk.squared_edt(occ, sq)            # exact: the squares SciPy's distance_transform_edt roots
    d = np.sqrt(sq.astype(float))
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

    ``cost_from_distance(obstacle_distance(occ, cell, config.distance_margin), config)``, bit
    for bit, but computed from the squared distances in cells through a table of the costs
    of the few squared distances below the safe distance (:func:`cost_table`).
    """
    cfg = config or GradientConfig()
    occ = np.ascontiguousarray(occ, dtype=bool)
    sq = np.empty(occ.shape, dtype=np.int64)
    fk.squared_edt(occ, sq)
    cost = np.empty(occ.shape)
    fk.cost_of_squared(sq, cost_table(float(cell), cfg), cost)
    return cost


def updated_cost(prev_occ: np.ndarray, prev_cost: np.ndarray, shift: tuple[int, int],
                 occ: np.ndarray, cell: float, config: GradientConfig,
                 max_changed: int = 32) -> np.ndarray | None:
    """:func:`intrinsic_cost` of ``occ``, bit for bit, from that of the last window.

    ``prev_occ`` and ``prev_cost`` are the occupancy and cost of the last window, ``shift``
    the lattice cells from it to this one (``cell0`` now less ``cell0`` then). Only the cells
    near what changed are recomputed (:func:`core.fieldkernels.cost_update`). ``None`` when
    the windows differ in shape, lie far apart or more than ``max_changed`` cells changed:
    then the whole transform is cheaper.

    >>> occ = np.zeros((40, 40), dtype=bool); occ[20, 5:30] = True
    >>> cfg = GradientConfig()
    >>> before = intrinsic_cost(occ, 0.1, cfg)
    >>> now = occ.copy(); now[3, 3] = True
    >>> bool(np.array_equal(updated_cost(occ, before, (0, 0), now, 0.1, cfg),
    ...                     intrinsic_cost(now, 0.1, cfg)))
    True
    """
    n, m = occ.shape
    di, dj = int(shift[0]), int(shift[1])
    if prev_occ.shape != occ.shape or abs(di) > n // 4 or abs(dj) > m // 4:
        return None
    cost = np.empty((n, m))
    if not fk.cost_update(prev_occ, prev_cost, di, dj, np.ascontiguousarray(occ, dtype=bool),
                          cost_table(float(cell), config), int(max_changed), cost):
        return None
    return cost


@functools.lru_cache(maxsize=16)
def cost_table(cell: float, config: GradientConfig) -> np.ndarray:
    """The intrinsic cost of a cell ``k`` squared cells from its nearest obstacle, ``[k]``.

    Computed by :func:`obstacle_distance`'s and :func:`cost_from_distance`'s own arithmetic on
    ``sqrt(k)``, for every ``k`` up to the first one past ``safe_distance`` (whose cost, 0, is
    that of every farther cell and of a window without obstacles). Read-only.

    >>> cost_table(0.1, GradientConfig())[[0, 7, 8, 49]].round(3).tolist()
    [inf, inf, 3.765, 0.0]
    """
    reach = int(math.ceil((config.safe_distance + config.distance_margin) / cell)) + 2
    k = np.arange(reach * reach + 1)
    d = np.sqrt(k.astype(float))
    d *= cell
    if config.distance_margin:
        d -= config.distance_margin
        np.maximum(d, 0.0, out=d)
    table = cost_from_distance(d, config)
    far = cost_from_distance(np.array([np.inf]), config)[0]
    if table[-1] != far:
        raise ValueError("cost_table: the cost does not vanish at the safe distance")
    table.setflags(write=False)
    return table


# --------------------------------------------------------------------------- navigation function
class GridGraph:
    """The 8-connected graph of an ``(n, m)`` grid as a CSR matrix whose structure is built once.

    Node ``i * m + j`` is cell ``(i, j)``; every node has 8 edge slots in the order of
    ``OFFSETS``; slots leaving the grid point at the node itself with infinite weight (no
    edge). :meth:`navigation_function` rewrites only the weights in place.
    """

    def __init__(self, shape: tuple[int, int]) -> None:
        n, m = shape
        self.shape = (n, m)
        node = np.arange(n * m, dtype=np.int32).reshape(n, m)
        indices = np.repeat(node[:, :, None], 8, axis=2)
        self._slices = []
        for d, (di, dj) in enumerate(OFFSETS):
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

    def set_weights(self, cost: np.ndarray, resolution: float) -> None:  # SciPy's weights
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
    wave = Wavefront(cost, goal_cell, resolution, limit)
    if not return_predecessors:
        return wave.field
    return wave.field, wave.resolved_predecessors()


class Wavefront:
    """The navigation function from a goal cell and the predecessors of its descent.

    Computed by the compiled :func:`core.fieldkernels.wave_run`, bit-identical to Dijkstra's
    algorithm of ``scipy.sparse.csgraph`` (distances and predecessors) except where two
    neighbours at the same distance offer a cell its distance: which one SciPy keeps depends
    on its Fibonacci heap. Such *tied* cells are rare (symmetric ways); a descent that passes
    one (:meth:`path`) asks SciPy, once, for the predecessors of all of them.

    A ``lazy`` wavefront scans only as far as it is asked (:meth:`settle`, :meth:`path`;
    :meth:`complete` scans the rest): the cells scanned so far hold their final costs,
    predecessors and ties, the others read ``inf``. The gradient needs the cost at the robot
    and the way from it, which lie well inside the bound it sets (:mod:`core.gradient`).

    Attributes
    ----------
    field : np.ndarray
        ``(n, m)`` path costs to the goal (m), ``inf`` where there is none within ``limit``
        (read-only; a lazy wavefront's: of the cells scanned so far).
    ties : int
        How many cells are tied (of those scanned so far).

    >>> w = Wavefront(np.zeros((4, 3)), (0, 0), 1.0)
    >>> w.path((3, 2)).tolist(), round(float(w.field[3, 2]), 3)
    ([[3, 2], [2, 1], [1, 0], [0, 0]], 3.828)
    >>> lazy = Wavefront(np.zeros((4, 3)), (0, 0), 1.0, lazy=True)
    >>> lazy.settle(1, 1); bool(np.isinf(lazy.field[3, 2])), float(lazy.field[1, 1]) > 0
    (True, True)
    >>> lazy.complete(); bool(np.array_equal(lazy.field, w.field))
    True
    """

    def __init__(self, cost: np.ndarray, goal_cell: tuple[int, int], resolution: float = 1.0,
                 limit: float = math.inf, lazy: bool = False) -> None:
        cost = np.ascontiguousarray(cost, dtype=float)
        gi, gj = int(goal_cell[0]), int(goal_cell[1])
        n, m = cost.shape
        if not (0 <= gi < n and 0 <= gj < m):
            raise ValueError(f"goal cell {goal_cell} outside the {n}x{m} grid")
        if not limit >= 0:
            raise ValueError("limit must be >= 0")
        self._args = (cost, gi * m + gj, float(resolution), float(limit))
        self._goal = (gi, gj)
        self._lazy = bool(lazy)
        big = (n + 2) * (m + 2)                    # the kernel's grid has a border
        self._framed = np.empty(big)
        self._pred = np.empty((n, m), dtype=np.int32)
        self._tie = np.empty((n, m), dtype=bool)
        self._ist = np.zeros(fk.WAVE_STATE, dtype=np.int64)
        self._fst = np.zeros(2)
        self._steps = _step_res(float(resolution))
        self._head = np.empty(64, dtype=np.int64)
        self._done = False
        self._resolved = False
        self.field = self._framed.reshape(n + 2, m + 2)[1:-1, 1:-1]
        self.field.setflags(write=False)
        self._start(_wave_work(big))
        if not lazy:
            self.complete()

    def _start(self, work: _WaveWork) -> None:
        """Set the scan up on ``work`` (this thread's work arrays, or this wavefront's own)."""
        cost, _, _, limit = self._args
        gi, gj = self._goal
        work.owner = weakref.ref(self)
        self._work = work
        dd = work.dd if self._lazy else self._framed
        args = (cost, gi, gj, self._steps, limit, work.half, dd, self._framed, self._lazy,
                work.state, self._pred)
        fk.wave_start(*args, self._head, work.nodes, work.nxt, self._ist, self._fst)
        if self._ist[6] > self._head.shape[0]:     # more buckets than the first guess
            self._head = np.empty(int(self._ist[6]), dtype=np.int64)
            fk.wave_start(*args, self._head, work.nodes, work.nxt, self._ist, self._fst)

    @property
    def ties(self) -> int:
        return int(self._ist[2])

    def _run(self, stop: int) -> None:
        work = self._work
        if work.owner() is not self:
            # another wavefront of this thread took the work arrays (or this is another
            # thread): scan again from the goal on arrays of its own, to the same answers
            work = _WaveWork(work.size)
            self._start(work)
        dd = work.dd if self._lazy else self._framed
        self._done = bool(fk.wave_run(work.half, dd, self._framed, work.state, self._pred,
                                      self._tie, self._head, work.nodes, work.nxt, work.ppred,
                                      work.ptie, work.order, self._ist, self._fst, self._steps,
                                      self.field.shape[1], stop))
        if self._done:
            self._resolved = self.ties == 0
            work.owner = _nobody
            self._work = None

    def settle(self, i: int, j: int) -> None:
        """Scan until cell ``(i, j)`` holds its final cost (or the wavefront is complete)."""
        if not self._done:
            stop = (int(i) + 1) * (self.field.shape[1] + 2) + int(j) + 1
            if not self._framed[stop] < math.inf:   # a lazy field is finite where scanned
                self._run(stop)

    def complete(self) -> None:
        """Scan every cell within the limit: the whole field."""
        if not self._done:
            self._run(-1)

    def resolved_predecessors(self) -> np.ndarray:
        """``(n, m)`` int32 flat index (``i * m + j``) of the next cell towards the goal of
        every cell; negative at the goal and where there is no way (read-only)."""
        self.complete()
        if not self._resolved:
            cost, source, resolution, limit = self._args
            with _GRAPH_LOCK:                  # the cached graph's weights are shared
                graph = grid_graph(cost.shape)
                graph.set_weights(cost, resolution)
                _, theirs = graph.distances(source, limit, True)
            tied = self._tie & np.isfinite(self.field)
            self._pred[tied] = theirs[tied]
            self._tie[...] = False
            self._resolved = True
        out = self._pred.view()                # read-only; the kernels see one array type
        out.setflags(write=False)
        return out

    def path(self, start: tuple[int, int], max_steps: int = 100_000) -> np.ndarray:
        """The cells ``(K, 2)`` of the cheapest way from ``start`` to the goal, both included
        (:func:`descent_path` of the predecessors); just ``[start]`` without a way."""
        n, m = self.field.shape
        self.settle(start[0], start[1])       # the way on from it is scanned before it
        out = _path_work(max_steps + 1)
        first = int(start[0]) * m + int(start[1])
        k = fk.descend(self._pred.ravel(), self._tie.ravel(), first, max_steps, out)
        if k < 0:
            self.resolved_predecessors()
            k = fk.descend(self._pred.ravel(), self._tie.ravel(), first, max_steps, out)
        a = out[:k]
        cells = np.empty((k, 2), dtype=np.int64)
        np.floor_divide(a, m, out=cells[:, 0])
        np.subtract(a, cells[:, 0] * m, out=cells[:, 1])
        return cells


_GRAPH_LOCK = threading.Lock()
_SCRATCH = threading.local()
"""Work arrays reused from call to call, one set per thread: the kernels release the GIL, and
a Dask worker may run several sessions in threads of one process."""


def _scratch(name: str, size: int) -> np.ndarray:
    arrays = _SCRATCH.__dict__.setdefault("arrays", {})
    a = arrays.get(name)
    if a is None or a.shape[-1] < size:
        a = arrays[name] = np.empty((2, size), dtype=np.int64)
    return a


class _WaveWork:
    """The work arrays of a wavefront's scan over a framed grid of ``size`` cells: its
    costs so far, half costs, states, tentative predecessors and ties, scan order and bucket
    lists. ``owner`` (a weak reference) is the lazy wavefront that may still go on with them."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.half = np.empty(size)
        self.dd = np.empty(size)
        self.state = np.empty(size, dtype=np.uint8)
        self.ppred = np.empty(size, dtype=np.int64)
        self.ptie = np.empty(size, dtype=bool)
        self.order = np.empty(size, dtype=np.int64)
        self.nodes = np.empty(8 * size + 1, dtype=np.int64)
        self.nxt = np.empty(8 * size + 1, dtype=np.int64)
        self.owner = _nobody


def _nobody() -> None:
    return None


def _wave_work(size: int) -> _WaveWork:
    """This thread's wavefront work arrays for a framed grid of ``size`` cells."""
    works = _SCRATCH.__dict__.setdefault("waves", {})
    work = works.get(size)
    if work is None:
        work = works[size] = _WaveWork(size)
    return work


def _path_work(size: int) -> np.ndarray:
    """This thread's work array for a descent of up to ``size`` cells."""
    return _scratch("path", size)[0]


@functools.lru_cache(maxsize=8)
def _step_res(resolution: float) -> np.ndarray:
    """The lengths of the 8 steps in metres, as :meth:`GridGraph.set_weights` computes them."""
    out = np.array([step * resolution for step in _STEP])
    out.setflags(write=False)
    return out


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
    for di, dj in OFFSETS:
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
