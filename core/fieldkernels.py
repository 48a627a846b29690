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
- :func:`wave_start` and :func:`wave_run` are Dijkstra's algorithm over the 8-connected grid
  with Dial's buckets: every bucket is narrower than the lightest edge, so the nodes of the
  lowest bucket are final and are scanned in any order; the scan stops and goes on at any
  cell (a lazy wavefront). The distances a shortest-path algorithm computes in floating
  point are the unique solution of ``d[v] = min_u fl(d[u] + w(u, v))`` (positive weights,
  monotone rounding), whatever the order of the scan; so they are SciPy's, bit for bit.
- its predecessors are kept during the scan: SciPy keeps for each node the first neighbour,
  in the order of its scan (increasing distance), that gave its final distance (a later
  equal offer does not replace it), i.e. the nearest such neighbour. Where two neighbours at
  the same distance give it, only the heap's order among equals decides; such a node is
  *tied* and the caller asks SciPy for the answer (:class:`core.wavefront.Wavefront`).
- :func:`descend` follows the predecessors from a cell to the goal.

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


WAVE_STATE = 9
"""Size of a resumable wavefront's integer state (:func:`wave_start`): free entry, pending
entries, ties, bucket, scanned cells, cells converted, buckets, source, current entry."""


@njit(cache=True, nogil=True)
def _half_range(cost):  # pragma: no cover - compiled
    """The least ``0.5 + 0.5 * cost`` (``inf`` when there is none) and the greatest finite
    one (at least 0). Costs are found as integers, the bits of doubles of either sign bit 0
    ordering as the doubles do (and compared without branches); where one has its sign bit
    set (negative or ``-0.0``), as doubles."""
    flat = cost.reshape(-1)
    bits = flat.view(np.int64)
    inf = np.int64(0x7FF0000000000000)
    lo = inf
    hi = np.int64(-1)
    for k in range(bits.shape[0]):
        v = bits[k]
        lo = min(lo, v)
        hi = max(hi, v if v < inf else np.int64(-1))
    if lo >= 0:
        pair = np.empty(2, dtype=np.int64)
        pair[0] = min(lo, inf)                  # a NaN (above inf) takes no part
        pair[1] = max(hi, 0)
        c = pair.view(np.float64)
        return 0.5 + 0.5 * c[0], 0.5 + 0.5 * c[1] if hi >= 0 else 0.0
    hmin = np.inf
    hmax = 0.0
    for k in range(flat.shape[0]):
        h = 0.5 + 0.5 * flat[k]
        if h < hmin:
            hmin = h
        if h > hmax and h < np.inf:
            hmax = h
    return hmin, hmax


@njit(cache=True, nogil=True)
def wave_start(cost, gi, gj, step_res, limit, half, dd, fld, separate, state, pred, head,
               nodes, nxt, ist, fst):  # pragma: no cover - compiled
    """Set up a resumable wavefront from cell ``(gi, gj)``: the cheapest path costs from it
    within ``limit`` and the predecessors SciPy keeps, found by :func:`wave_run`.

    The costs are those of the framed grid (a border of forbidden cells, row-major;
    ``fld.reshape(n + 2, m + 2)[1:-1, 1:-1]`` is the field, ``inf`` where there is no way
    within ``limit``, the frame undefined). The predecessors go to ``pred`` (``(n, m)`` flat
    indices ``i * m + j``, int32; ``-9999`` at the source and where there is no way) and
    ``tie[i, j]`` (read only where there is a way, but at the source) is set where two
    neighbours at the same distance both gave the cell its distance: SciPy's choice between
    them depends on its heap. ``nodes`` and ``nxt`` hold at least ``8 * n * m + 1`` entries of
    the buckets' lists. The scan runs on the framed grid (no bounds tests).

    ``half``, ``dd`` (costs as found so far), ``fld`` (the costs of the scanned cells,
    ``inf`` elsewhere; ``separate`` False when it is ``dd`` itself) and ``state`` are
    ``(n + 2) * (m + 2)`` arrays of the framed grid; ``head`` holds the buckets' lists
    (``ist[6]`` of them: when it is shorter nothing is set up and the caller hands a longer
    one); ``ist`` and ``fst`` (inverse bucket width, limit) keep the scan's state for
    :func:`wave_run`.
    """
    n, m = cost.shape
    W = m + 2
    N = (n + 2) * W
    half[:W] = np.inf                               # the frame (slices: filled as blocks)
    half[N - W:N] = np.inf
    dd[:N] = np.inf
    pred[:, :] = -9999
    for i in range(n):
        row = (i + 1) * W
        half[row] = np.inf
        half[row + W - 1] = np.inf
        hrow = half[row + 1:row + 1 + m]
        crow = cost[i]
        for j in range(m):
            hrow[j] = 0.5 + 0.5 * crow[j]
    hmin, hmax = _half_range(cost)
    smin = step_res[0]
    smax = step_res[0]
    for d in range(8):
        smin = min(smin, step_res[d])
        smax = max(smax, step_res[d])
    # buckets half as wide as the lightest edge: a scanned node never improves its own bucket
    width = 0.5 * (2.0 * hmin * smin) * (1.0 - 1e-9)
    if not (width > 0.0 and width < np.inf):
        width = 0.5 * smin
    inv = 1.0 / width
    # every offer lands less than nb buckets after the one being scanned: a circular list
    need = int((2.0 * hmax * smax) * inv) + 3
    nb = 1
    while nb < need:
        nb *= 2
    ist[6] = nb
    if nb > head.shape[0]:
        return
    if separate:
        fld[:N] = np.inf
    state[:N] = 0
    head[:nb] = -1
    src = (gi + 1) * W + gj + 1
    dd[src] = 0.0
    nodes[0] = src
    nxt[0] = -1
    head[0] = 0
    ist[0] = 1        # free entry
    ist[1] = 1        # pending entries
    ist[2] = 0        # ties
    ist[3] = 0        # bucket
    ist[4] = 0        # scanned cells (but the source)
    ist[5] = 0        # of them converted to pred, tie
    ist[7] = src
    ist[8] = -1       # the entry the scan stopped at (-1: at a bucket's start)
    fst[0] = inv
    fst[1] = limit


