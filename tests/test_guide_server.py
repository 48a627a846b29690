"""The tour-guide socket against a real ``robias serve --speed max`` process (DESIGN 6.6).

The clients here are raw sockets written in the tests, not the project's client, so that the
wire format itself is what is checked.
"""

from __future__ import annotations

import json
import os
import socket
import stat
import threading
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.commands.serve import bind_socket
from tests.guidehelpers import RawClient, Served

HALL = Path(__file__).parent / "data" / "guide_hall"  # stations 2, 3, 4 in a row, 2 m apart
runner = CliRunner()


@pytest.fixture(scope="module")
def nominal(tmp_path_factory):
    """One server on a small hall (short legs), shared by the tests that leave it idle."""
    path = tmp_path_factory.mktemp("guide") / "run" / "guide.sock"
    server = Served(path, "--map", str(HALL)).wait_ready()
    yield path
    server.close()


@pytest.fixture(scope="module")
def paced(tmp_path_factory):
    """A server on the hall at 10x real time: its far leg (about 19 s simulated) runs for
    seconds, so that a test can reach it while it runs, however busy the machine (at full
    speed it ends in a tenth of a second)."""
    path = tmp_path_factory.mktemp("guide") / "run" / "guide.sock"
    server = Served(path, "--map", str(HALL), speed="10").wait_ready()
    yield path
    server.close()


def far_station(c: RawClient) -> int:
    """The hall's station farthest from the robot: a leg that takes a while."""
    return 4 if c.call("status")["result"]["pose"]["x_mm"] < 5000 else 2


@pytest.fixture(scope="module")
def door_closed(tmp_path_factory):
    """A server whose PC-Labor 2 door is shut: stations 2 and 3 cannot be reached."""
    path = tmp_path_factory.mktemp("guide") / "run" / "guide.sock"
    server = Served(path, "--scenario", "pclabor_door_closed").wait_ready()
    yield path
    server.close()


def guide(*args: str, socket_path):
    """``robias guide ARGS --socket PATH``, in this process, against the server process."""
    return runner.invoke(app, ["guide", *args, "--socket", str(socket_path)])


# -- GoTo / Resume ------------------------------------------------------------------------
def test_a_raw_client_sends_goto_and_gets_ok(nominal):
    c = RawClient(nominal)
    c.send_bytes(b'{"jsonrpc": "2.0", "id": "leg-1", "method": "goto", "params": {"station": 2}}\n')
    reply = c.recv_response()
    assert reply["jsonrpc"] == "2.0" and reply["id"] == "leg-1"
    assert reply["result"]["outcome"] == "OK"
    assert reply["result"]["reason"] == "reached" and reply["result"]["station"] == 2
    assert reply["result"]["message"] == "Here we are."


def test_goto_takes_its_station_by_position_too(nominal):
    reply = RawClient(nominal).call("goto", [3])
    assert reply["result"]["outcome"] == "OK" and reply["result"]["station"] == 3


def test_goto_to_an_unknown_station_is_an_error_outcome_not_a_protocol_error(nominal):
    reply = RawClient(nominal).call("goto", {"station": 99})
    assert reply["result"]["outcome"] == "ERROR"
    assert reply["result"]["reason"] == "invalid target"


def test_door_closed_gives_error_then_resume_false_gives_aborted(door_closed):
    c = RawClient(door_closed)
    first = c.call("goto", {"station": 2})["result"]
    assert (first["outcome"], first["reason"]) == ("ERROR", "door closed")
    assert first["message"] == "Door closed, please open it"
    assert c.call("status")["result"]["state"] == "wait_resume"
    second = c.call("resume", {"proceed": False})["result"]
    assert (second["outcome"], second["reason"]) == ("ERROR", "aborted")
    assert c.call("status")["result"]["state"] == "ready"


def test_resume_true_answers_when_that_navigation_ends_here_at_the_shut_door_again(door_closed):
    c = RawClient(door_closed)
    assert c.call("goto", {"station": 3})["result"]["reason"] == "door closed"
    again = c.call("resume", {"proceed": True})["result"]
    assert (again["outcome"], again["reason"], again["station"]) == ("ERROR", "door closed", 3)
    assert c.call("resume", [False])["result"]["reason"] == "aborted"


def test_resume_with_nothing_to_resume_is_the_not_waiting_error(nominal):
    reply = RawClient(nominal).call("resume", {"proceed": True})
    assert reply["error"]["code"] == -32001
    assert "not waiting for resume" in reply["error"]["message"]


