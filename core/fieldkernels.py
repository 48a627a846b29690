"""Compiled kernels of the gradient method's fields (:mod:`core.wavefront`): the squared
distance transform, the wavefront and its predecessors.

NumPy's and SciPy's per-call overhead and the Fibonacci heap of
``scipy.sparse.csgraph.dijkstra`` made these the largest part of a navigator cycle; the loops
below are compiled by numba (``cache=True``: compiled once per machine, loaded in a few
milliseconds afterwards). They are exact, so their results are bit-identical to the former
SciPy ones:

- :func:`squared_edt` is the exact squared Euclidean distance transform (Felzenszwalb and
  Huttenlocher's lower envelope of parabolas, in integers), the squared distances SciPy's
  ``distance_transform_edt`` takes the root of.
- :func:`wavefront` is Dijkstra's algorithm over the 8-connected grid with Dial's buckets:
  every bucket is narrower than the lightest edge, so the nodes of the lowest bucket are final
  and are scanned in any order. The distances a shortest-path algorithm computes in floating
  point are the unique solution of ``d[v] = min_u fl(d[u] + w(u, v))`` (positive weights,
  monotone rounding), whatever the order of the scan; so they are SciPy's, bit for bit.
- :func:`predecessors` derives the predecessors from the distances: SciPy keeps for each node
  the first neighbour, in the order of the scan (increasing distance), that gave its final
  distance (a later equal offer does not replace it). Where two neighbours at the same
  distance give it, only the heap's order among equals decides; such a node is *ambiguous*
  and the caller asks SciPy for the answer.

Arrays are ``(n, m)`` indexed ``[i, j]``; node ``i * m + j`` is cell ``(i, j)``; the 8
directions are :data:`core.wavefront.OFFSETS`. Weights are those of
:meth:`core.wavefront.GridGraph.set_weights`, operation for operation: with
``half = 0.5 + 0.5 * cost``, the edge ``a -> b`` of direction ``d`` weighs
``(half[a] + half[b]) * step_res[d]`` (``inf`` when either cell is forbidden).

>>> occ = np.zeros((1, 5), dtype=np.bool_); occ[0, 0] = True
>>> sq = np.empty((1, 5), dtype=np.int64); squared_edt(occ, sq)
>>> sq.tolist()
[[0, 1, 4, 9, 16]]
"""

from __future__ import annotations

import numpy as np
from numba import njit

NO_OBSTACLE = np.int64(1) << 62
"""Squared distance reported where a window holds no occupied cell at all."""

