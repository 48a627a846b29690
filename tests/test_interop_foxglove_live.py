"""Foxglove live: a session's channels over Foxglove's WebSocket protocol (Foxglove SDK).

A client written here with the ``websockets`` package speaks the protocol as Foxglove does
(subprotocol ``foxglove.sdk.v1``: ``serverInfo``, ``advertise``, ``subscribe``, binary
``messageData`` frames of opcode 1, subscription id, log time, payload) and decodes the
payloads with message classes built from the schemas the server advertised.
"""

from __future__ import annotations

import asyncio
import base64
import json
import struct
import time

import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from typer.testing import CliRunner
from websockets.asyncio.client import connect

from robias_console.cli import app
from robias_console.interop.address import optional_address, parse_address
from robias_console.interop.foxglove_live import LiveError, LiveStream, attach_live
from robias_console.recording import channels as ch
from robias_console.recording.writer import Recorder
from robias_console.session import Session

SUBPROTOCOL = "foxglove.sdk.v1"


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 30))


class Client:
    """A minimal Foxglove WebSocket client."""

    def __init__(self, ws):
        self.ws = ws
        self.channels: dict[str, dict] = {}
        self.subs: dict[int, str] = {}

    @classmethod
    async def open(cls, url: str) -> Client:
        c = cls(await connect(url, subprotocols=[SUBPROTOCOL]))
        info = json.loads(await c.ws.recv())
        assert info["op"] == "serverInfo"
        while not c.channels:
            msg = json.loads(await c.ws.recv())
            if msg["op"] == "advertise":
                c.channels = {ch_["topic"]: ch_ for ch_ in msg["channels"]}
        return c

    async def subscribe(self, *topics: str) -> None:
        subs = []
        for topic in topics:
            sid = len(self.subs) + 1
            self.subs[sid] = topic
            subs.append({"id": sid, "channelId": self.channels[topic]["id"]})
        await self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    async def messages(self, want: int) -> list[tuple[str, int, bytes]]:
        """The next ``want`` message-data frames as (topic, log time ns, payload)."""
        out = []
        while len(out) < want:
            frame = await self.ws.recv()
            if isinstance(frame, bytes) and frame[0] == 1:
                sid, log_time = struct.unpack_from("<IQ", frame, 1)
                out.append((self.subs[sid], log_time, frame[13:]))
        return out

    def decoder(self, topic: str):
        """A message class for ``topic`` built from the advertised FileDescriptorSet."""
        c = self.channels[topic]
        assert c["encoding"] == "protobuf" and c["schemaEncoding"] == "protobuf"
        fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(c["schema"]))
        pool = descriptor_pool.DescriptorPool()
        for f in fds.file:
            pool.Add(f)
        return message_factory.GetMessageClass(pool.FindMessageTypeByName(c["schemaName"]))


@pytest.fixture
def session():
    return Session()


@pytest.fixture
def live(session):
    stream = attach_live(session, "127.0.0.1:0")
    yield stream
    stream.close()


def test_live_advertises_the_recording_channels_with_the_same_schemas(live, session,
                                                                        tmp_path):
    async def advertised():
        c = await Client.open(live.url)
        await c.ws.close()
        return c.channels

    got = run(advertised())
    rec = Recorder(tmp_path / "r.mcap", session.meta)
    rec.close([])
    with open(tmp_path / "r.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    recorded = {c.topic: (c.message_encoding, summary.schemas[c.schema_id])
                for c in summary.channels.values()}
    assert set(got) == set(recorded) == set(ch.PROTOBUF_TOPICS) | set(ch.JSON_SCHEMAS)
    for topic, (encoding, schema) in recorded.items():
        c = got[topic]
        assert (c["encoding"], c["schemaName"]) == (encoding, schema.name)
        data = base64.b64decode(c["schema"]) if c["schemaEncoding"] == "protobuf" \
            else c["schema"].encode()
        if c["schemaEncoding"] == "protobuf":
            assert data == schema.data
        else:
            assert json.loads(data) == json.loads(schema.data)


def test_live_streams_laser_scans_and_pose_estimates_that_decode(live, session):
    async def scenario():
        c = await Client.open(live.url)
        await c.subscribe(ch.TOPIC_LASER, ch.TOPIC_ESTIMATE)
        await asyncio.sleep(0.2)  # the subscription reaches the server
        session.goto(2)
        recs = [session.step() for _ in range(6)]
        scans = sum(r.frame.laser is not None for r in recs)
        got = await c.messages(scans + len(recs))
        await c.ws.close()
        return c, recs, got

    c, recs, got = run(scenario())
    LaserScan, PoseInFrame = c.decoder(ch.TOPIC_LASER), c.decoder(ch.TOPIC_ESTIMATE)
    scans = [(t, LaserScan.FromString(p)) for topic, t, p in got if topic == ch.TOPIC_LASER]
    poses = [(t, PoseInFrame.FromString(p)) for topic, t, p in got if topic == ch.TOPIC_ESTIMATE]
    with_scan = [r for r in recs if r.frame.laser is not None]
    assert len(scans) == len(with_scan) > 0 and len(poses) == len(recs)
    for (t, scan), r in zip(scans, with_scan, strict=True):
        assert list(scan.ranges) == list(r.frame.laser.ranges)  # exact doubles
        assert scan.frame_id == ch.FRAME_BASE and t == round(r.frame.time * 1e9)
    for (_, pose), r in zip(poses, recs, strict=True):
        assert pose.frame_id == ch.FRAME_MAP
        assert (pose.pose.position.x, pose.pose.position.y) == (r.output.estimate.x,
                                                                r.output.estimate.y)