def test_a_second_goto_while_one_runs_is_busy_with_the_running_target(paced):
    a, b = RawClient(paced), RawClient(paced)
    target = far_station(a)
    a.send("goto", {"station": target})
    running = b.wait_busy()
    assert running["target"] == target
    reply = b.call("goto", {"station": 3})
    assert reply["error"]["code"] == -32000 and "busy" in reply["error"]["message"]
    assert reply["error"]["data"]["target"] == target
    assert a.recv_response()["result"]["outcome"] == "OK"  # the first one was not disturbed


def test_status_right_after_goto_on_the_same_line_already_sees_it(nominal):
    c = RawClient(nominal)
    target = far_station(c)
    c.send_bytes(b'{"jsonrpc":"2.0","id":1,"method":"goto","params":{"station":%d}}\n'
                 b'{"jsonrpc":"2.0","id":2,"method":"status"}\n' % target)
    status = c.recv_response()  # status answers at once, before the goto
    assert status["id"] == 2 and status["result"]["busy"] is True
    assert status["result"]["target"] == target
    assert c.recv_response()["id"] == 1


def test_status_answers_at_once_in_mm_and_degrees(nominal):
    s = RawClient(nominal).call("status")["result"]
    assert {"state", "target", "waypoint", "pose", "time", "cycle", "busy"} <= set(s)
    assert set(s["pose"]) == {"x_mm", "y_mm", "theta_deg"}
    assert 0 <= s["pose"]["x_mm"] <= 9000 and 0 <= s["pose"]["y_mm"] <= 4000
    assert s["pid"] > 0


def test_stop_ends_the_running_goto_with_stopped_by_operator(paced):
    a, b = RawClient(paced), RawClient(paced)
    target = far_station(a)
    a.send("goto", {"station": target})
    b.wait_busy()
    stopped = b.call("stop")["result"]
    assert stopped["stopped"] is True and stopped["target"] == target
    answer = a.recv_response()["result"]
    assert (answer["outcome"], answer["reason"]) == ("ERROR", "stopped by operator")
    assert b.call("status")["result"]["busy"] is False
    assert b.call("stop")["result"]["stopped"] is False  # nothing left to stop


def test_subscribe_streams_state_changes_and_the_outcome_until_the_client_leaves(nominal):
    watcher, driver = RawClient(nominal), RawClient(nominal)
    assert watcher.call("subscribe")["result"]["subscribed"] is True
    assert driver.call("goto", {"station": 2})["result"]["outcome"] == "OK"
    events = []
    while not events or events[-1]["kind"] != "outcome":
        msg = watcher.recv()
        assert msg["method"] == "event" and "id" not in msg
        events.append(msg["params"])
    kinds = [e["kind"] for e in events]
    assert kinds[0] == "command" and events[0]["command"] == "goto"
    assert events[0]["source"] == "guide"
    assert "state" in kinds and "plan" in kinds
    assert events[-1]["reason"] == "reached" and events[-1]["message"] == "Here we are."
    assert all(e["cycle"] >= events[0]["cycle"] for e in events)
    watcher.close()  # a subscriber that leaves is forgotten; the server goes on
    assert RawClient(nominal).call("status")["result"]["busy"] is False


def test_the_project_client_yields_the_events_of_a_goto_from_another_client(nominal):
    from robias_console.guide.client import GuideClient

    with GuideClient(nominal, timeout_s=60) as watcher, GuideClient(nominal) as driver:
        events = watcher.events()  # subscribed when this returns
        answer = driver.goto(far_station(RawClient(nominal)))
        kinds = [next(events)["kind"]]
        while kinds[-1] != "outcome":
            kinds.append(next(events)["kind"])
    assert answer["outcome"] == "OK" and "command" in kinds and "plan" in kinds


def test_a_client_that_leaves_during_its_goto_leaves_the_server_and_the_navigation_on(paced):
    a = RawClient(paced)
    target = far_station(a)
    a.send("goto", {"station": target})
    b = RawClient(paced)
    b.wait_busy()
    a.sock.shutdown(socket.SHUT_RDWR)
    a.close()
    while (s := b.call("status")["result"])["busy"]:
        pass
    assert s["last_outcome"]["station"] == target and s["last_outcome"]["outcome"] == "OK"


