"""``robias serve``'s engine: a session stepped on an asyncio loop, and the guide server on it.

:class:`Pacer` runs the session's 100 ms cycles: at speed ``k`` it runs ``k`` cycles per
0.1 s of wall time (``k`` times real time; 1 by default, as a robot would); at ``max`` as fast
as the machine goes while a navigation runs, at real time while the navigator waits for
Resume (so that a door can open or a person walk away meanwhile), and not at all while it is
ready with nothing to do -- a served tour at ``max`` then spends no cycles between two
commands, which keeps it reproducible cycle for cycle.

Everything runs on one thread: the pacer steps between two awaits, the server answers
between two cycles, so a command always lands on a cycle boundary.

Examples
--------
>>> parse_speed("max"), parse_speed("20"), parse_speed("2.5x")
(inf, 20.0, 2.5)
"""

from __future__ import annotations

import asyncio
import math
import signal
import time
from collections.abc import Callable
from pathlib import Path

from core.events import NavState
from core.frames import CYCLE_S
from robias_console.guide.server import GuideServer
from robias_console.guide.service import GuideService

BURST_S = 0.002
"""At ``max``, wall seconds of cycles run between two looks at the sockets."""
MAX_CATCH_UP_S = 0.5
"""A stalled loop is not made up for beyond this much wall time."""


def parse_speed(text: str) -> float:
    """``"max"`` or a positive factor of real time (``"20"``, ``"20x"``); raises ValueError."""
    t = text.strip().lower()
    if t == "max":
        return math.inf
    try:
        k = float(t[:-1] if t.endswith("x") else t)
    except ValueError:
        raise ValueError(f"speed must be a factor of real time (e.g. 1, 20) or `max`, "
                         f"not {text!r}") from None
    if not (math.isfinite(k) and k > 0):
        raise ValueError(f"speed must be a positive factor of real time or `max`, not {text!r}")
    return k


def speed_text(k: float) -> str:
    """``"max"`` or ``"20x"``."""
    return "max" if math.isinf(k) else f"{k:g}x"


class Pacer:
    """Step ``session`` at ``speed`` (see the module docstring) until :meth:`stop`.

    Parameters
    ----------
    session : robias_console.session.Session
    speed : float
        Factor of real time; ``math.inf`` for ``max``.
    busy : callable() -> bool
        Whether a command is on its way or a navigation runs (the service's ``busy``).
    clock : callable() -> float
        Wall clock in seconds.
    """

    def __init__(self, session, speed: float, busy: Callable[[], bool],
                 clock: Callable[[], float] = time.perf_counter):
        self.session = session
        self.speed = float(speed)
        self._busy = busy
        self._clock = clock
        self._wake = asyncio.Event()
        self._stopped = False

    def wake(self) -> None:
        """A command was queued: run again if holding."""
        self._wake.set()

    def stop(self) -> None:
        self._stopped = True
        self._wake.set()

    def _state(self) -> str:
        last = self.session.last
        return last.output.state.value if last is not None else NavState.READY.value

    def _mode(self) -> float | None:
        """The speed to run at now, or None to hold."""
        if not math.isinf(self.speed):
            return self.speed
        if self._state() == NavState.WAIT_RESUME.value and not self._busy():
            return 1.0
        if not self._busy() and self._state() in (NavState.READY.value, NavState.DONE.value):
            return None
        return math.inf

    async def run(self) -> None:
        step, clock = self.session.step, self._clock
        due: float | None = None  # wall time the next cycle is due at
        while not self._stopped:
            speed = self._mode()
            if speed is None:
                self._wake.clear()
                if self._mode() is None and not self._stopped:
                    await self._wake.wait()
                due = None
                continue
            if math.isinf(speed):
                t0 = clock()
                while clock() - t0 < BURST_S and self._mode() == math.inf:
                    step()
                due = None
                await asyncio.sleep(0)
                continue
            now = clock()
            if due is None or now - due > MAX_CATCH_UP_S:
                due = now
            while due <= now and not self._stopped and self._mode() == speed:
                step()
                due += CYCLE_S / speed
            await asyncio.sleep(max(0.0, due - clock()))


async def serve(session, sock, path: Path, speed: float,
                note: Callable[[str, float], None] | None = None,
                ready: Callable[[GuideServer], None] | None = None) -> GuideServer:
    """Serve the guide protocol on ``sock`` and step ``session`` until SIGINT/SIGTERM/SIGHUP.

    One cycle is run first, so that ``status`` has a pose before the first command.
    Returns the (closed) server, for its figures.
    """
    pacer: Pacer | None = None
    service = GuideService(session, note=note, wake=lambda: pacer and pacer.wake())
    pacer = Pacer(session, speed, lambda: service.busy)
    server = GuideServer(service, sock, path)
    loop = asyncio.get_running_loop()
    signals = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    before = {sig: signal.getsignal(sig) for sig in signals}  # put back when serving ends
    for sig in signals:
        loop.add_signal_handler(sig, pacer.stop)
    try:
        if session.last is None:
            session.step()
        await server.start()
        if ready is not None:
            ready(server)
        await pacer.run()
    finally:
        for sig in signals:
            loop.remove_signal_handler(sig)
            if before[sig] is not None:
                signal.signal(sig, before[sig])
        await server.close()
    return server
