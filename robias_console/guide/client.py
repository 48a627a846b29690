"""A small blocking client of the tour-guide socket, for scripts, tests and ``robias guide``.

Examples
--------
A tour guide in four lines (with ``robias serve`` running)::

    from robias_console.guide.client import GuideClient

    with GuideClient() as guide:
        answer = guide.goto(2)           # blocks until the navigation ends
        if answer["outcome"] == "ERROR":
            print(answer["message"])     # "Door closed, please open it"
            guide.resume(False)

``events()`` subscribes and yields each event notification's ``params`` as it comes.
"""

from __future__ import annotations

import itertools
import json
import os
import socket
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from robias_console.guide import protocol as p
from robias_console.guide.endpoint import default_socket_path


class GuideUnavailable(Exception):
    """No server answers at the socket (or it went away); the message says where."""


class GuideError(Exception):
    """The server answered a JSON-RPC error: ``code``, ``message`` and ``data``."""

    def __init__(self, code: int, message: str, data: object = None):
        super().__init__(message)
        self.code, self.message, self.data = code, message, data


class GuideClient:
    """One connection to a guide server.

    Parameters
    ----------
    path : Path, optional
        The socket; :func:`~robias_console.guide.endpoint.default_socket_path` by default.
    timeout_s : float, optional
        Give up waiting for an answer after this many wall seconds (default: wait as long as
        the navigation takes, which is the point of ``goto``).
    """

    def __init__(self, path: Path | str | None = None, timeout_s: float | None = None):
        self.path = Path(path) if path is not None else default_socket_path()
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.settimeout(timeout_s)
        try:
            self._sock.connect(os.fspath(self.path))
        except (FileNotFoundError, ConnectionRefusedError):
            self._sock.close()
            raise GuideUnavailable(f"no guide server at {self.path} (start one with "
                                   "`robias serve` or `robias console --listen`)") from None
        except OSError as exc:
            self._sock.close()
            raise GuideUnavailable(f"cannot connect to {self.path}: "
                                   f"{exc.strerror or exc}") from None
        self._ids = itertools.count(1)
        self._framer = p.LineFramer(max_bytes=16 * p.MAX_LINE_BYTES)
        self._lines: deque[bytes] = deque()
        self._events: deque[dict] = deque()

    def __enter__(self) -> GuideClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._sock.close()

    # -- the wire --------------------------------------------------------------------------
    def _read_message(self) -> dict:
        while not self._lines:
            try:
                data = self._sock.recv(65536)
            except TimeoutError:
                raise GuideUnavailable(f"{self.path}: no answer in time") from None
            except OSError as exc:
                raise GuideUnavailable(f"{self.path}: {exc.strerror or exc}") from None
            if not data:
                raise GuideUnavailable(f"{self.path}: the server closed the connection")
            for item in self._framer.feed(data):
                if isinstance(item, p.TooLong):
                    raise GuideUnavailable(f"{self.path}: an answer too long to read")
                self._lines.append(item)
        return json.loads(self._lines.popleft())

    def call(self, method: str, params: dict | None = None) -> object:
        """Send one request and wait for its answer; raises :class:`GuideError` on an error.

        Event notifications that arrive meanwhile are kept for :meth:`events`.
        """
        rid = next(self._ids)
        msg = {"jsonrpc": p.VERSION, "id": rid, "method": method}
        if params:
            msg["params"] = params
        try:
            self._sock.sendall(p.encode(msg))
        except OSError as exc:
            raise GuideUnavailable(f"{self.path}: {exc.strerror or exc}") from None
        while True:
            reply = self._read_message()
            if "id" not in reply:
                self._events.append(reply.get("params", {}))
                continue
            if reply["id"] != rid:
                continue  # an answer to a request of someone who shares this object's socket
            if "error" in reply:
                e = reply["error"]
                raise GuideError(e.get("code", p.INTERNAL_ERROR), e.get("message", ""),
                                 e.get("data"))
            return reply["result"]

    # -- the methods -----------------------------------------------------------------------
    def goto(self, station: int) -> dict:
        """GoTo(station): ``{"outcome", "reason", "message", "station", "time"}`` when it ends."""
        return self.call("goto", {"station": int(station)})  # type: ignore[return-value]

    def resume(self, proceed: bool) -> dict:
        """Resume(continue | abort) after an ERROR; answers when that navigation ends."""
        return self.call("resume", {"proceed": bool(proceed)})  # type: ignore[return-value]

    def status(self) -> dict:
        """State, target, waypoint, pose estimate (mm, deg), simulated time; at once."""
        return self.call("status")  # type: ignore[return-value]

    def stop(self) -> dict:
        """End the running navigation (its GoTo answers ERROR "stopped by operator")."""
        return self.call("stop")  # type: ignore[return-value]

    def events(self) -> Iterator[dict]:
        """Subscribe now; the iterator yields every event (``params`` of each notification)
        from then on, until the connection closes."""
        self.call("subscribe")
        return self._stream()

    def _stream(self) -> Iterator[dict]:
        while True:
            while self._events:
                yield self._events.popleft()
            msg = self._read_message()
            if "id" not in msg:
                self._events.append(msg.get("params", {}))
