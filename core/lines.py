"""Line extraction from a laser scan: blocks, total-least-squares lines, Gutmann's split.

The scan (ranges along ``core.frames.LASER_ANGLES``, ``inf`` = no return) becomes points in
the robot frame (x forward, y left, metres; the laser sits at the robot's origin). Points are
grouped into *blocks* wherever two consecutive returns are farther apart than a threshold or a
beam has no return; blocks with too few points are dropped. Each block is fitted with the
total-least-squares line in Hesse normal form::

    x cos(alpha) + y sin(alpha) - d = 0,   d >= 0

    alpha   = 1/2 atan2(-2 Sxy, Syy - Sxx)
    d       = xm cos(alpha) + ym sin(alpha)
    sigma^2 = 1/2 (Sxx + Syy - sqrt(4 Sxy^2 + (Syy - Sxx)^2))

where ``xm, ym`` are the means and ``Sxx, Syy, Sxy`` the central second moments *divided by
n*, so that ``sigma`` is the RMS orthogonal distance of the points from the line (m), a figure
independent of the number of points. The normal ``(cos alpha, sin alpha)`` points from the
robot to the line, i.e. into the solid behind the surface the laser saw.

When ``sigma > sigma_max`` -- or a single point lies farther than ``split_distance`` from the
line -- the block is split at its interior point farthest from the fitted line (thesis
3.4.3.3.2). When that split would leave a piece too small to keep -- the
regression line of an L-shape with one short arm runs closest to the long arm, so the
farthest point is the tip of the short arm -- the point farthest from the chord between the
block's end points is used instead, which is the corner. The split point itself goes to
neither piece. Pieces are filtered by size again and processed recursively. Lines split from
the same block next to each other are *connected* (``prev``/``next``): two connected lines at
about 90 degrees make a corner.

All scatter sums come from cumulative sums over the scan, so fitting any index range is O(1).

Examples
--------
>>> import numpy as np
>>> from core.frames import LASER_ANGLES, LASER_MAX_RANGE
>>> r = np.full(LASER_ANGLES.shape, np.inf)
>>> front = np.abs(LASER_ANGLES) < 0.5          # a wall 2 m ahead, seen over +-0.5 rad
>>> r[front] = 2.0 / np.cos(LASER_ANGLES[front])
>>> (seg,) = extract_lines(r)
>>> round(seg.d, 6), round(seg.alpha, 6), seg.n
(2.0, 0.0, 115)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core import linekernels as lk
from core.frames import LASER_ANGLES, LASER_MAX_RANGE
from core.geometry import wrap_angle

_LASER_COS, _LASER_SIN = np.cos(LASER_ANGLES), np.sin(LASER_ANGLES)
"""The beams' cosines and sines (NumPy's, as :func:`scan_points` computes them)."""
_LASER_COS.setflags(write=False)
_LASER_SIN.setflags(write=False)


@dataclass(frozen=True, slots=True)
class LineParams:
    """Parameters of the line extraction.

    Attributes
    ----------
    gap : float
        Largest distance (m) between consecutive returns inside one block.
    min_points : int
        Blocks (and split pieces) with fewer points are dropped.
    sigma_max : float
        Largest RMS orthogonal distance (m) of a block's points that still counts as a line.
    split_distance : float
        A block is also split when one of its points lies farther than this (m) from its
        line: a few points of a door jamb or a wall behind barely move ``sigma`` but bend
        the line.
    max_range : float
        Returns at or beyond this range (m) count as no return.
    """

    gap: float = 0.25
    min_points: int = 4
    sigma_max: float = 0.012
    split_distance: float = 0.025
    max_range: float = LASER_MAX_RANGE


DEFAULT_LINE_PARAMS = LineParams()


@dataclass(frozen=True, slots=True)
class LineSegment:
    """A line fitted to a run of scan points, in the robot frame.

    Attributes
    ----------
    alpha : float
        Direction of the line's normal (rad, robot frame), pointing from the robot to the line.
    d : float
        Distance of the line from the robot (m), ``>= 0``.
    sigma : float
        RMS orthogonal distance of the points from the line (m).
    n : int
        Number of points fitted.
    first, last : int
        Beam indices of the first and last point (inclusive; scan order, right to left).
    start, end : tuple[float, float]
        The first and last point projected onto the line (m, robot frame).
    length : float
        Distance between ``start`` and ``end`` (m).
    block : int
        Number of the block (0-based, scan order) the line comes from.
    parent : tuple[int, int] | None
        Beam index range ``(first, last)`` of the piece this line was split from, or ``None``
        when its block was a line without splitting.
    prev, next : int | None
        Index (in the returned tuple) of the line this one is connected to at its first /
        last end: split from the same block, adjacent across the split point.
    """

    alpha: float
    d: float
    sigma: float
    n: int
    first: int
    last: int
    start: tuple[float, float]
    end: tuple[float, float]
    length: float
    block: int
    parent: tuple[int, int] | None = None
    prev: int | None = None
    next: int | None = None

    @property
    def normal(self) -> tuple[float, float]:
        """Unit normal ``(cos alpha, sin alpha)``, pointing away from the robot."""
        return (math.cos(self.alpha), math.sin(self.alpha))

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector from ``start`` to ``end`` (m/m); ``(0, 0)`` for a degenerate line."""
        if self.length == 0.0:
            return (0.0, 0.0)
        return ((self.end[0] - self.start[0]) / self.length,
                (self.end[1] - self.start[1]) / self.length)

    @property
    def midpoint(self) -> tuple[float, float]:
        return (0.5 * (self.start[0] + self.end[0]), 0.5 * (self.start[1] + self.end[1]))


