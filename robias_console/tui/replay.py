"""Playing a recording back in the console: position, pause, step, seek and speed.

A :class:`ReplayPlayer` walks the cycles of a :class:`~robias_console.recording.reader.Recording`
at a speed factor, like the live driver walks the session, but nothing is sent anywhere: the
recorded frames and outputs are only shown. The view of any cycle is rebuilt from indexes
computed once (last scan, last fix, last outcome up to each cycle), so a seek costs as little
as a step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from core.frames import CYCLE_S
from robias_console.record import CycleRecord
from robias_console.tui.driver import MAX_CATCH_UP_S, step_speed
from robias_console.tui.view import RobotView, make_view

if TYPE_CHECKING:  # the reader (mcap, protobuf) is imported when a recording is opened
    from robias_console.recording.reader import Recording


def _last_index(flags: list[bool]) -> np.ndarray:
    """For each position, the last index ``<= i`` where ``flags`` is true, or -1."""
    idx = np.where(np.asarray(flags, dtype=bool), np.arange(len(flags)), -1)
    return np.maximum.accumulate(idx) if len(flags) else idx


class ReplayPlayer:
    """Plays ``recording.cycles``; :meth:`advance` is called by the console's 10 Hz timer."""

    def __init__(self, recording: Recording, clock: Callable[[], float] = time.perf_counter):
        self.recording = recording
        self.cycles = recording.cycles
        if not self.cycles:
            raise ValueError(f"{recording.path}: the recording holds no cycles")
        self._clock = clock
        self.position = 0
        self.paused = False
        self.speed = 1.0
        self._owed = 0.0
        self._last: float | None = None
        self._scan_idx = _last_index([c.frame.laser is not None for c in self.cycles])
        self._fix_idx = _last_index([c.output.fix is not None for c in self.cycles])
        self._out_idx = _last_index([c.output.outcome is not None for c in self.cycles])

    # -- where ---------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.cycles)

    @property
    def at_end(self) -> bool:
        return self.position >= len(self.cycles) - 1

    @property
    def duration(self) -> float:
        return float(self.cycles[-1].frame.time)

    def view(self) -> RobotView:
        """The view at the current position."""
        i = self.position
        rec = self.cycles[i]
        s, f, o = self._scan_idx[i], self._fix_idx[i], self._out_idx[i]
        scan_rec = self.cycles[s] if s >= 0 else rec
        fix = self.cycles[f].output.fix if f >= 0 else None
        outcome = self.cycles[o].output.outcome if o >= 0 else None
        return make_view(rec, scan_rec, fix, outcome)

    # -- moving --------------------------------------------------------------------------
    def seek(self, time_s: float) -> int:
        """Go to the first cycle at or after ``time_s`` seconds (clamped); returns the index."""
        times = [c.frame.time for c in self.cycles]
        i = int(np.searchsorted(np.asarray(times), time_s - 1e-9))
        self.position = min(max(i, 0), len(self.cycles) - 1)
        self._owed = 0.0
        return self.position

    def step(self, n: int = 1) -> list[CycleRecord]:
        """Move ``n`` cycles (back when negative); returns the cycles passed going forward."""
        start = self.position
        self.position = min(max(start + n, 0), len(self.cycles) - 1)
        return list(self.cycles[start + 1:self.position + 1]) if n > 0 else []

    def toggle_pause(self) -> bool:
        self.paused = not self.paused
        self._last = None
        return self.paused

    def faster(self) -> float:
        self.speed = step_speed(self.speed, 1)
        return self.speed

    def slower(self) -> float:
        self.speed = step_speed(self.speed, -1)
        return self.speed

    def advance(self) -> list[CycleRecord]:
        """Move on by the wall time since the last call at the current speed; returns the
        cycles passed. ``inf`` speed jumps 1000 cycles per call."""
        now = self._clock()
        last, self._last = self._last, now
        if self.paused or last is None or self.at_end:
            return []
        if math.isinf(self.speed):
            n = 1000
        else:
            self._owed += self.speed * min(now - last, MAX_CATCH_UP_S) / CYCLE_S
            n = int(self._owed + 1e-9)  # 0.1 s ticks do not add up exactly
            self._owed -= n
        return self.step(n) if n else []
