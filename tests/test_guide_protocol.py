"""The tour-guide protocol's pure parts: framing, request checking, parameters, encoding."""

from __future__ import annotations

import json
import os
import socket
import stat

import pytest
from hypothesis import given
from hypothesis import strategies as st

from robias_console.guide import endpoint
from robias_console.guide import protocol as p
from robias_console.guide.headless import parse_speed
from robias_console.guide.tour import run_tour


# -- framing ------------------------------------------------------------------------------
@given(st.lists(st.binary(max_size=40).map(lambda b: b.replace(b"\n", b"")), max_size=8),
       st.lists(st.integers(min_value=1, max_value=30), max_size=20))
def test_lines_come_out_the_same_however_the_stream_is_cut(lines, cuts):
    stream = b"".join(line + b"\n" for line in lines)
    framer, out, i = p.LineFramer(), [], 0
    for n in cuts:
        out += framer.feed(stream[i:i + n])
        i += n
    out += framer.feed(stream[i:])
    expected = [line[:-1] if line.endswith(b"\r") else line for line in lines]
    assert out == [line for line in expected if line.strip()]


def test_an_overlong_line_is_reported_once_and_the_next_line_is_read():
    f = p.LineFramer(max_bytes=10)
    out = f.feed(b"x" * 25) + f.feed(b"y" * 25) + f.feed(b"z\n" + b'{"a":1}\n')
    assert len(out) == 2 and isinstance(out[0], p.TooLong) and out[1] == b'{"a":1}'


def test_the_last_line_without_newline_is_read_at_the_end_of_the_stream():
    f = p.LineFramer()
    assert f.feed(b'{"a":1}') == [] and f.finish() == [b'{"a":1}']


# -- requests -----------------------------------------------------------------------------
@given(st.binary(max_size=200))
def test_any_bytes_give_a_request_or_an_error_response_never_an_exception(data):
    out = p.parse_request(data)
    assert isinstance(out, p.Request) or out["error"]["code"] in (
        p.PARSE_ERROR, p.INVALID_REQUEST, p.METHOD_NOT_FOUND)


@given(st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=5),
                    lambda kids: st.lists(kids, max_size=3) |
                    st.dictionaries(st.text(max_size=5), kids, max_size=3), max_leaves=10))
def test_any_json_value_as_params_is_checked_or_refused_with_params_error(value):
    for method in p.METHODS:
        try:
            p.check_params(method, value if isinstance(value, (dict, list)) else [value])
        except p.ParamsError as exc:
            assert str(exc).startswith(method)


def test_the_error_of_a_request_with_a_readable_id_carries_that_id():
    out = p.parse_request(b'{"jsonrpc": "1.0", "id": "a", "method": "status"}')
    assert out["id"] == "a" and out["error"]["code"] == p.INVALID_REQUEST


def test_a_request_without_id_is_a_notification():
    req = p.parse_request(b'{"jsonrpc": "2.0", "method": "stop"}')
    assert isinstance(req, p.Request) and req.notify


def test_an_unknown_method_lists_the_known_ones():
    out = p.parse_request(b'{"jsonrpc": "2.0", "id": 1, "method": "Goto"}')
    assert out["error"]["code"] == p.METHOD_NOT_FOUND
    assert out["error"]["data"]["methods"] == sorted(p.METHODS)


@pytest.mark.parametrize(("method", "params", "expected"), [
    ("goto", {"station": 5}, {"station": 5}),
    ("goto", [5], {"station": 5}),
    ("resume", {"proceed": True}, {"proceed": True}),
    ("status", {}, {}),
    ("status", [], {}),
])
def test_parameters_by_name_or_by_position(method, params, expected):
    assert p.check_params(method, params) == expected


@pytest.mark.parametrize(("method", "params", "says"), [
    ("goto", {}, "missing `station`"),
    ("goto", {"station": 2.0}, "whole number"),
    ("goto", {"station": 2, "fast": True}, "unknown parameter(s) fast"),
    ("resume", {"proceed": 1}, "true (continue) or false (abort)"),
    ("stop", [1], "takes no parameters"),
])
def test_bad_parameters_say_what_was_expected(method, params, says):
    with pytest.raises(p.ParamsError, match=None) as exc:
        p.check_params(method, params)
    assert says in str(exc.value)


def test_encoding_is_one_compact_line_and_not_a_number_becomes_null():
    line = p.encode(p.result(1, {"x": float("nan"), "name": "Prozesslabor"}))
    assert line.endswith(b"\n") and line.count(b"\n") == 1
    assert json.loads(line) == {"jsonrpc": "2.0", "id": 1,
                                "result": {"x": None, "name": "Prozesslabor"}}


# -- speed --------------------------------------------------------------------------------
@pytest.mark.parametrize("text", ["0", "-1", "fast", "nan", "inf"])
def test_a_speed_that_is_not_a_positive_factor_or_max_is_refused(text):
    with pytest.raises(ValueError, match="speed must be"):
        parse_speed(text)


