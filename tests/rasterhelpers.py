"""The NumPy specification of the map rasters the compiled samplers build (issue 15): shared
by the tests of :mod:`core.gridkernels` and :mod:`core.moverkernels`."""

from __future__ import annotations

import numpy as np


def numpy_walls(segments: np.ndarray, res: float, pad: int, shape) -> np.ndarray:
    """The map raster as LocalGrid built it: samples every quarter cell, their lattice cells."""
    occ = np.zeros(shape, dtype=bool)
    segs = np.asarray(segments, dtype=float).reshape(-1, 4)
    a, b = segs[:, :2], segs[:, 2:]
    k = np.ceil(np.hypot(*(b - a).T) / (0.25 * res)).astype(np.int64) + 1
    seg = np.repeat(np.arange(len(segs)), k)
    first = np.repeat(np.cumsum(k) - k, k)
    t = (np.arange(seg.size) - first) / np.maximum(k[seg] - 1, 1)
    pts = a[seg] + t[:, None] * (b - a)[seg]
    ix = np.floor(pts[:, 0] / res + 0.5).astype(np.int64) + pad
    iy = np.floor(pts[:, 1] / res + 0.5).astype(np.int64) + pad
    ok = (ix >= 0) & (ix < shape[0]) & (iy >= 0) & (iy < shape[1])
    occ[ix[ok], iy[ok]] = True
    return occ
