"""A running session, live in Foxglove: the recording's channels over Foxglove's WebSocket
protocol, served by the Foxglove SDK (``foxglove-sdk``).

The channels, their schemas and the messages of each cycle are the recording's own
(:mod:`robias_console.recording.channels`, :mod:`robias_console.recording.stream`): a user
who knows a recording in Foxglove sees the same topics live -- laser, poses, ``/tf``, plan,
map, waypoints, doors, log and the exact ``/robias/*`` JSON channels. The map, the waypoint
graph, the doors and the plan are sent when they change; a client that subscribes later is
sent the last one at once, so it sees the floor without waiting for a change.

Connect Foxglove to ``ws://127.0.0.1:8765`` (Open connection, Foxglove WebSocket). The
server listens on 127.0.0.1 unless told otherwise: the protocol has no authentication.

The address is parsed by :mod:`robias_console.interop.address`.
"""

from __future__ import annotations

import json
import threading
import time
from typing import Any

import foxglove
from foxglove.websocket import Capability, ServerListener

from robias_console.interop.address import DEFAULT_HOST, DEFAULT_PORT, LiveError, parse_address
from robias_console.recording import channels as ch
from robias_console.recording.stream import CycleMessages, message_bytes, proto_schema

LATCHED = (ch.TOPIC_MAP, ch.TOPIC_WAYPOINTS, ch.TOPIC_DOORS, ch.TOPIC_PLAN)
"""Topics sent only when they change: a new subscriber gets the last message at once."""


class _Listener(ServerListener):
    """Re-sends a latched topic's last message to whoever subscribes to it."""

    def __init__(self, live: LiveStream) -> None:
        self._live = live

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self._live._resend(channel.topic)


class LiveStream:
    """Serve a session's channels live; use :meth:`write` as a session listener.

    Parameters
    ----------
    world, waypoints
        The session's map (drawn on ``/map`` and ``/waypoints``).
    host, port : str, int
        Where to listen; port 0 picks a free one (see :attr:`port`).
    pace : float, optional
        Hold each cycle until ``pace`` times real time allows it (1.0: real time), for
        headless runs that would otherwise finish before anyone can look; None runs as fast
        as the caller steps (the console paces itself).

    Raises
    ------
    LiveError
        When the server cannot listen there.
    """

    def __init__(self, world, waypoints, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
                 *, pace: float | None = None, name: str = "robias") -> None:
        self._context = foxglove.Context()
        self._lock = threading.Lock()
        self._last: dict[str, tuple[bytes, int]] = {}
        self._channels: dict[str, foxglove.Channel] = {}
        for topic, schema_name in ch.PROTOBUF_TOPICS.items():
            schema = foxglove.Schema(name=schema_name, encoding="protobuf",
                                     data=proto_schema(schema_name))
            self._channels[topic] = foxglove.Channel(topic, schema=schema,
                                                     message_encoding="protobuf",
                                                     context=self._context)
        for topic, js in ch.JSON_SCHEMAS.items():
            schema = foxglove.Schema(name=js["title"], encoding="jsonschema",
                                     data=json.dumps(js).encode("utf-8"))
            self._channels[topic] = foxglove.Channel(topic, schema=schema,
                                                     message_encoding="json",
                                                     context=self._context)
        try:
            self._server = foxglove.start_server(
                name=name, host=host, port=port, context=self._context,
                capabilities=[Capability.Time], server_listener=_Listener(self))
        except Exception as exc:  # the SDK raises its own error types for bind failures
            raise LiveError(f"cannot serve Foxglove on {host}:{port}: {exc}") from None
        self.host = host
        self.port = int(self._server.port)
        self.bytes_sent = 0
        """Bytes of message data logged so far (each subscriber gets a copy)."""
        self.cycles = 0
        self._messages = CycleMessages(world, waypoints)
        self._pace = pace
        self._t0: float | None = None
        self._closed = False
        for m in self._messages.opening():
            self._log(*m)

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def _log(self, topic: str, t_ns: int, cycle: int, message: Any) -> None:
        data = message_bytes(message)
        with self._lock:
            if topic in LATCHED:
                self._last[topic] = (data, t_ns)
            self.bytes_sent += len(data)
        self._channels[topic].log(data, log_time=t_ns)

    def _resend(self, topic: str) -> None:
        with self._lock:
            last = self._last.get(topic)
        if last is not None and not self._closed:
            self._channels[topic].log(last[0], log_time=last[1])

    def write(self, rec: Any) -> None:
        """Stream one cycle (a :class:`CycleRecord`); a session listener."""
        if self._closed:
            return
        if self._pace:
            now = time.monotonic()
            if self._t0 is None:
                self._t0 = now - float(rec.frame.time) / self._pace
            wait = self._t0 + float(rec.frame.time) / self._pace - now
            if wait > 0:
                time.sleep(wait)
        last_ns = 0
        for m in self._messages.cycle(rec):
            self._log(*m)
            last_ns = m[1]
        self._server.broadcast_time(last_ns)
        self.cycles += 1

    def close(self) -> None:
        """Stop serving (idempotent)."""
        if not self._closed:
            self._closed = True
            self._server.stop()

    def __enter__(self) -> LiveStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def attach_live(session: Any, address: str | None, *, pace: float | None = None
                ) -> LiveStream:
    """Serve ``session`` live in Foxglove at ``address`` (``HOST:PORT``, None: the
    default) and add the stream as its listener: what ``console``, ``goto``, ``tour`` and
    ``serve`` call. Close the returned stream when the session ends.

    Raises
    ------
    LiveError
        Bad address, or nothing can listen there.
    """
    host, port = parse_address(address)
    live = LiveStream(session.world, session.waypoints, host, port, pace=pace)
    session.add_listener(live.write)
    return live