@njit(cache=True, nogil=True)
def wave_run(half, dd, fld, state, pred, tie, head, nodes, nxt, ppred, ptie, order, ist, fst,
             step_res, m, stop):  # pragma: no cover - compiled
    """Go on with the wavefront of :func:`wave_start` until the framed cell ``stop`` is
    scanned (``-1``: to the end); the scanned cells' predecessors and ties are then in
    ``pred`` and ``tie``. Returns True when the scan is complete.

    The cells are scanned in the order of an uninterrupted scan, so the costs, predecessors
    and ties are the same whenever it stops and goes on (a scanned cell's are final).
    """
    W = m + 2
    off = np.empty(8, dtype=np.int64)               # the OFFSETS in the framed grid
    for d in range(8):
        off[d] = _DI[d] * W + _DJ[d]
    free, pending, ties, k, scans = ist[0], ist[1], ist[2], ist[3], ist[4]
    src = ist[7]
    inv, limit = fst[0], fst[1]
    mask = ist[6] - 1
    e = ist[8]
    stopped = stop >= 0 and state[stop] == 1        # scanned already
    while pending > 0 and not stopped:
        if e < 0:                                   # a new bucket
            slot = k & mask
            e = head[slot]
            head[slot] = -1
        while e >= 0:
            pending -= 1
            u = nodes[e]
            e = nxt[e]
            if state[u] == 1:
                continue
            state[u] = 1
            du = dd[u]
            fld[u] = du
            if u != src:
                order[scans] = u
                scans += 1
                if ptie[u]:
                    ties += 1
            hu = half[u]
            if hu < np.inf:
                for d in range(8):
                    v = u + off[d]
                    if state[v] == 1:
                        continue
                    nv = du + (hu + half[v]) * step_res[d]
                    if not (nv <= limit and nv < np.inf):
                        continue
                    dv = dd[v]
                    if nv < dv:
                        dd[v] = nv
                        ppred[v] = u
                        ptie[v] = False
                        s = int(nv * inv) & mask
                        nodes[free] = v
                        nxt[free] = head[s]
                        head[s] = free
                        free += 1
                        pending += 1
                    elif nv == dv:
                        # SciPy keeps the first offer of the final distance in the order of
                        # its scan, which is by increasing distance: the nearest neighbour's
                        kept = dd[ppred[v]]
                        if du < kept:
                            ppred[v] = u
                            ptie[v] = False
                        elif du == kept:
                            ptie[v] = True
            if u == stop:
                stopped = True
                break
        if e < 0:
            k += 1
    done = pending <= 0
    for q in range(ist[5], scans):
        p = order[q]
        r = ppred[p]
        ri = r // W - 1
        pi = p // W - 1
        pred[pi, p - (pi + 1) * W - 1] = ri * m + (r - (ri + 1) * W - 1)
        tie[pi, p - (pi + 1) * W - 1] = ptie[p]
    ist[0], ist[1], ist[2], ist[3], ist[4], ist[5], ist[8] = free, pending, ties, k, scans, \
        scans, e
    return done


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