def test_live_sends_the_map_to_a_client_that_subscribes_later(live, session):
    for _ in range(3):
        session.step()

    async def late():
        c = await Client.open(live.url)
        await c.subscribe(ch.TOPIC_MAP)
        got = await c.messages(1)
        await c.ws.close()
        return c, got

    c, [(topic, t, payload)] = run(late())
    scene = c.decoder(ch.TOPIC_MAP).FromString(payload)
    assert topic == ch.TOPIC_MAP and t == 0
    walls = next(e for e in scene.entities if e.id == "walls")
    seen = session.world.laser_visible & session.world.sonar_visible
    assert len(walls.lines[0].points) == 2 * int(seen.sum())


def test_live_paced_at_real_time_takes_the_simulated_time(session):
    with LiveStream(session.world, session.waypoints, port=0, pace=1.0) as stream:
        session.add_listener(stream.write)
        t0 = time.monotonic()
        for _ in range(6):
            session.step()
        elapsed = time.monotonic() - t0
    assert elapsed >= 0.5 - 0.02  # cycles 0.1 .. 0.6 s of simulated time, the first at once


def test_live_on_a_busy_port_is_a_clear_error(live, session):
    with pytest.raises(LiveError, match=f"cannot serve Foxglove on 127.0.0.1:{live.port}"):
        LiveStream(session.world, session.waypoints, "127.0.0.1", live.port)


def test_goto_with_foxglove_says_where_to_connect():
    r = CliRunner().invoke(app, ["goto", "2", "--max-time", "1", "--foxglove=127.0.0.1:0"])
    assert "Foxglove live: ws://127.0.0.1:" in r.output and "(real time)" in r.output
    assert r.exit_code == 1  # a one-second GoTo does not arrive


def test_foxglove_with_a_bad_address_exits_2():
    r = CliRunner().invoke(app, ["goto", "2", "--foxglove", "localhost:http"])
    assert r.exit_code == 2
    assert "expected HOST:PORT" in r.output


def test_console_streams_its_session_live_while_it_runs(session):
    from robias_console.tui.app import ConsoleApp

    async def drive():
        with LiveStream(session.world, session.waypoints, port=0) as stream:
            session.add_listener(stream.write)
            c = await Client.open(stream.url)
            await c.subscribe(ch.TOPIC_ESTIMATE)
            await asyncio.sleep(0.2)
            app = ConsoleApp(session)
            async with app.run_test(size=(80, 24)) as pilot:
                got = await asyncio.wait_for(c.messages(3), 20)
                await pilot.press("q")
            await c.ws.close()
            return got, stream.cycles

    got, cycles = asyncio.run(drive())
    assert [topic for topic, _, _ in got] == [ch.TOPIC_ESTIMATE] * 3
    assert cycles >= 3 and session.cycle >= 3


@pytest.mark.parametrize(("argv", "want"), [
    (["goto", "2", "--foxglove"], ["goto", "2", "--foxglove=127.0.0.1:8765"]),
    (["tour", "--foxglove", "2", "3"], ["tour", "--foxglove=127.0.0.1:8765", "2", "3"]),
    (["console", "--foxglove", "--seed", "3"],
     ["console", "--foxglove=127.0.0.1:8765", "--seed", "3"]),
    (["goto", "2", "--foxglove", "0.0.0.0:9000"], ["goto", "2", "--foxglove", "0.0.0.0:9000"]),
    (["goto", "2", "--foxglove", ":9000"], ["goto", "2", "--foxglove", ":9000"]),
])
def test_foxglove_without_an_address_takes_the_default_one(argv, want):
    assert optional_address(argv) == want


@pytest.mark.parametrize(("text", "want"), [
    (None, ("127.0.0.1", 8765)), (":9000", ("127.0.0.1", 9000)), ("9001", ("127.0.0.1", 9001)),
    ("0.0.0.0:8765", ("0.0.0.0", 8765)), ("[::1]:8765", ("::1", 8765)),
    ("robot.local", ("robot.local", 8765)),
])
def test_foxglove_addresses_are_host_and_port(text, want):
    assert parse_address(text) == want


def test_foxglove_port_out_of_range_is_an_error():
    with pytest.raises(LiveError, match="port 0..65535"):
        parse_address("127.0.0.1:70000")
