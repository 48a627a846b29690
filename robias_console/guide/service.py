"""The tour-guide methods on a live session: who may navigate now, and who is waiting for what.

:class:`GuideService` listens to every cycle of a :class:`robias_console.session.Session`
(whoever steps it: the headless server's pacer or the console's timer) and answers the
methods of :mod:`robias_console.guide.protocol`:

- ``goto`` / ``resume`` queue the command in the session (applied, and recorded, at the next
  cycle boundary, with source ``guide``) and answer when the navigation ends: the first
  outcome the navigator reports from the cycle the command was applied on;
- ``status`` answers at once from the last cycle;
- ``stop`` ends the running navigation (its ``goto``/``resume`` answers ERROR
  "stopped by operator");
- ``subscribe`` adds the connection to those who get an ``event`` notification for every
  command, state change, navigator event and outcome.

A second ``goto`` while a navigation runs (or waits for Resume) is the ``busy`` error, not a
queue. Everything runs on one asyncio loop, the one that steps the session, so no lock is
needed and commands still land on cycle boundaries.

Examples
--------
>>> from robias_console.session import Session
>>> import asyncio
>>> service = GuideService(Session())
>>> service.call("status", {})["state"]
'ready'
"""

from __future__ import annotations

import asyncio
import math
import os
from collections.abc import Callable
from dataclasses import dataclass

from core.events import NavState, Outcome
from robias_console.guide import protocol as p
from robias_console.record import GUIDE

SOURCE = GUIDE
"""The source recorded with every command that came over the socket."""

IDLE = frozenset({NavState.READY.value, NavState.DONE.value})


class RpcError(Exception):
    """A JSON-RPC error to answer with: ``code``, ``message``, optional ``data``."""

    def __init__(self, code: int, message: str, data: object = None):
        super().__init__(message)
        self.code, self.message, self.data = code, message, data


@dataclass
class _Call:
    """A ``goto``/``resume`` waiting for its navigation to end."""

    method: str
    station: int | None
    future: asyncio.Future
    applied_at: int | None = None   # the cycle the command was applied on


def outcome_dict(o: Outcome, time_s: float | None = None) -> dict:
    """An outcome as the protocol sends it."""
    d = {"outcome": o.result.value, "reason": o.reason.value, "message": o.message,
         "station": o.station}
    if time_s is not None:
        d["time"] = round(time_s, 3)
    return d


def pose_dict(pose) -> dict | None:
    """A pose (m, rad) as millimetres and degrees, or None."""
    if pose is None:
        return None
    return {"x_mm": round(pose.x * 1000.0, 1), "y_mm": round(pose.y * 1000.0, 1),
            "theta_deg": round(math.degrees(pose.theta) % 360.0, 2)}


