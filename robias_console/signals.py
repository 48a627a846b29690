"""SIGTERM and SIGHUP end a command the way Ctrl-C does, so that a recording is closed.

Python turns SIGINT (Ctrl-C) into :class:`KeyboardInterrupt`, which unwinds the stack and
runs every ``finally`` -- among them the one closing the recording. SIGTERM (``kill``, a
service manager stopping us) and SIGHUP (the SSH link drops) kill the process outright by
default, leaving the recording without its summary. :func:`interrupts_as_exceptions`
makes all three raise :class:`Interrupted` (a ``KeyboardInterrupt``) instead; after the first
one, further signals are only remembered, so that the clean-up they start is not itself
interrupted, and within a critical section (a cycle of a headless run, closing the file)
the signal waits for the section's end, so that no cycle is recorded in part and no
exception is raised from inside compiled code (where a numba dispatcher would turn it into
a ``SystemError``). :func:`exit_code` is the
shell's convention, 128 + the signal number (130 for Ctrl-C, 143 for SIGTERM, 129 for
SIGHUP).

Example
-------
>>> import os, signal
>>> with interrupts_as_exceptions():
...     try:
...         os.kill(os.getpid(), signal.SIGTERM)
...     except Interrupted as exc:
...         print(exc.name, exit_code(exc))
SIGTERM 143
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

HANDLED = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))


class Interrupted(KeyboardInterrupt):
    """The command was stopped by signal ``signum`` (SIGINT, SIGTERM or SIGHUP)."""

    def __init__(self, signum: int = signal.SIGINT):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name


def exit_code(exc: BaseException) -> int:
    """128 + the signal number for an :class:`Interrupted` (130 for a plain Ctrl-C)."""
    return 128 + (exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT))


class Guard:
    """The state of :func:`interrupts_as_exceptions`: which signals came, and whether the code
    is in a :meth:`critical` section, where a signal waits for the section's end."""

    def __init__(self) -> None:
        self.seen: list[int] = []
        self.pending: int | None = None
        self.raised = False
        self._depth = 0

    def handle(self, signum: int) -> None:
        self.seen.append(signum)
        if self.raised or self.pending is not None:
            return
        if self._depth:
            self.pending = signum
            return
        self.raised = True
        raise Interrupted(signum)

    @contextmanager
    def critical(self, raise_after: bool = True) -> Iterator[None]:
        """A section no signal interrupts (writing one cycle, closing a file): a signal that
        comes meanwhile is raised at its end (with ``raise_after``) or left ``pending``."""
        self._depth += 1
        try:
            yield
        finally:
            self._depth -= 1
        if raise_after and not self._depth and self.pending is not None and not self.raised:
            self.raised = True
            raise Interrupted(self.pending)

    @property
    def signal(self) -> int | None:
        """The first signal that came, or None."""
        return self.seen[0] if self.seen else None


@contextmanager
def interrupts_as_exceptions() -> Iterator[Guard]:
    """Within the block SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted`, once (later
    signals are only noted in the yielded :class:`Guard`), and never inside a
    :meth:`Guard.critical` section. The previous handlers come back after.

    Outside the main thread (where Python cannot set handlers) it only yields the guard.
    """
    guard = Guard()
    if threading.current_thread() is not threading.main_thread():
        yield guard
        return
    previous = {s: signal.signal(s, lambda signum, frame: guard.handle(signum))
                for s in HANDLED}
    try:
        yield guard
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextmanager
def signals_call(callback: Callable[[int], None]) -> Iterator[list[int]]:
    """Within the block SIGTERM and SIGHUP call ``callback(signum)`` (once) instead of killing
    the process: for an event loop that must stop itself (the console app). Later signals
    are appended to the yielded list only."""
    seen: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield seen
        return

    def handler(signum, frame):
        seen.append(signum)
        if len(seen) == 1:
            callback(signum)

    wanted = [s for s in HANDLED if s != signal.SIGINT]
    previous = {s: signal.signal(s, handler) for s in wanted}
    try:
        yield seen
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def run_app(app, **run_options) -> int | None:
    """``app.run(**run_options)`` (a Textual app) with SIGTERM and SIGHUP asking it to exit,
    so that it unmounts normally (closing its recording); returns the signal that stopped it,
    if any.

    The handler runs in the main thread, which is the thread of the app's event loop: it
    schedules ``app.exit()`` on that loop. Before the loop runs, or after it ended, the
    signal raises :class:`Interrupted` as in :func:`interrupts_as_exceptions`.
    """
    import asyncio

    def stop(signum: int) -> None:
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            raise Interrupted(signum) from None
        loop.call_soon_threadsafe(app.exit)

    with signals_call(stop) as seen:
        app.run(**run_options)
    return seen[0] if seen else None
