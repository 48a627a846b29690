"""The tour-guide protocol: JSON-RPC 2.0, one UTF-8 JSON object per ``\\n``-ended line.

Pure functions and plain data, no I/O: split a byte stream into lines (:class:`LineFramer`),
turn a line into a checked :class:`Request` or the error response it deserves
(:func:`parse_request`), check each method's parameters (:func:`check_params`) and build the
response and notification objects (:func:`result`, :func:`error`, :func:`notification`).
The methods and their answers are described in ``docs/guide-protocol.md``.

Units on the wire are those of the map files: millimetres and degrees; times in seconds of
simulated time.

Examples
--------
>>> req = parse_request(b'{"jsonrpc": "2.0", "id": 1, "method": "goto", "params": {"station": 2}}')
>>> req.method, req.id, check_params(req.method, req.params)
('goto', 1, {'station': 2})
>>> parse_request(b'{"jsonrpc": "2.0", "id": 7, "method": "fly"}')["error"]["code"]
-32601
>>> encode(result(1, {"state": "ready"}))
b'{"jsonrpc":"2.0","id":1,"result":{"state":"ready"}}\\n'
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

VERSION = "2.0"

# -- error codes: the standard ones of JSON-RPC 2.0, then this server's (-32000..-32099) ------
PARSE_ERROR = -32700
INVALID_REQUEST = -32600
METHOD_NOT_FOUND = -32601
INVALID_PARAMS = -32602
INTERNAL_ERROR = -32603
BUSY = -32000
"""A navigation is running (or waits for Resume); ``data`` names its target and state."""
NOT_WAITING = -32001
"""``resume`` while no navigation waits for Resume."""
NO_NAVIGATOR = -32002
"""The server has no live session to send the command to."""

MAX_LINE_BYTES = 64 * 1024
"""A request line longer than this is refused (Invalid Request) without being parsed."""

METHODS: dict[str, tuple[str, ...]] = {
    "goto": ("station",),
    "resume": ("proceed",),
    "status": (),
    "stop": (),
    "subscribe": (),
}
"""Each method and the names of its parameters, in positional order."""

BLOCKING = frozenset({"goto", "resume"})
"""Methods that answer only when the navigation they started ends."""

_NO_ID = object()


class ParamsError(ValueError):
    """Parameters that do not fit the method; the message says what was expected."""


@dataclass(frozen=True, slots=True)
class Request:
    """A well-formed JSON-RPC request. ``id`` is absent (``notify`` True) for a notification."""

    method: str
    params: dict | list = field(default_factory=dict)
    id: Any = None
    notify: bool = False


def error(id_: Any, code: int, message: str, data: Any = None) -> dict:
    """An error response object.

    >>> error(None, PARSE_ERROR, "Parse error")
    {'jsonrpc': '2.0', 'id': None, 'error': {'code': -32700, 'message': 'Parse error'}}
    """
    err: dict = {"code": int(code), "message": str(message)}
    if data is not None:
        err["data"] = data
    return {"jsonrpc": VERSION, "id": id_, "error": err}


def result(id_: Any, value: Any) -> dict:
    """A success response object."""
    return {"jsonrpc": VERSION, "id": id_, "result": value}


def notification(method: str, params: dict) -> dict:
    """A notification (no ``id``): what the server sends to subscribers (method ``event``)."""
    return {"jsonrpc": VERSION, "method": method, "params": params}


def _plain(value: Any) -> Any:
    """``json.dumps`` fallback: NumPy scalars and arrays, tuples in odd places, sets."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (set, frozenset)):
        return sorted(value)
    return str(value)


def encode(obj: dict) -> bytes:
    """One object as one line: compact UTF-8 JSON and ``\\n`` (no NaN: they become null)."""
    return (json.dumps(_finite(obj), separators=(",", ":"), ensure_ascii=False,
                       allow_nan=False, default=_plain) + "\n").encode("utf-8")


