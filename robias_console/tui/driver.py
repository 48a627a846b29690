"""Pacing the embedded session from the console's timer.

The console calls :meth:`SimDriver.advance` from a 10 Hz ``set_interval`` on its own event
loop. At speed factor ``k`` the driver runs ``k`` simulated cycles (100 ms each) per 0.1 s of
wall time (``k`` times real time), carrying fractions over; at ``inf`` it runs as many cycles as
fit in the time budget of the tick. Everything happens on one thread, between two cycles:
operator commands queued in the session are applied at the next cycle boundary, so a run stays
deterministic whatever the speed, the machine or the redraws.

Examples
--------
>>> d = SimDriver(session=None, clock=iter([0.0, 0.1]).__next__)
>>> d.speed, d.faster(), d.faster(), d.slower()
(1.0, 2.0, 5.0, 2.0)
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from core.frames import CYCLE_S

SPEEDS: tuple[float, ...] = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, math.inf)
"""Speed factors of ``+``/``-``; ``inf`` = as fast as the machine goes."""

MAX_CATCH_UP_S = 0.5
"""A stalled event loop is not made up for beyond this much wall time."""


def step_speed(factor: float, step: int) -> float:
    """The factor of :data:`SPEEDS` after ``factor`` (``step`` > 0) or before it (< 0);
    ``factor`` itself at either end."""
    if step > 0:
        return next((s for s in SPEEDS if s > factor), factor)
    return next((s for s in reversed(SPEEDS) if s < factor), factor)


def speed_label(factor: float) -> str:
    """``"1x"``, ``"20x"``, ``"max"``."""
    return "max" if math.isinf(factor) else f"{factor:g}x"


class SimDriver:
    """Runs ``session.step()`` at a speed factor, with pause.

    Parameters
    ----------
    session : object with ``step() -> CycleRecord``
        The embedded session (robias_console.session.Session).
    clock : callable returning seconds
        Wall clock of the console (the shell may read it; the core never does).
    """

    def __init__(self, session, clock: Callable[[], float] = time.perf_counter):
        self.session = session
        self._clock = clock
        self._speed = SPEEDS[0]
        self.paused = False
        self._owed = 0.0
        self._last: float | None = None

    # -- speed -------------------------------------------------------------------------------
    @property
    def speed(self) -> float:
        return self._speed

    @speed.setter
    def speed(self, factor: float) -> None:
        if not factor >= 1.0:
            raise ValueError("speed factor is at least 1")
        self._speed = float(factor)
        self._owed = 0.0

    def faster(self) -> float:
        self.speed = step_speed(self._speed, 1)
        return self._speed

    def slower(self) -> float:
        self.speed = step_speed(self._speed, -1)
        return self._speed

    def toggle_pause(self) -> bool:
        self.paused = not self.paused
        self._last = None
        self._owed = 0.0
        return self.paused

    # -- running -----------------------------------------------------------------------------
    def cycles_due(self) -> int:
        """How many cycles the wall time since the last call asks for at the current speed."""
        now = self._clock()
        last, self._last = self._last, now
        if last is None or self.paused:
            return 0
        elapsed = min(max(now - last, 0.0), MAX_CATCH_UP_S)
        self._owed += self._speed * elapsed / CYCLE_S
        n = int(self._owed + 1e-9)  # 0.1 s ticks do not add up exactly
        self._owed -= n
        return n

    def advance(self, budget_s: float = 0.06) -> list:
        """Run the cycles due now (all of them, or until ``budget_s`` of wall time is spent).

        Returns the :class:`CycleRecord` of every cycle run, oldest first.
        """
        if self.paused:
            self._last = None
            return []
        if math.isinf(self._speed):
            self._last = self._clock()
            n = None
        else:
            n = self.cycles_due()
        start = self._clock()
        out = []
        while n is None or len(out) < n:
            out.append(self.session.step())
            if self._clock() - start >= budget_s:
                break
        if n is not None and len(out) < n:
            self._owed = 0.0  # the machine cannot keep up: do not pile up a debt
        return out

    def step_once(self) -> object:
        """Run exactly one cycle (also while paused) and return its record."""
        return self.session.step()