class GuideService:
    """Serve the tour-guide methods on ``session``.

    Parameters
    ----------
    session : robias_console.session.Session
        A live session; the service adds itself as a listener (``close`` removes it).
    note : callable(text, time_s), optional
        Told, in words, of every command that came from the guide and of every answer:
        the console writes it to its log, ``robias serve`` to its standard error.
    wake : callable(), optional
        Called when a command was queued (a pacer holding an idle simulation runs again).
    note_commands : bool
        Also ``note`` each command as it arrives (the console leaves them out: its log says
        every command from the guide when it is applied, marked ``guide:``).
    """

    def __init__(self, session, *, note: Callable[[str, float], None] | None = None,
                 wake: Callable[[], None] | None = None, note_commands: bool = True):
        self.session = session
        self._note = note or (lambda text, t: None)
        self._note_commands = note_commands
        self._wake = wake or (lambda: None)
        self._call: _Call | None = None
        self._queued = False          # a guide command is queued, not yet applied
        self._subscribers: dict[object, Callable[[dict], None]] = {}
        self._state = self._current_state()
        self.last_outcome: dict | None = None
        session.add_listener(self._on_cycle)

    def close(self) -> None:
        """Stop listening; a waiting call is cancelled (the server answers it with an
        Internal error, "the server is shutting down")."""
        self.session.remove_listener(self._on_cycle)
        if self._call is not None:
            self._call.future.cancel()
        self._call = None
        self._subscribers.clear()

    # -- state --------------------------------------------------------------------------
    def _current_state(self) -> str:
        last = self.session.last
        return last.output.state.value if last is not None else \
            self.session.navigator.state.value

    @property
    def busy(self) -> bool:
        """A navigation runs or waits for Resume, or a guide command is on its way."""
        return self._call is not None or self._queued or self._current_state() not in IDLE

    def _target(self) -> int | None:
        if self._call is not None and self._call.station is not None:
            return self._call.station
        last = self.session.last
        return last.output.target if last is not None else None

    def status(self) -> dict:
        """What ``status`` answers: the last cycle's state, target, waypoint, estimate, time."""
        s, last = self.session, self.session.last
        out = last.output if last is not None else None
        return {
            "state": self._current_state(),
            "target": self._target() if self.busy else None,
            "waypoint": out.waypoint if out is not None else None,
            "sequence": list(out.sequence) if out is not None else [],
            "pose": pose_dict(out.estimate if out is not None else None),
            "time": round(s.time, 3),
            "cycle": s.cycle,
            "busy": self.busy,
            "waiting": self._call.method if self._call is not None else None,
            "last_outcome": self.last_outcome,
            "pid": os.getpid(),
        }

    # -- methods ------------------------------------------------------------------------
    def call(self, method: str, params: dict | list, conn: object = None,
             send: Callable[[dict], None] | None = None) -> object:
        """Carry out ``method`` with ``params`` (checked here), now.

        Returns the result, or for ``goto``/``resume`` an :class:`asyncio.Future` of it that
        is set when the navigation ends (the command itself is queued now, so requests take
        effect in the order they arrive). Raises :class:`RpcError`.
        """
        try:
            args = p.check_params(method, params)
        except p.ParamsError as exc:
            raise RpcError(p.INVALID_PARAMS, f"Invalid params: {exc}") from None
        if method == "status":
            return self.status()
        if method == "subscribe":
            if send is None:
                raise RpcError(p.INTERNAL_ERROR, "this connection cannot take notifications")
            self._subscribers[conn] = send
            return {"subscribed": True, "cycle": self.session.cycle}
        if method == "stop":
            return self._stop()
        if method == "goto":
            return self._goto(args["station"])
        return self._resume(args["proceed"])

    def forget(self, conn: object) -> None:
        """A connection left: no more notifications for it (its navigation goes on)."""
        self._subscribers.pop(conn, None)

    def _said(self, text: str) -> None:
        if self._note_commands:
            self._note(text, self.session.time)

    def _refuse_busy(self) -> None:
        target, state = self._target(), self._current_state()
        what = f"station {target}" if target is not None else "a target"
        how = "waits for Resume" if state == NavState.WAIT_RESUME.value else "is running"
        raise RpcError(p.BUSY, f"busy: the navigation to {what} {how}",
                       {"target": target, "state": state,
                        "waiting": self._call.method if self._call else None})

    def _goto(self, station: int) -> asyncio.Future:
        if self.busy:
            self._refuse_busy()
        self._said(f"tour guide: GoTo {station}")
        self.session.goto(station, source=SOURCE)
        return self._wait("goto", station)

    def _resume(self, proceed: bool) -> asyncio.Future:
        if self._call is not None or self._queued:
            self._refuse_busy()
        if self._current_state() != NavState.WAIT_RESUME.value:
            raise RpcError(p.NOT_WAITING, "not waiting for resume: Resume answers the ERROR "
                           "of a GoTo", {"state": self._current_state()})
        self._said(f"tour guide: Resume {'continue' if proceed else 'abort'}")
        self.session.resume(proceed, source=SOURCE)
        return self._wait("resume", self._target())

    def _wait(self, method: str, station: int | None) -> asyncio.Future:
        future = asyncio.get_running_loop().create_future()
        self._call = _Call(method, station, future)
        self._queued = True
        self._wake()
        return future

    def _stop(self) -> dict:
        state = self._current_state()
        if not self.busy:
            return {"stopped": False, "state": state}
        self._said("tour guide: stop")
        self.session.stop(source=SOURCE)
        self._wake()
        return {"stopped": True, "state": state, "target": self._target()}

    # -- every cycle ---------------------------------------------------------------------
    def _on_cycle(self, rec) -> None:
        out, t = rec.output, rec.frame.time
        call = self._call
        if call is not None and call.applied_at is None and self._queued and \
                any(c.kind == call.method for c in rec.commands):
            call.applied_at = rec.cycle
            self._queued = False
            if call.method == "goto" and out.outcome is None and out.target != call.station:
                # the navigator refused it: someone else's GoTo got there first
                self._settle(call, RpcError(
                    p.BUSY, f"busy: the navigation to station {out.target} is running",
                    {"target": out.target, "state": out.state.value, "waiting": None}))
                call = None
        for c in rec.commands:
            self._publish(rec.cycle, t, {"kind": "command", "command": c.kind,
                                         "args": c.args, "source": c.source})
        state, told = out.state.value, False
        for e in out.events:
            body = {"kind": e.kind, "text": e.text, "data": e.data}
            if e.kind == "state":  # a navigator that reports its own transitions
                told = True
                body.update(state=e.data.get("to"), previous=e.data.get("from"))
            self._publish(rec.cycle, t, body)
        if state != self._state and not told:
            self._publish(rec.cycle, t, {"kind": "state", "text": f"{self._state} -> {state}",
                                         "data": {"from": self._state, "to": state},
                                         "state": state, "previous": self._state})
        self._state = state
        if out.outcome is not None:
            answer = outcome_dict(out.outcome, t)
            self.last_outcome = answer
            self._publish(rec.cycle, t, {"kind": "outcome", **answer})
            if call is not None and call.applied_at is not None:
                self._note(f"tour guide: answered {answer['outcome']} ({answer['reason']}) "
                           f"to {call.method}", t)
                self._settle(call, answer)

    def _settle(self, call: _Call, value: object) -> None:
        if self._call is call:
            self._call = None
        if call.future.done():
            return
        if isinstance(value, Exception):
            call.future.set_exception(value)
        else:
            call.future.set_result(value)

    def _publish(self, cycle: int, t: float, body: dict) -> None:
        if not self._subscribers:
            return
        msg = p.notification("event", {"cycle": cycle, "time": round(t, 3), **body})
        for send in list(self._subscribers.values()):
            send(msg)
