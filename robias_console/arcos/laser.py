"""Assembling the simulator's laser packets (0x60) into one scan of our 361 beams.

The simulated SICK sends its readings in packets of up to 32, each naming the reading it
starts at and how many the scan has. A scan is complete when its last reading arrived
after its first. Ranges are mm; beyond ``LASER_MAX_RANGE`` (the SICK's 8 m mode, what our
navigator expects) or 0 (no return) they become ``inf``.

Example
-------
>>> asm = ScanAssembler()
>>> asm.add(LaserPart(0, 0, 0, 3, 0, (1000, 2000)))
>>> asm.add(LaserPart(0, 0, 0, 3, 2, (9000,)))
>>> done = asm.take()
>>> done.ranges[[0, 180, 360]].tolist()
[1.0, 2.0, inf]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.frames import LASER_BEAMS, LASER_MAX_RANGE
from robias_console.arcos.sip import LaserPart


def to_beams(ranges_mm: np.ndarray) -> np.ndarray:
    """Readings spread evenly over -90..+90 degrees (right to left) onto our 361 beams,
    each beam taking the nearest reading; metres, ``inf`` for no return or out of range."""
    r = np.asarray(ranges_mm, dtype=float) / 1000.0
    n = len(r)
    if n != LASER_BEAMS:
        idx = np.rint(np.arange(LASER_BEAMS) * (n - 1) / (LASER_BEAMS - 1)).astype(int)
        r = r[idx]
    out = r.copy()
    out[(r <= 0.0) | (r > LASER_MAX_RANGE)] = np.inf
    return out


@dataclass(frozen=True, slots=True)
class AssembledScan:
    """A complete scan: ``ranges`` (m, our 361 beams) and the packet's 16-bit pose."""

    ranges: np.ndarray
    x: int
    y: int
    theta_deg: int


class ScanAssembler:
    """Collects :class:`LaserPart` packets; :meth:`take` hands over the newest complete scan."""

    def __init__(self) -> None:
        self._parts: dict[int, tuple[int, ...]] = {}
        self._total = 0
        self._pose = (0, 0, 0)
        self._done: AssembledScan | None = None
        self.scans = 0

    def add(self, part: LaserPart) -> None:
        if part.total == 0:
            return
        if part.first == 0 or part.total != self._total:
            self._parts = {}
            self._total = part.total
            self._pose = (part.x, part.y, part.theta_deg)
        self._parts[part.first] = part.ranges_mm
        have = sum(len(v) for v in self._parts.values())
        if have >= self._total and 0 in self._parts:
            flat: list[int] = []
            for first in sorted(self._parts):
                flat.extend(self._parts[first])
            self._done = AssembledScan(to_beams(np.array(flat[:self._total])), *self._pose)
            self.scans += 1
            self._parts = {}

    def take(self) -> AssembledScan | None:
        done, self._done = self._done, None
        return done