@njit(cache=True, nogil=True)
def _row_distances(occ, a, big_r, lo, hi, g):  # pragma: no cover - compiled
    """``g[a, b]`` for ``lo <= b <= hi``: distance (cells) along row ``a`` to its nearest
    occupied cell, capped at ``big_r`` (so only the cells within that are looked at)."""
    m = occ.shape[1]
    last = -big_r
    for b in range(max(lo - big_r, 0), hi + 1):
        if occ[a, b]:
            last = b
        if b >= lo:
            g[a, b] = min(b - last, big_r)
    last = m + big_r
    for b in range(min(hi + big_r, m - 1), lo - 1, -1):
        if occ[a, b]:
            last = b
        if b <= hi and last - b < g[a, b]:
            g[a, b] = last - b


@njit(cache=True, nogil=True)
def _gone(flag, span, cost, table, xa, xb, r):  # pragma: no cover - compiled
    """Occupied cell ``(xa, xb)`` (maybe outside the window) went: flag the cells it may have
    been the nearest occupied cell of -- its squared distance ``d2`` has their cost,
    ``table[d2] == cost``; but farther ones (the table's last cost) stay that far. ``span``
    holds each row's first and last flagged column."""
    n, m = cost.shape
    cap = table.shape[0] - 1
    far = table[cap]
    for a in range(max(xa - r, 0), min(xa + r + 1, n)):
        da = (a - xa) * (a - xa)
        for b in range(max(xb - r, 0), min(xb + r + 1, m)):
            d2 = da + (b - xb) * (b - xb)
            c = cost[a, b]
            if d2 < cap and flag[a, b] == 0 and c != far and table[d2] == c:
                flag[a, b] = 1
                span[a, 0] = min(span[a, 0], b)
                span[a, 1] = max(span[a, 1], b)


@njit(cache=True, nogil=True)
def _came(flag, cost, table, xa, xb, r):  # pragma: no cover - compiled
    """Occupied cell ``(xa, xb)`` appeared: a cell ``d2`` squared cells from it is at most
    that far, so its cost is at least ``table[d2]`` (the table falls with the distance)."""
    n, m = cost.shape
    cap = table.shape[0] - 1
    for a in range(max(xa - r, 0), min(xa + r + 1, n)):
        da = (a - xa) * (a - xa)
        for b in range(max(xb - r, 0), min(xb + r + 1, m)):
            d2 = da + (b - xb) * (b - xb)
            if d2 < cap and flag[a, b] == 0 and table[d2] > cost[a, b]:
                cost[a, b] = table[d2]


@njit(cache=True, nogil=True)
def _changed_cells(x, y, off, t0, t1, out):  # pragma: no cover - compiled
    """``out[1:out[0] + 1]``: the ``k`` of ``x[t0:t1]`` that differ from ``y[k + off]``."""
    count = 0
    for k in range(t0, t1):
        if x[k] != y[k + off]:
            count += 1
            out[count] = k
    out[0] = count


@njit(cache=True, nogil=True)
def _changed_words(x, y, off, t0, t1, out):  # pragma: no cover - compiled
    """``out[1:out[0] + 1]``: the 8-byte words ``t`` of ``x[t0:t1]`` whose bytes differ from
    those of ``y`` ``off`` bytes on (a word of ``y`` when ``off`` is a multiple of 8, else
    made of two: the bytes of a little-endian word, shifted)."""
    q = off // 8
    rem = off - 8 * q
    count = 0
    if rem == 0:
        for t in range(t0, t1):
            if x[t] != y[t + q]:
                count += 1
                out[count] = t
    else:
        lo = np.uint64(8 * rem)
        hi = np.uint64(64 - 8 * rem)
        for t in range(t0, t1):
            if x[t] != (y[t + q] >> lo) | (y[t + q + 1] << hi):
                count += 1
                out[count] = t
    out[0] = count