# -- bad input ----------------------------------------------------------------------------
@pytest.mark.parametrize(("line", "code"), [
    (b"{not json\n", -32700),
    (b"\xff\xfe\n", -32700),
    (b"[]\n", -32600),
    (b'[{"jsonrpc":"2.0","id":1,"method":"status"}]\n', -32600),
    (b'"status"\n', -32600),
    (b'{"id":1,"method":"status"}\n', -32600),
    (b'{"jsonrpc":"1.0","id":1,"method":"status"}\n', -32600),
    (b'{"jsonrpc":"2.0","id":1,"method":7}\n', -32600),
    (b'{"jsonrpc":"2.0","id":{"a":1},"method":"status"}\n', -32600),
    (b'{"jsonrpc":"2.0","id":1,"method":"status","params":3}\n', -32600),
    (b'{"jsonrpc":"2.0","id":1,"method":"fly"}\n', -32601),
    (b'{"jsonrpc":"2.0","id":1,"method":"goto"}\n', -32602),
    (b'{"jsonrpc":"2.0","id":1,"method":"goto","params":{"station":"2"}}\n', -32602),
    (b'{"jsonrpc":"2.0","id":1,"method":"goto","params":{"station":true}}\n', -32602),
    (b'{"jsonrpc":"2.0","id":1,"method":"goto","params":[2, 3]}\n', -32602),
    (b'{"jsonrpc":"2.0","id":1,"method":"resume","params":{"proceed":"yes"}}\n', -32602),
    (b'{"jsonrpc":"2.0","id":1,"method":"status","params":{"verbose":true}}\n', -32602),
    (b"{" + b" " * 70000 + b"}\n", -32600),
])
def test_malformed_input_gets_its_error_and_the_server_goes_on(nominal, line, code):
    c = RawClient(nominal)
    c.send_bytes(line)
    reply = c.recv()
    assert reply["jsonrpc"] == "2.0" and reply["error"]["code"] == code
    assert reply["error"]["message"]
    assert c.call("status")["result"]["busy"] is False  # same connection, still served


def test_a_notification_is_carried_out_and_not_answered(nominal):
    c = RawClient(nominal)
    c.send_bytes(b'{"jsonrpc":"2.0","method":"stop"}\n')
    reply = c.call("status")  # the next line on the wire is the status answer
    assert reply["id"] == 1 and "result" in reply


def test_a_client_that_hangs_up_mid_line_does_not_end_the_server(nominal):
    c = RawClient(nominal)
    c.send_bytes(b'{"jsonrpc":"2.0","id":1,"meth')
    c.sock.shutdown(socket.SHUT_RDWR)
    c.close()
    assert RawClient(nominal).call("status")["result"]["busy"] is False


# -- the socket ---------------------------------------------------------------------------
def test_the_default_socket_is_0600_in_a_directory_only_its_owner_can_enter(tmp_path):
    runtime = tmp_path / "xdg"
    runtime.mkdir(mode=0o700)
    env = {"XDG_RUNTIME_DIR": str(runtime), "ROBIAS_GUIDE_SOCKET": ""}
    server = Served(None, env=env)
    path = runtime / "robias" / "guide.sock"
    try:
        server.wait_ready(path)
        assert stat.S_ISSOCK(os.lstat(path).st_mode)
        assert stat.S_IMODE(os.lstat(path).st_mode) == 0o600
        assert stat.S_IMODE(os.lstat(path.parent).st_mode) == 0o700
        assert os.lstat(path.parent).st_uid == os.getuid()
    finally:
        code, _err = server.close()
    assert code == 0 and not path.exists()  # SIGTERM ends it cleanly and removes the socket


def test_a_socket_directory_others_may_enter_is_refused_as_bad_usage(tmp_path, capsys):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o755)
    with pytest.raises(typer.Exit) as exc:
        bind_socket(shared / "guide.sock")  # what serve and console --listen do first
    assert exc.value.exit_code == 2
    assert "group or others may enter it" in capsys.readouterr().err
    assert not (shared / "guide.sock").exists()


def test_a_stale_socket_is_replaced(tmp_path):
    path = tmp_path / "run" / "guide.sock"
    path.parent.mkdir(mode=0o700)
    dead = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    dead.bind(str(path))
    dead.close()  # the file stays, nobody listens: what a killed server leaves
    server = Served(path).wait_ready()
    try:
        assert RawClient(path).call("status")["result"]["state"] == "ready"
    finally:
        server.close()


