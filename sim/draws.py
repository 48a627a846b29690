"""Standard normal draws from one generator, fetched in blocks.

``numpy.random.Generator.standard_normal`` fills its output in order from the bit stream and
keeps nothing back between calls, so ``rng.standard_normal(a + b)`` is
``rng.standard_normal(a)`` followed by ``rng.standard_normal(b)``, bit for bit. The sensors
and the odometry draw a few numbers every cycle; taking them from a block drawn once every
few hundred cycles gives them the very same numbers without one generator call (and its
Python overhead) per cycle. Each generator of the simulator feeds one consumer only, so
drawing ahead changes nothing anyone sees.

A block is filled by numba's own ``Generator.standard_normal`` (``_fill``): the same
ziggurat and tables as NumPy's, on the same bit generator state, so the same numbers (checked
by ``tests/test_sim_draws.py``), in about 40 % of NumPy's time.

Examples
--------
>>> import numpy as np
>>> d = NormalDraws(np.random.default_rng(3), block=4)
>>> a = np.concatenate([d.take(3), d.take(3)])
>>> bool(np.array_equal(a, np.random.default_rng(3).standard_normal(6)))
True
"""

from __future__ import annotations

import numpy as np
from numba import njit

BLOCK = 16384
"""Numbers drawn at a time (128 KiB of float64)."""


@njit(cache=True, nogil=True)
def _fill(rng, out):  # pragma: no cover - compiled
    """``out[:] = rng.standard_normal(out.size)``, by numba's generator (the same numbers)."""
    for i in range(out.shape[0]):
        out[i] = rng.standard_normal()
    return out


def standard_normal(rng: np.random.Generator, n: int) -> np.ndarray:
    """``rng.standard_normal(n)``, bit for bit, drawn by the compiled :func:`_fill`."""
    return _fill(rng, np.empty(int(n)))


class NormalDraws:
    """Standard normal numbers of ``rng``, in the order ``rng.standard_normal`` gives them.

    Parameters
    ----------
    rng : numpy.random.Generator
        The generator; nothing else may draw from it while this object is in use.
    block : int
        Numbers drawn from ``rng`` at a time.
    """

    def __init__(self, rng: np.random.Generator, block: int = BLOCK):
        self.rng = rng
        self.block = int(block)
        self._buf = np.empty(0)
        self._list: list[float] = []
        self._i = 0

    def _refill(self, n: int) -> None:
        rest = self._buf[self._i:]
        new = standard_normal(self.rng, max(self.block, n))
        self._buf = np.concatenate([rest, new]) if rest.size else new
        self._buf.setflags(write=False)
        self._list = []
        self._i = 0

    def take(self, n: int) -> np.ndarray:
        """The next ``n`` numbers, as a read-only view (the same as ``rng.standard_normal(n)``)."""
        i = self._i
        if i + n > self._buf.shape[0]:
            self._refill(n)
            i = 0
        self._i = i + n
        return self._buf[i:i + n]

    def floats(self, n: int) -> list[float]:
        """The next ``n`` numbers as Python floats (``[float(v) for v in take(n)]``)."""
        i = self._i
        if i + n > self._buf.shape[0]:
            self._refill(n)
            i = 0
        if not self._list:
            self._list = self._buf.tolist()
        self._i = i + n
        return self._list[i:i + n]


_fill(np.random.default_rng(0), np.empty(1))  # load (or compile) the kernel at import