_DI = np.array([-1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
_DJ = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)


@njit(cache=True, nogil=True)
def squared_edt(occ, out):  # pragma: no cover - compiled
    """``out[i, j]``: the squared distance (cells) from ``(i, j)`` to the nearest ``True`` of
    ``occ``, ``NO_OBSTACLE`` everywhere when ``occ`` has none. Exact (integers)."""
    n, m = occ.shape
    big = NO_OBSTACLE
    # along j: distance to the nearest occupied cell of the row (big: none)
    g = np.empty((n, m), dtype=np.int64)
    for i in range(n):
        last = -1
        for j in range(m):
            if occ[i, j]:
                last = j
            g[i, j] = j - last if last >= 0 else big
        last = -1
        for j in range(m - 1, -1, -1):
            if occ[i, j]:
                last = j
            if last >= 0 and last - j < g[i, j]:
                g[i, j] = last - j
    # along i: lower envelope of the parabolas (i - q)^2 + g[q, j]^2 of the rows that have one
    v = np.empty(n, dtype=np.int64)
    z = np.empty(n + 1, dtype=np.float64)
    f = np.empty(n, dtype=np.int64)
    for j in range(m):
        k = -1
        for q in range(n):
            if g[q, j] >= big:
                continue
            fq = g[q, j] * g[q, j]
            f[q] = fq
            if k < 0:
                k = 0
                v[0] = q
                z[0] = -np.inf
                z[1] = np.inf
                continue
            p = v[k]
            s = ((fq + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
            while s <= z[k]:                  # z[0] = -inf: k never falls below 0
                k -= 1
                p = v[k]
                s = ((fq + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
            k += 1
            v[k] = q
            z[k] = s
            z[k + 1] = np.inf
        if k < 0:
            for i in range(n):
                out[i, j] = big
            continue
        k = 0
        for i in range(n):
            while z[k + 1] < i:
                k += 1
            p = v[k]
            out[i, j] = (i - p) * (i - p) + f[p]


@njit(cache=True, nogil=True)
def cost_of_squared(sq, table, out):  # pragma: no cover - compiled
    """``out = table[sq]`` where ``sq < table.size``, else the table's last value."""
    n, m = sq.shape
    k = table.shape[0]
    far = table[k - 1]
    for i in range(n):
        for j in range(m):
            s = sq[i, j]
            out[i, j] = table[s] if s < k else far


@njit(cache=True, nogil=True)
def wavefront(cost, gi, gj, step_res, limit, dist, pred, tie, nodes, nxt):  # pragma: no cover
    """Cheapest path costs from cell ``(gi, gj)`` into ``dist`` (``inf``: none within ``limit``),
    and the predecessors SciPy keeps into ``pred`` (flat indices, int32; ``-9999`` at the
    source and where ``dist`` is ``inf``).

    ``tie[i, j]`` (read only where ``dist`` is finite) is set where two neighbours at the same
    distance both gave the cell its distance: SciPy's choice between them depends on its heap.
    ``nodes`` and ``nxt`` are work arrays of at least ``8 * n * m + 1`` int64 (the entries of
    the buckets' lists). Returns the number of tied cells.
    """
    n, m = cost.shape
    half = np.empty((n, m))
    hmin = np.inf
    hmax = 0.0
    for i in range(n):
        for j in range(m):
            h = 0.5 + 0.5 * cost[i, j]
            half[i, j] = h
            dist[i, j] = np.inf
            pred[i, j] = -9999
            if h < np.inf and h > hmax:
                hmax = h
            if h < hmin:
                hmin = h
    smin = step_res[0]
    smax = step_res[0]
    for d in range(8):
        smin = min(smin, step_res[d])
        smax = max(smax, step_res[d])
    # buckets half as wide as the lightest edge: a scanned node never improves its own bucket
    width = 0.5 * (2.0 * hmin * smin) * (1.0 - 1e-9)
    if not (width > 0.0 and width < np.inf):
        width = 0.5 * smin
    # every offer lands less than nb buckets after the one being scanned: a circular list
    nb = int((2.0 * hmax * smax) / width) + 3
    head = np.full(nb, -1, dtype=np.int64)
    scanned = np.zeros((n, m), dtype=np.bool_)
    source = gi * m + gj
    dist[gi, gj] = 0.0
    nodes[0] = gi * m + gj
    nxt[0] = -1
    head[0] = 0
    free = 1
    pending = 1
    ties = 0
    k = 0
    while pending > 0:
        slot = k % nb
        e = head[slot]
        head[slot] = -1
        while e >= 0:
            pending -= 1
            node = nodes[e]
            e = nxt[e]
            i = node // m
            j = node - i * m
            if scanned[i, j]:
                continue
            scanned[i, j] = True
            if node != source and tie[i, j]:
                ties += 1
            du = dist[i, j]
            hu = half[i, j]
            if not hu < np.inf:
                continue
            for d in range(8):
                a = i + _DI[d]
                b = j + _DJ[d]
                if a < 0 or a >= n or b < 0 or b >= m or scanned[a, b]:
                    continue
                nv = du + (hu + half[a, b]) * step_res[d]
                if not (nv <= limit and nv < np.inf):
                    continue
                if nv < dist[a, b]:
                    dist[a, b] = nv
                    pred[a, b] = node
                    tie[a, b] = False
                    s = int(nv / width) % nb
                    nodes[free] = a * m + b
                    nxt[free] = head[s]
                    head[s] = free
                    free += 1
                    pending += 1
                elif nv == dist[a, b]:
                    # SciPy keeps the first offer of the final distance in the order of its
                    # scan, which is by increasing distance: the nearest neighbour's
                    q = pred[a, b]
                    kept = dist[q // m, q - (q // m) * m]
                    if du < kept:
                        pred[a, b] = node
                        tie[a, b] = False
                    elif du == kept:
                        tie[a, b] = True
        k += 1
    return ties


@njit(cache=True, nogil=True)
def descend(pred, tie, start, max_steps, out):  # pragma: no cover - compiled
    """Follow the flat ``pred`` from flat cell ``start`` into ``out`` (flat cells, start
    included) for at most ``max_steps`` steps; returns the count, negated when a cell of the
    flat ``tie`` was left (its predecessor is SciPy's to tell)."""
    p = start
    out[0] = p
    count = 1
    crossed = False
    for _ in range(max_steps):
        q = pred[p]
        if q < 0:
            break
        if tie[p]:
            crossed = True
        p = q
        out[count] = p
        count += 1
    return -count if crossed else count