def scan_points(ranges: np.ndarray, angles: np.ndarray = LASER_ANGLES,
                max_range: float = DEFAULT_LINE_PARAMS.max_range) -> np.ndarray:
    """The scan's returns as points in the robot frame.

    Parameters
    ----------
    ranges : ndarray, shape (N,)
        Ranges (m) along ``angles``; ``inf``, ``nan``, ``<= 0`` and ``>= max_range`` are no return.
    angles : ndarray, shape (N,)
        Beam angles (rad) relative to the robot heading.
    max_range : float
        Range (m) from which on a reading counts as no return.

    Returns
    -------
    ndarray, shape (N, 2)
        ``x, y`` (m) per beam; ``nan`` where there is no return.

    Examples
    --------
    >>> scan_points(np.array([1.0, np.inf]), np.array([0.0, 0.5])).tolist()
    [[1.0, 0.0], [nan, nan]]
    """
    r = np.asarray(ranges, dtype=float)
    a = np.asarray(angles, dtype=float)
    if r.shape != a.shape:
        raise ValueError(f"scan has {r.size} ranges but {a.size} beam angles")
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(r) & (r > 0.0) & (r < max_range)
    rr = np.where(ok, r, np.nan)
    if angles is LASER_ANGLES:   # the same cosines and sines, computed once
        return np.stack([rr * _LASER_COS, rr * _LASER_SIN], axis=1)
    return np.stack([rr * np.cos(a), rr * np.sin(a)], axis=1)


class _Moments:
    """Cumulative sums of a point run: O(1) total-least-squares fit of any index range."""

    __slots__ = ("c",)

    def __init__(self, p: np.ndarray):
        x, y = p[:, 0], p[:, 1]
        c = np.empty((p.shape[0] + 1, 6))     # a row per point: the sums up to it
        c[0] = 0.0
        cols = c[1:]
        cols[:, 0] = 1.0
        cols[:, 1] = x
        cols[:, 2] = y
        np.multiply(x, x, out=cols[:, 3])
        np.multiply(y, y, out=cols[:, 4])
        np.multiply(x, y, out=cols[:, 5])
        np.cumsum(cols, axis=0, out=cols)
        self.c = c

    def fit(self, i: int, j: int) -> tuple[float, float, float]:
        """``(alpha, d, sigma)`` of the points ``i .. j`` (inclusive, positions in the run)."""
        n, sx, sy, sxx, syy, sxy = (self.c[j + 1] - self.c[i]).tolist()
        xm, ym = sx / n, sy / n
        mxx = max(sxx / n - xm * xm, 0.0)
        myy = max(syy / n - ym * ym, 0.0)
        mxy = sxy / n - xm * ym
        alpha = 0.5 * math.atan2(-2.0 * mxy, myy - mxx)
        d = xm * math.cos(alpha) + ym * math.sin(alpha)
        if d < 0.0:
            d = -d
            alpha += math.pi
        alpha = wrap_angle(alpha)
        s2 = 0.5 * (mxx + myy - math.sqrt(4.0 * mxy * mxy + (myy - mxx) ** 2))
        return alpha, d, math.sqrt(max(s2, 0.0))