# -- the socket's place ---------------------------------------------------------------------
def test_the_default_path_is_in_the_runtime_dir_else_a_private_dir_under_temp(tmp_path):
    env = {"XDG_RUNTIME_DIR": str(tmp_path)}
    assert endpoint.default_socket_path(env) == tmp_path / "robias" / "guide.sock"
    assert endpoint.default_socket_path({}).parent.name == f"robias-{os.getuid()}"
    assert endpoint.default_socket_path({"ROBIAS_GUIDE_SOCKET": "/x/g.sock"}).as_posix() == \
        "/x/g.sock"


def test_bind_makes_the_directory_0700_and_the_socket_0600(tmp_path):
    path = tmp_path / "new" / "guide.sock"
    sock = endpoint.bind(path)
    try:
        assert stat.S_IMODE(os.stat(path.parent).st_mode) == 0o700
        assert stat.S_IMODE(os.lstat(path).st_mode) == 0o600
    finally:
        sock.close()


def test_bind_refuses_a_file_that_is_not_a_socket(tmp_path):
    (tmp_path / "guide.sock").write_text("not a socket")
    with pytest.raises(endpoint.EndpointError, match="not a socket"):
        endpoint.bind(tmp_path / "guide.sock")


def test_bind_refuses_a_live_socket_naming_our_pid(tmp_path):
    first = endpoint.bind(tmp_path / "guide.sock")
    try:
        with pytest.raises(endpoint.AlreadyServed, match=f"already served by PID {os.getpid()}"):
            endpoint.bind(tmp_path / "guide.sock")
    finally:
        first.close()


def test_bind_replaces_a_stale_socket(tmp_path):
    path = tmp_path / "guide.sock"
    dead = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    dead.bind(str(path))
    dead.close()
    endpoint.bind(path).close()


def test_bind_refuses_a_symlinked_directory(tmp_path):
    (tmp_path / "real").mkdir(mode=0o700)
    (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(endpoint.EndpointError, match="not a directory"):
        endpoint.bind(tmp_path / "link" / "guide.sock")


# -- the tour guide's policy ------------------------------------------------------------------
class Scripted:
    """Answers GoTo and Resume from a list, as a server would; records what was sent."""

    def __init__(self, *answers: dict):
        self.answers, self.sent = list(answers), []

    def goto(self, n):
        self.sent.append(("goto", n))
        return self.answers.pop(0)

    def resume(self, proceed):
        self.sent.append(("resume", proceed))
        return self.answers.pop(0)


def _a(reason: str, station: int) -> dict:
    return {"outcome": "OK" if reason == "reached" else "ERROR", "reason": reason,
            "message": reason, "station": station}


def test_tour_resume_continues_at_most_max_resumes_times_then_aborts():
    g = Scripted(_a("door closed", 2), _a("door closed", 2), _a("door closed", 2),
                 _a("aborted", 2))
    legs = run_tour(g, [2, 3], on_error="resume", max_resumes=2, sleep=lambda s: None)
    assert g.sent == [("goto", 2), ("resume", True), ("resume", True), ("resume", False)]
    assert [(leg.reason, leg.resumes) for leg in legs] == [("door closed", 2)]


def test_tour_skip_aborts_the_leg_and_goes_on():
    g = Scripted(_a("way blocked", 2), _a("aborted", 2), _a("reached", 3))
    legs = run_tour(g, [2, 3], on_error="skip")
    assert g.sent == [("goto", 2), ("resume", False), ("goto", 3)]
    assert [leg.ok for leg in legs] == [False, True]


def test_tour_ends_when_the_operator_stopped_it_even_when_skipping():
    g = Scripted(_a("stopped by operator", 2))
    legs = run_tour(g, [2, 3], on_error="skip")
    assert g.sent == [("goto", 2)] and len(legs) == 1


def test_tour_says_the_visitor_message_after_an_error():
    said = []
    run_tour(Scripted(_a("door closed", 2), _a("aborted", 2)), [2], say=said.append)
    assert said == ["door closed"]


# -- a subscriber that does not read ----------------------------------------------------------
class _Transport:
    def __init__(self):
        self.buffered = 0

    def get_write_buffer_size(self) -> int:
        return self.buffered


class _Writer:
    """What the server's connection needs of an asyncio StreamWriter."""

    def __init__(self):
        self.transport, self.lines = _Transport(), []

    def is_closing(self) -> bool:
        return False

    def write(self, data: bytes) -> None:
        self.lines.append(json.loads(data))


def test_events_for_a_subscriber_too_far_behind_are_dropped_and_counted():
    from robias_console.guide.server import MAX_BUFFERED, _Connection

    writer = _Writer()
    conn = _Connection(writer)
    writer.transport.buffered = MAX_BUFFERED + 1
    for i in range(3):
        conn.notify(p.notification("event", {"cycle": i, "kind": "plan"}))
    writer.transport.buffered = 0
    conn.notify(p.notification("event", {"cycle": 3, "kind": "plan"}))
    conn.notify(p.notification("event", {"cycle": 4, "kind": "plan"}))
    assert [m["params"].get("dropped") for m in writer.lines] == [3, None]
    assert [m["params"]["cycle"] for m in writer.lines] == [3, 4]
