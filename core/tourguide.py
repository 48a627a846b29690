"""Tour-guide communication (thesis 3.4.6): GoTo and Resume return only when navigation ends.

The thesis' tour guide could read nothing but OK or ERROR, and its calls blocked until the
navigation ended. We keep that contract and add the reason and the visitor message
(:class:`core.events.Outcome`). The navigation is advanced by whoever owns the cycle -- a
session joining navigator and robot -- through the :class:`Navigation` protocol.
"""

from __future__ import annotations

from typing import Protocol

from core.events import NavOutput, Outcome
from core.frames import CYCLE_S


class Navigation(Protocol):
    """What the tour guide needs: send the two commands, and advance one cycle."""

    def goto(self, station: int) -> None: ...

    def resume(self, proceed: bool) -> None: ...

    def advance(self) -> NavOutput: ...


class NavigationTimeout(Exception):
    """The navigation did not end within the time the caller allowed."""


def _wait(nav: Navigation, max_cycles: int) -> Outcome:
    for _ in range(max_cycles):
        out = nav.advance()
        if out.outcome is not None:
            return out.outcome
    raise NavigationTimeout(f"navigation did not end within {max_cycles} cycles "
                            f"({max_cycles * CYCLE_S:.0f} s of simulated time)")


def goto(nav: Navigation, station: int, max_cycles: int = 9000) -> Outcome:
    """GoTo(station): OK when the station is reached, else ERROR with the reason.

    An invalid station is an immediate ERROR (reason ``invalid target``).
    """
    nav.goto(station)
    return _wait(nav, max_cycles)


def resume(nav: Navigation, proceed: bool, max_cycles: int = 9000) -> Outcome:
    """Resume(action) after an ERROR: ``True`` continues to the same target, ``False`` ends the
    tour there (ERROR, reason ``aborted``)."""
    nav.resume(proceed)
    return _wait(nav, max_cycles)