def _blocks(valid_idx: np.ndarray, pts: np.ndarray, gap: float) -> list[tuple[int, int]]:
    """Runs ``(i, j)`` (positions in ``valid_idx``, inclusive) of consecutive close returns."""
    if valid_idx.size == 0:
        return []
    step = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
    cut = (step > gap) | (np.diff(valid_idx) > 1)
    starts = np.concatenate([[0], np.flatnonzero(cut) + 1])
    ends = np.concatenate([starts[1:] - 1, [valid_idx.size - 1]])
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _split_index(pts: np.ndarray, i: int, j: int, alpha: float, d: float, sigma: float,
                 params: LineParams) -> int | None:
    """Where to split the run ``i .. j`` (an interior position), or None when it is a line.

    Compiled: :func:`core.linekernels.split_index`."""
    k = lk.split_index(pts, i, j, math.cos(alpha), math.sin(alpha), d, sigma, params.sigma_max,
                       params.split_distance, params.min_points)
    return None if k < 0 else int(k)


def extract_lines(ranges: np.ndarray, params: LineParams = DEFAULT_LINE_PARAMS,
                  angles: np.ndarray = LASER_ANGLES) -> tuple[LineSegment, ...]:
    """Extract lines from a laser scan (Gutmann's split algorithm, thesis 3.4.3.3.2).

    Parameters
    ----------
    ranges : ndarray, shape (N,)
        Ranges (m) along ``angles``; ``inf`` = no return.
    params : LineParams
        Block gap (m), minimum points, ``sigma_max`` (m), ``split_distance`` (m), maximum
        range (m).
    angles : ndarray, shape (N,)
        Beam angles (rad) relative to the robot heading, increasing (right to left).

    Returns
    -------
    tuple[LineSegment, ...]
        The lines in scan order (by first beam), with their connections.

    Examples
    --------
    A corner 2 m ahead and 1 m to the left: two connected lines at 90 degrees.

    >>> a = LASER_ANGLES
    >>> with np.errstate(divide="ignore"):
    ...     r = np.minimum(np.where(np.cos(a) > 0, 2.0 / np.cos(a), np.inf),
    ...                    np.where(np.sin(a) > 0, 1.0 / np.sin(a), np.inf))
    >>> r[np.abs(a) > 1.5] = np.inf
    >>> lines = extract_lines(r)
    >>> [(round(s.d, 3), round(math.degrees(s.alpha))) for s in lines]
    [(2.0, 0), (1.0, 90)]
    >>> lines[0].next, lines[1].prev
    (1, 0)
    """
    pts_all = scan_points(ranges, angles, params.max_range)
    valid_idx = np.flatnonzero(~np.isnan(pts_all[:, 0]))
    pts = pts_all[valid_idx]
    if valid_idx.size < params.min_points:
        return ()
    mom = _Moments(pts)
    m = params.min_points
    # (first, last position in the valid points, block, parent range or None, alpha, d, sigma)
    found: list[tuple[int, int, int, tuple[int, int] | None, float, float, float]] = []
    for b, (i0, j0) in enumerate(_blocks(valid_idx, pts, params.gap)):
        if j0 - i0 + 1 < m:
            continue
        stack: list[tuple[int, int, tuple[int, int] | None]] = [(i0, j0, None)]
        while stack:
            i, j, parent = stack.pop()
            alpha, d, sigma = mom.fit(i, j)
            k = None if j - i < 2 else _split_index(pts, i, j, alpha, d, sigma, params)
            if k is None:
                found.append((i, j, b, parent, alpha, d, sigma))
                continue
            for a, c in ((k + 1, j), (i, k - 1)):
                if c - a + 1 >= m:
                    stack.append((a, c, (i, j)))
    found.sort(key=lambda f: f[0])
    # connected to the line before: split from the same block with only the split point
    # between them
    connected = [n_line > 0 and found[n_line - 1][2] == f[2] and f[3] is not None and
                 f[0] - found[n_line - 1][1] == 2 for n_line, f in enumerate(found)]
    connected.append(False)
    item = pts.item
    out: list[LineSegment] = []
    for n_line, (i, j, b, parent, alpha, d, sigma) in enumerate(found):
        ca, sa = math.cos(alpha), math.sin(alpha)
        ends = []
        for q in (i, j):
            x, y = item(q, 0), item(q, 1)
            off = x * ca + y * sa - d
            ends.append((x - off * ca, y - off * sa))
        out.append(LineSegment(
            alpha=alpha, d=d, sigma=sigma, n=j - i + 1,
            first=int(valid_idx[i]), last=int(valid_idx[j]),
            start=ends[0], end=ends[1],
            length=math.hypot(ends[1][0] - ends[0][0], ends[1][1] - ends[0][1]),
            block=b,
            parent=None if parent is None else (int(valid_idx[parent[0]]),
                                                int(valid_idx[parent[1]])),
            prev=n_line - 1 if connected[n_line] else None,
            next=n_line + 1 if connected[n_line + 1] else None,
        ))
    return tuple(out)