@njit(cache=True, nogil=True)
def cost_update(prev_occ, prev_cost, di, dj, occ, table, max_changed, cost):  # pragma: no cover
    """The intrinsic cost of ``occ`` into ``cost`` from the last window's: ``prev_occ`` and
    ``prev_cost`` of the window ``(di, dj)`` cells back (new cell ``(a, b)`` was
    ``(a + di, b + dj)``), recomputing only the cells whose cost may have changed.

    ``table`` is :func:`core.wavefront.cost_table`'s: ``R * R + 1`` costs of the squared
    distances (cells) to the nearest obstacle, falling (not rising) with it, the last one
    that of every cell ``R`` or more cells from its nearest obstacle; so a cell's cost
    depends only on the cells within ``R - 1`` of it (each axis). A kept cell's cost is that
    of the last window but where an occupied cell within reach appeared (its cost is then at
    least that of the new one's distance: taken at once) or went (changed, or left the window)
    while it may have been the nearest one (the cost of its distance is the cell's): those are
    recomputed, exactly (the squared distance capped at ``R * R``), as are the cells that came
    into the window. Which of them comes first does not matter: a cell an appearing one came
    nearer to is right whether it is recomputed or not. Returns False, leaving ``cost``
    undefined, when more than ``max_changed`` cells of the overlap changed. Rows of the
    overlap are first compared without branches (most are unchanged).
    """
    n, m = occ.shape
    cap = table.shape[0] - 1
    big_r = int(np.sqrt(cap) + 0.5)
    r = big_r - 1
    flag = np.zeros((n, m), dtype=np.uint8)     # 1: recompute
    span = np.empty((n, 2), dtype=np.int64)    # each row's first and last flagged column
    span[:, 0] = m
    span[:, 1] = -1
    a_lo, a_hi = max(0, -di), min(n, n - di)   # the overlap, in this window's cells
    b_lo, b_hi = max(0, -dj), min(m, m - dj)
    for a in range(n):
        lo, hi = 0, m                          # a row that came in
        if a_lo <= a < a_hi:
            cost[a, b_lo:b_hi] = prev_cost[a + di, b_lo + dj:b_hi + dj]
            lo, hi = (0, b_lo) if b_lo > 0 else (b_hi, m)   # its columns that came in
        if lo < hi:
            span[a, 0], span[a, 1] = lo, hi - 1
            for b in range(lo, hi):
                flag[a, b] = 1
    # the cells that came in occupied, the overlap's changes, the occupied cells that left
    for a in range(n):
        lo, hi = 0, m
        if a_lo <= a < a_hi:
            lo, hi = (0, b_lo) if b_lo > 0 else (b_hi, m)
        for b in range(lo, hi):
            if occ[a, b]:
                _came(flag, cost, table, a, b, r)
    changed = 0
    x = occ.reshape(-1).view(np.uint8)
    y = prev_occ.reshape(-1).view(np.uint8)
    off = di * m + dj                          # new flat cell k was old flat cell k + off
    k0, k1 = a_lo * m + b_lo, (a_hi - 1) * m + b_hi
    w = 8 if x.shape[0] % 8 == 0 else 1        # compared in words of 8 cells (most are the
    t0 = (k0 + w - 1) // w                     # same), or cell by cell
    t1 = max(k1 // w, t0)
    changed_at = np.empty(t1 - t0 + 1, dtype=np.int64)
    if w == 8:
        _changed_words(x.view(np.uint64), y.view(np.uint64), off, t0, t1, changed_at)
    else:
        _changed_cells(x, y, off, t0, t1, changed_at)
    for e in range(-2, changed_at[0]):        # the cells before and after the words, then
        if e == -2:                            # those of the words that differ
            lo, hi = k0, min(t0 * w, k1)
        elif e == -1:
            lo, hi = max(t1 * w, k0), k1
        else:
            lo, hi = changed_at[e + 1] * w, changed_at[e + 1] * w + w
        for k in range(lo, hi):
            a, b = k // m, k % m
            if b_lo <= b < b_hi and x[k] != y[k + off]:
                changed += 1
                if changed > max_changed:
                    return False
                if x[k]:
                    _came(flag, cost, table, a, b, r)
                else:
                    _gone(flag, span, cost, table, a, b, r)
    pn, pm = prev_occ.shape
    for p in range(pn):
        a = p - di
        q_lo, q_hi = 0, pm                     # a row that left
        if 0 <= a < n:
            q_lo, q_hi = (0, dj) if dj > 0 else (pm + dj, pm)   # its columns that did
        for q in range(q_lo, q_hi):
            if prev_occ[p, q]:
                _gone(flag, span, cost, table, a, q - dj, r)
    # the flagged cells, exactly: the nearest along j of the rows within reach (each row's
    # distances found once, over the columns the flagged cells within reach of it read)
    g = np.empty((n, m), dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    for a in range(n):
        for b in range(span[a, 0], span[a, 1] + 1):
            if flag[a, b] == 0:
                continue
            best = cap
            for q in range(max(a - r, 0), min(a + r + 1, n)):
                if not done[q]:
                    lo, hi = m, -1
                    for p in range(max(q - r, 0), min(q + r + 1, n)):
                        lo = min(lo, span[p, 0])
                        hi = max(hi, span[p, 1])
                    _row_distances(occ, q, big_r, lo, hi, g)
                    done[q] = True
                gq = g[q, b]
                if gq < big_r:
                    s = (q - a) * (q - a) + gq * gq
                    if s < best:
                        best = s
            cost[a, b] = table[best]
    return True
