"""``robias serve`` with the options the other headless commands have: ``--foxglove`` streams
the served session live, ``--robot`` drives a Pioneer (ARCOS) instead of our simulator."""

from __future__ import annotations

import asyncio
import socket
from pathlib import Path

from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.recording import channels as ch
from tests.guidehelpers import RawClient, Served
from tests.test_interop_foxglove_live import Client

HALL = Path(__file__).parent / "data" / "guide_hall"  # stations 2, 3, 4 in a row


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_serve_with_foxglove_streams_the_pose_of_a_goto_from_the_guide(tmp_path):
    port = _free_port()
    path = tmp_path / "guide.sock"
    server = Served(path, "--map", str(HALL), "--foxglove", f"127.0.0.1:{port}",
                    speed="1").wait_ready()
    try:
        async def watch():
            c = await Client.open(f"ws://127.0.0.1:{port}")
            await c.subscribe(ch.TOPIC_ESTIMATE)
            await asyncio.sleep(0.3)  # the subscription reaches the server
            guide = RawClient(path)
            guide.send("goto", {"station": 2})
            got = await asyncio.wait_for(c.messages(5), 30)
            guide.close()
            await c.ws.close()
            return c, got

        c, got = asyncio.run(watch())
    finally:
        server.close()
    PoseInFrame = c.decoder(ch.TOPIC_ESTIMATE)
    poses = [PoseInFrame.FromString(p) for topic, _t, p in got if topic == ch.TOPIC_ESTIMATE]
    assert len(poses) == 5 and all(p.frame_id == ch.FRAME_MAP for p in poses)


def test_serve_with_no_robot_at_the_address_exits_3(tmp_path):
    port = _free_port()
    r = CliRunner().invoke(app, ["serve", "--socket", str(tmp_path / "g.sock"),
                                 "--robot", f"tcp:127.0.0.1:{port}"])
    assert r.exit_code == 3
    assert f"no robot at tcp:127.0.0.1:{port}" in r.output
    assert not (tmp_path / "g.sock").exists()
