"""The socket server: connections, lines in, responses and notifications out.

One asyncio task per connection reads bytes, splits them into lines
(:class:`~robias_console.guide.protocol.LineFramer`) and answers each request. ``status``,
``stop`` and ``subscribe`` are answered in order, at once; ``goto`` and ``resume`` are
answered by tasks of their own when the navigation ends, so that a client may ask ``status``
(or ``stop``) while its ``goto`` blocks; responses carry the request's ``id``. Requests take
effect in the order they arrive: a ``status`` sent right after a ``goto`` already sees it.
A request without ``id`` (a notification) is carried out and not answered, as JSON-RPC says.

Nothing a client sends or does ends the server: bad lines get their error response, an
exception inside a method is an Internal error (-32603), a client that disconnects is
forgotten (its navigation goes on; ``status`` shows it, ``stop`` ends it). A subscriber that
does not read is not waited for: when more than :data:`MAX_BUFFERED` bytes wait for it, its
notifications are dropped and the next one it gets says how many (``dropped``).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
from pathlib import Path

from robias_console.guide import endpoint
from robias_console.guide import protocol as p
from robias_console.guide.service import GuideService, RpcError

MAX_BUFFERED = 1 << 20
"""Bytes waiting to be sent to a client beyond which its notifications are dropped."""

log = logging.getLogger(__name__)


class _Connection:
    """One client: its writer, and what it was not sent."""

    def __init__(self, writer: asyncio.StreamWriter):
        self.writer = writer
        self.dropped = 0

    @property
    def open(self) -> bool:
        return not self.writer.is_closing()

    def send(self, obj: dict) -> None:
        if self.open:
            self.writer.write(p.encode(obj))

    def notify(self, obj: dict) -> None:
        """A notification, unless the client is too far behind (then it is counted)."""
        if not self.open:
            return
        if self.writer.transport.get_write_buffer_size() > MAX_BUFFERED:
            self.dropped += 1
            return
        if self.dropped:
            obj = {**obj, "params": {**obj["params"], "dropped": self.dropped}}
            self.dropped = 0
        self.writer.write(p.encode(obj))


class GuideServer:
    """Serve ``service`` on a bound listening socket (:func:`endpoint.bind`).

    Parameters
    ----------
    service : GuideService
    sock : socket.socket
        A listening Unix socket; the server owns it from now on.
    path : Path
        Where ``sock`` is bound (removed again by :meth:`close` if it is still ours).
    """

    def __init__(self, service: GuideService, sock: socket.socket, path: Path):
        self.service = service
        self.path = Path(path)
        self._sock = sock
        self._ident = endpoint.identity(self.path)
        self._server: asyncio.AbstractServer | None = None
        self._clients: set[asyncio.Task] = set()
        self.connections = 0

    async def start(self) -> None:
        """Start accepting clients on the running loop."""
        self._server = await asyncio.start_unix_server(self._client, sock=self._sock)

    async def close(self) -> None:
        """Stop accepting, drop the clients, remove the socket file."""
        self.close_now()
        if self._server is not None:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(self._server.wait_closed(), 1.0)

    def close_now(self) -> None:
        """Like :meth:`close`, from synchronous code."""
        if self._server is not None:
            self._server.close()
        for task in list(self._clients):
            task.cancel()
        self.service.close()
        endpoint.release(self.path, self._ident)

    # -- one client -----------------------------------------------------------------------
    async def _client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        if task is not None:
            self._clients.add(task)
        self.connections += 1
        conn = _Connection(writer)
        framer = p.LineFramer()
        calls: set[asyncio.Task] = set()
        try:
            while True:
                data = await reader.read(65536)
                items = framer.feed(data) if data else framer.finish()
                for item in items:
                    await self._line(item, conn, calls)
                    await self._drain(conn)
                if not data:
                    break
            # the client closed its sending side: it takes no more notifications, but the
            # answers to its calls still go out if it is still reading
            self.service.forget(conn)
            if calls:
                await asyncio.gather(*calls, return_exceptions=True)
                await self._drain(conn)
        except (ConnectionError, asyncio.IncompleteReadError):
            pass
        except asyncio.CancelledError:
            for c in calls:
                c.cancel()
            raise
        finally:
            self.service.forget(conn)
            with contextlib.suppress(Exception):
                writer.close()
            if task is not None:
                self._clients.discard(task)

    async def _drain(self, conn: _Connection) -> None:
        if conn.open:
            with contextlib.suppress(ConnectionError):
                await conn.writer.drain()

    async def _line(self, item: bytes | p.TooLong, conn: _Connection,
                    calls: set[asyncio.Task]) -> None:
        if isinstance(item, p.TooLong):
            conn.send(p.too_long_error(item))
            return
        req = p.parse_request(item)
        if isinstance(req, dict):  # the error response it deserves
            conn.send(req)
            return
        try:
            value = self.service.call(req.method, req.params, conn, conn.notify)
        except RpcError as exc:
            self._reply(conn, req, p.error(req.id, exc.code, exc.message, exc.data))
            return
        except Exception as exc:  # a bug must not end the server: say so and go on
            log.exception("guide: %s failed", req.method)
            self._reply(conn, req, p.error(req.id, p.INTERNAL_ERROR,
                                           f"Internal error: {type(exc).__name__}: {exc}"))
            return
        if isinstance(value, asyncio.Future):  # goto/resume: answered when it ends
            call = asyncio.create_task(self._answer_later(req, conn, value))
            calls.add(call)
            call.add_done_callback(calls.discard)
        else:
            self._reply(conn, req, p.result(req.id, value))

    def _reply(self, conn: _Connection, req: p.Request, response: dict) -> None:
        if not req.notify:
            conn.send(response)

    async def _answer_later(self, req: p.Request, conn: _Connection,
                            future: asyncio.Future) -> None:
        try:
            response = p.result(req.id, await future)
        except RpcError as exc:
            response = p.error(req.id, exc.code, exc.message, exc.data)
        except asyncio.CancelledError:
            response = p.error(req.id, p.INTERNAL_ERROR, "the server is shutting down")
            self._reply(conn, req, response)
            raise
        self._reply(conn, req, response)
        await self._drain(conn)