def _finite(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _valid_id(value: Any) -> bool:
    return value is None or isinstance(value, str) or \
        (isinstance(value, (int, float)) and not isinstance(value, bool))


def parse_request(line: bytes | str) -> Request | dict:
    """A request line to a :class:`Request`, or to the error response object to send back.

    The error's ``id`` is the request's when it could be read, else ``null``, as JSON-RPC 2.0
    says. A batch (a JSON array) is refused: this protocol is one object per line.

    >>> parse_request(b"{not json")["error"]["code"]
    -32700
    >>> parse_request(b'[{"jsonrpc": "2.0", "method": "status", "id": 1}]')["error"]["message"]
    'Invalid Request: batches are not supported, send one object per line'
    """
    if isinstance(line, bytes):
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError as exc:
            return error(None, PARSE_ERROR, f"Parse error: not UTF-8 (byte {exc.start})")
    else:
        text = line
    try:
        obj = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        where = f" at column {exc.colno}" if isinstance(exc, json.JSONDecodeError) else ""
        return error(None, PARSE_ERROR, f"Parse error: not JSON{where}")
    if isinstance(obj, list):
        return error(None, INVALID_REQUEST,
                     "Invalid Request: batches are not supported, send one object per line")
    if not isinstance(obj, dict):
        return error(None, INVALID_REQUEST, "Invalid Request: expected a JSON object")
    id_ = obj.get("id", _NO_ID)
    reply_id = None if id_ is _NO_ID or not _valid_id(id_) else id_
    if id_ is not _NO_ID and not _valid_id(id_):
        return error(None, INVALID_REQUEST, "Invalid Request: `id` must be a string, a number "
                     "or null")
    if obj.get("jsonrpc") != VERSION:
        return error(reply_id, INVALID_REQUEST, 'Invalid Request: `jsonrpc` must be "2.0"')
    method = obj.get("method")
    if not isinstance(method, str):
        return error(reply_id, INVALID_REQUEST, "Invalid Request: `method` must be a string")
    params = obj.get("params", {})
    if not isinstance(params, (dict, list)):
        return error(reply_id, INVALID_REQUEST,
                     "Invalid Request: `params` must be an object or an array")
    extra = set(obj) - {"jsonrpc", "id", "method", "params"}
    if extra:
        return error(reply_id, INVALID_REQUEST,
                     f"Invalid Request: unknown member(s) {', '.join(sorted(extra))}")
    if method not in METHODS:
        return error(reply_id, METHOD_NOT_FOUND, f"Method not found: {method!r}",
                     {"methods": sorted(METHODS)})
    return Request(method, params, None if id_ is _NO_ID else id_, notify=id_ is _NO_ID)


def check_params(method: str, params: dict | list) -> dict:
    """The parameters of a known method by name, checked; raises :class:`ParamsError`.

    By position (``[2]``) or by name (``{"station": 2}``), as JSON-RPC allows.

    >>> check_params("resume", [False])
    {'proceed': False}
    >>> check_params("goto", {"station": "2"})
    Traceback (most recent call last):
    ...
    robias_console.guide.protocol.ParamsError: goto: `station` must be a whole number, got "2"
    """
    names = METHODS[method]
    if isinstance(params, list):
        if len(params) > len(names):
            raise ParamsError(f"{method}: takes {_count(names)}, got {len(params)}")
        params = dict(zip(names, params, strict=False))
    unknown = set(params) - set(names)
    if unknown:
        raise ParamsError(f"{method}: unknown parameter(s) {', '.join(sorted(unknown))}; "
                          f"it takes {_count(names)}")
    missing = [n for n in names if n not in params]
    if missing:
        raise ParamsError(f"{method}: missing `{missing[0]}`")
    if method == "goto":
        s = params["station"]
        if isinstance(s, bool) or not isinstance(s, int):
            raise ParamsError(f"goto: `station` must be a whole number, got {json.dumps(s)}")
        return {"station": s}
    if method == "resume":
        p = params["proceed"]
        if not isinstance(p, bool):
            raise ParamsError(f"resume: `proceed` must be true (continue) or false (abort), "
                              f"got {json.dumps(p)}")
        return {"proceed": p}
    return {}


def _count(names: tuple[str, ...]) -> str:
    if not names:
        return "no parameters"
    return "parameter(s) " + ", ".join(f"`{n}`" for n in names)


@dataclass(frozen=True, slots=True)
class TooLong:
    """A line that went past :data:`MAX_LINE_BYTES`; what was read of it is dropped."""

    size: int


class LineFramer:
    """Split a byte stream into ``\\n``-ended lines, refusing overlong ones.

    ``feed`` returns the complete lines found so far (without ``\\n``; a ``\\r`` before it is
    dropped too); a line longer than ``max_bytes`` comes out once as :class:`TooLong` and the
    rest of it, up to its ``\\n``, is skipped. Blank lines are skipped.

    >>> f = LineFramer(max_bytes=8)
    >>> f.feed(b'{"a":1}\\n{"b"'), f.feed(b':2}\\n'), f.feed(b'0123456789'), f.feed(b'9\\n{}\\n')
    ([b'{"a":1}'], [b'{"b":2}'], [TooLong(size=10)], [b'{}'])
    """

    def __init__(self, max_bytes: int = MAX_LINE_BYTES):
        self.max_bytes = max_bytes
        self._buf = bytearray()
        self._skipping = False

    def feed(self, data: bytes) -> list[bytes | TooLong]:
        out: list[bytes | TooLong] = []
        self._buf += data
        while True:
            nl = self._buf.find(b"\n")
            if nl < 0:
                if not self._skipping and len(self._buf) > self.max_bytes:
                    out.append(TooLong(len(self._buf)))
                    self._skipping = True
                if self._skipping:
                    self._buf.clear()
                return out
            line = bytes(self._buf[:nl])
            del self._buf[:nl + 1]
            if self._skipping:
                self._skipping = False
                continue
            if line.endswith(b"\r"):
                line = line[:-1]
            if len(line) > self.max_bytes:
                out.append(TooLong(len(line)))
            elif line.strip():
                out.append(line)

    def finish(self) -> list[bytes | TooLong]:
        """At the end of the stream: the last line if it had no ``\\n`` (as ``feed`` would)."""
        if self._skipping or not self._buf:
            self._buf.clear()
            return []
        return self.feed(b"\n")

    @property
    def pending(self) -> int:
        """Bytes of an unfinished line held back."""
        return len(self._buf)


def too_long_error(item: TooLong, max_bytes: int = MAX_LINE_BYTES) -> dict:
    """The error response for an overlong line."""
    return error(None, INVALID_REQUEST,
                 f"Invalid Request: line longer than {max_bytes} bytes ({item.size} read)")