def test_a_live_socket_is_refused_with_the_serving_pid(nominal):
    pid = RawClient(nominal).call("status")["result"]["pid"]
    second = Served(nominal)
    second.proc.wait(timeout=60)
    code, err = second.close()
    assert code == 2 and f"already served by PID {pid}" in err
    assert RawClient(nominal).call("status")["result"]["pid"] == pid  # the first goes on


# -- robias guide ---------------------------------------------------------------------------
def test_robias_guide_tour_over_the_server_reaches_every_station(nominal):
    r = guide("tour", "2", "3", "4", "--json", socket_path=nominal)
    assert r.exit_code == 0, r.output
    legs = json.loads(r.stdout)
    assert [(leg["station"], leg["outcome"]) for leg in legs] == [(2, "OK"), (3, "OK"), (4, "OK")]


def test_robias_guide_tour_skip_says_the_visitor_message_and_exits_1(door_closed):
    r = guide("tour", "2", "3", "--on-error", "skip", socket_path=door_closed)
    assert r.exit_code == 1
    assert r.stdout.count('guide to the visitors: "Door closed, please open it"') == 2
    assert "tour: 0 of 2 station(s) reached" in r.stdout


def test_robias_guide_goto_exits_0_on_ok_and_status_reads_the_server(nominal):
    r = guide("goto", "2", socket_path=nominal)
    assert r.exit_code == 0 and 'GoTo(2): OK (reached) -- "Here we are."' in r.stdout
    s = guide("status", "--json", socket_path=nominal)
    assert s.exit_code == 0 and json.loads(s.stdout)["last_outcome"]["station"] == 2


def test_robias_guide_goto_exits_1_on_error(nominal):
    r = guide("goto", "99", socket_path=nominal)
    assert r.exit_code == 1 and "invalid target" in r.stdout


def test_robias_guide_goto_while_busy_exits_2_naming_the_running_target(paced):
    a, b = RawClient(paced), RawClient(paced)
    target = far_station(a)
    a.send("goto", {"station": target})
    b.wait_busy()
    r = guide("goto", "3", socket_path=paced)
    assert r.exit_code == 2 and "busy" in r.stderr and f"station {target}" in r.stderr
    assert a.recv_response()["result"]["outcome"] == "OK"


def test_robias_guide_with_no_server_exits_2_naming_the_socket(tmp_path):
    r = guide("status", socket_path=tmp_path / "none.sock")
    assert r.exit_code == 2 and "no guide server at" in r.stderr and "none.sock" in r.stderr
    assert r.exception is None or isinstance(r.exception, SystemExit)


def test_robias_guide_resume_rejects_a_word_it_does_not_know(tmp_path):
    r = guide("resume", "perhaps", socket_path=tmp_path / "none.sock")
    assert r.exit_code == 2 and "continue" in r.stderr and "abort" in r.stderr


# -- recording --------------------------------------------------------------------------------
def test_a_recorded_guided_tour_replays_with_check(tmp_path):
    path, rec = tmp_path / "run" / "guide.sock", tmp_path / "guided.mcap"
    server = Served(path, "--record", str(rec), "--map", str(HALL)).wait_ready()
    try:
        c, other = RawClient(path), RawClient(path)
        assert c.call("goto", {"station": 2})["result"]["outcome"] == "OK"
        assert c.call("goto", {"station": 99})["result"]["reason"] == "invalid target"
        c.send("goto", {"station": 4})
        other.wait_busy()
        assert other.call("stop")["result"]["stopped"] is True
        assert c.recv_response()["result"]["reason"] == "stopped by operator"
    finally:
        code, err = server.close()
    assert code == 0, err
    check = runner.invoke(app, ["replay", str(rec), "--check"])
    assert check.exit_code == 0, check.output
    commands = json.loads(runner.invoke(app, ["info", str(rec), "--json"]).stdout)["commands"]
    assert [(c["kind"], c["args"], c["source"]) for c in commands] == [
        ("goto", {"station": 2}, "guide"), ("goto", {"station": 99}, "guide"),
        ("goto", {"station": 4}, "guide"), ("stop", {}, "guide")]


def test_two_clients_at_once_are_each_answered(nominal):
    answers = []

    def ask():
        answers.append(RawClient(nominal).call("status")["result"]["busy"])

    threads = [threading.Thread(target=ask) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert answers == [False] * 8
