"""The Pioneer protocol: framing, commands, SIP decoding, and a scripted Pioneer on a
pseudo-terminal pair (handshake, SIPs into sensor frames, a dropped link)."""

from __future__ import annotations

import math
import os
import socket
import struct
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core.frames import VelocityCommand
from core.geometry import Pose
from robias_console.arcos import ArcosRobot, NoRobot, RobotLost
from robias_console.arcos import commands as cmd
from robias_console.arcos.errors import AddressError
from robias_console.arcos.link import parse_address
from robias_console.arcos.packet import PacketReader, checksum, frame
from robias_console.arcos.sip import (
    PacketError,
    Unwrapper,
    decode_laser,
    decode_simstat,
    decode_sip,
)
from tests.arcoshelpers import ScriptedPioneer, sip_bytes


@pytest.fixture
def pty_pair():
    master, slave = os.openpty()
    path = os.ttyname(slave)
    yield master, path
    os.close(slave)


def pioneer(pty_pair, **kw) -> tuple[ScriptedPioneer, str]:
    master, path = pty_pair
    p = ScriptedPioneer(master, **kw)
    p.start()
    return p, path


# -- framing ----------------------------------------------------------------------------------

def test_checksum_sums_big_endian_pairs_and_xors_an_odd_byte():
    assert checksum(bytes([0x0B, 0x3B, 0x64, 0x00])) == (0x0B3B + 0x6400) & 0xFFFF
    assert checksum(bytes([0x01, 0x02, 0x03])) == 0x0102 ^ 0x03


def test_frame_puts_header_count_and_checksum_around_the_body():
    f = frame(cmd.VEL, bytes([cmd.ARGINT, 100, 0]))
    assert f[:2] == b"\xfa\xfb" and f[2] == len(f) - 3
    assert (f[-2] << 8 | f[-1]) == checksum(f[3:-2])


@given(st.lists(st.tuples(st.integers(0, 255), st.binary(max_size=40),
                          st.binary(max_size=6)), max_size=8))
def test_reader_recovers_every_packet_from_a_noisy_stream(items):
    stream = b"".join(noise.replace(b"\xfa", b"") + frame(pid, data)
                      for pid, data, noise in items)
    reader = PacketReader()
    got = []
    for i in range(0, len(stream), 7):  # packets split across reads
        got += [(p.id, p.data) for p in reader.feed(stream[i:i + 7])]
    assert got == [(pid, data) for pid, data, _ in items]


def test_reader_drops_a_packet_with_a_bad_checksum():
    bad = bytearray(frame(11, b";d\x00"))
    bad[-1] ^= 0xFF
    got = list(PacketReader().feed(bytes(bad) + frame(21, b";\x05\x00")))
    assert [(p.id, p.data) for p in got] == [(21, b";\x05\x00")]


def test_negative_integer_argument_is_negint_and_magnitude():
    assert cmd.vel(-300)[3:7] == bytes([cmd.VEL, cmd.NEGINT]) + struct.pack("<H", 300)
    assert cmd.rvel(15)[3:7] == bytes([cmd.RVEL, cmd.ARGINT]) + struct.pack("<H", 15)


def test_velocity_is_mm_per_s_and_whole_degrees_per_s():
    out = list(PacketReader().feed(cmd.velocity(0.25, math.radians(-10.4))))
    assert [(p.id, p.data) for p in out] == [(cmd.VEL, bytes([cmd.ARGINT, 250, 0])),
                                             (cmd.RVEL, bytes([cmd.NEGINT, 10, 0]))]


# -- decoding ---------------------------------------------------------------------------------

def test_sip_decodes_pose_velocities_stall_and_sonar():
    s = decode_sip(sip_bytes(-1200, 300, 2048, 100, 140, 0x0101, True,
                             ((0, 1500), (3, 700)), 55)[4:-2])
    assert (s.x, s.y, s.theta_units, s.left_vel, s.right_vel) == (-1200, 300, 2048, 100, 140)
    assert s.stall_left and s.stall_right and s.motors_on
    assert s.sonar == ((0, 1500), (3, 700)) and s.rotvel == 5.5


@given(st.integers(-32768, 32767), st.lists(st.integers(-20000, 20000), max_size=30))
def test_unwrapper_follows_a_16_bit_counter_through_any_number_of_wraps(start, steps):
    u = Unwrapper()
    true = start
    assert u(start) == start
    for d in steps:
        true += d
        assert u((true + 0x8000) % 0x10000 - 0x8000) == true


@given(st.binary(max_size=120))
def test_decoders_take_any_bytes_or_say_the_packet_is_malformed(data):
    for decode in (decode_sip, decode_laser, decode_simstat):
        try:
            decode(data)
        except PacketError as exc:
            assert "too short" in str(exc) or "NUL" in str(exc)


@pytest.mark.parametrize("text, expected", [
    ("tcp:127.0.0.1:8101", ("tcp", "127.0.0.1", 8101)),
    ("/dev/ttyS0", ("serial", "/dev/ttyS0", 9600)),
    ("/dev/ttyUSB0:115200", ("serial", "/dev/ttyUSB0", 115200)),
])
def test_addresses_parse(text, expected):
    a = parse_address(text)
    assert (a.kind, a.target, a.port) == expected


@pytest.mark.parametrize("text", ["localhost:8101", "tcp:host", "tcp:h:x", "/dev/ttyS0:1234"])
def test_bad_addresses_say_what_was_expected(text):
    with pytest.raises(AddressError, match="robot address"):
        parse_address(text)


# -- a scripted Pioneer on a pseudo-terminal ---------------------------------------------------

def test_handshake_syncs_opens_and_enables_the_motors(pty_pair):
    p, path = pioneer(pty_pair, name="PeopleBot", subclass="p2pb")
    robot = ArcosRobot(path, connect_timeout=3.0)
    try:
        assert (robot.name, robot.robot_class, robot.subclass) == ("PeopleBot", "Pioneer",
                                                                    "p2pb")
        assert robot.conv.dist == pytest.approx(0.424)  # p2pb's DistConvFactor
        ids = [i for k, i in enumerate(p.ids()) if k == 0 or p.ids()[k - 1] != i]
        assert ids[:4] == [0, 1, 2, cmd.OPEN]  # (a SYNC sent again on a slow machine: once)
        assert (cmd.ENABLE, bytes([cmd.ARGINT, 1, 0])) in p.received
        assert cmd.SIM_LRF_ENABLE not in ids  # a robot, not a simulator
    finally:
        robot.close()
        p.stop()


def test_sips_become_frames_in_the_map_frame_from_the_start_pose(pty_pair):
    p, path = pioneer(pty_pair, subclass="peoplebot-sh")
    robot = ArcosRobot(path, connect_timeout=3.0)
    try:
        robot.begin(Pose(21.6, 9.6, math.pi))
        f0 = robot.step(VelocityCommand(0.0, 0.0))
        assert f0.cycle == 0 and f0.time == pytest.approx(0.1)
        assert (f0.odometry.x, f0.odometry.y) == pytest.approx((21.6, 9.6))
        assert abs(abs(f0.odometry.theta) - math.pi) < 1e-3
        for _ in range(10):
            f = robot.step(VelocityCommand(0.3, 0.0))
        # driving forward at heading 180 degrees moves the map pose towards -x
        assert 21.6 - f.odometry.x > 0.15
        assert f.odometry.y == pytest.approx(9.6, abs=0.01)
        assert f.velocity[0] == pytest.approx(0.3, abs=0.01)
        assert f.sonar.shape == (16,) and np.allclose(f.sonar, 2.5)
        assert not f.laser_ok and f.laser is None  # no laser packets came
        assert robot.truth() is None               # a real robot: no truth
    finally:
        robot.close()
        p.stop()


def test_a_stall_while_driving_forward_is_the_middle_front_bumper(pty_pair):
    p, path = pioneer(pty_pair, stall=True)
    robot = ArcosRobot(path, connect_timeout=3.0)
    try:
        robot.begin(Pose(0, 0, 0))
        f = robot.step(VelocityCommand(0.2, 0.0))
        assert f.bumpers == (False, False, True) + (False,) * 7
    finally:
        robot.close()
        p.stop()


def test_simulator_laser_packets_become_a_361_beam_scan_and_simstat_the_truth(pty_pair):
    p, path = pioneer(pty_pair, name="AMRISim", laser=True, simstat=True, wall_mm=3000)
    robot = ArcosRobot(path, connect_timeout=3.0, laser_wait=2.0)
    try:
        assert {cmd.SIM_LRF_ENABLE, cmd.SIM_STAT} <= set(p.ids())
        assert robot.has_laser and robot.has_truth
        robot.begin(Pose(5.0, 5.0, 0.0))
        scans = [f.laser for f in (robot.step(VelocityCommand()) for _ in range(4))
                 if f.laser is not None]
        assert 1 <= len(scans) <= 2  # at most one scan per 0.2 s
        assert scans[0].ranges.shape == (361,) and np.allclose(scans[0].ranges, 3.0)
        t = robot.truth()
        assert (t.pose.x, t.pose.y) == pytest.approx((5.0, 5.0))  # moved by SIM_SET_POSE
    finally:
        robot.close()
        p.stop()


def test_a_simulator_that_moves_its_robot_late_is_waited_for_before_the_first_scan(pty_pair):
    # AMRISim on a loaded machine: SIM_SET_POSE takes effect some cycles late, and the start's
    # localization must not look for the map's walls in a scan taken where the robot was
    p, path = pioneer(pty_pair, name="AMRISim", laser=True, simstat=True, wall_mm=3000,
                      set_pose_after=6, moved_wall_mm=1500)
    robot = ArcosRobot(path, connect_timeout=3.0, laser_wait=2.0)
    try:
        robot.begin(Pose(21.6, 9.6, math.pi))
        t = robot.truth()
        assert (t.pose.x, t.pose.y) == pytest.approx((21.6, 9.6))     # it stands there now
        scans = [f.laser for f in (robot.step(VelocityCommand()) for _ in range(4))
                 if f.laser is not None]
        assert scans and all(np.allclose(s.ranges, 1.5) for s in scans)  # seen from there
    finally:
        robot.close()
        p.stop()


def test_close_stops_the_motors_disables_them_and_sends_close(pty_pair):
    p, path = pioneer(pty_pair)
    robot = ArcosRobot(path, connect_timeout=3.0)
    robot.begin(Pose(0, 0, 0))
    robot.step(VelocityCommand(0.4, 0.2))
    robot.close()
    time.sleep(0.3)
    p.stop()
    tail = p.received[-5:]
    assert tail[0] == (cmd.VEL, bytes([cmd.ARGINT, 0, 0]))
    assert tail[1] == (cmd.RVEL, bytes([cmd.ARGINT, 0, 0]))
    assert [i for i, _ in tail[2:]] == [cmd.STOP, cmd.ENABLE, cmd.CLOSE]


def test_a_dropped_link_is_robot_lost_within_a_second(pty_pair):
    p, path = pioneer(pty_pair, drop_after_sips=5)
    robot = ArcosRobot(path, connect_timeout=3.0, lost_after=1.0)
    robot.begin(Pose(0, 0, 0))
    t0 = None
    with pytest.raises(RobotLost, match="robot lost"):
        for _ in range(50):
            robot.step(VelocityCommand(0.2, 0.0))
            if p.dropped.is_set() and t0 is None:
                t0 = time.monotonic()
    assert p.dropped.is_set()
    assert t0 is None or time.monotonic() - t0 < 1.5
    p.stop()


def test_a_robot_that_does_not_answer_sync_is_no_robot_in_bounded_time(pty_pair):
    p, path = pioneer(pty_pair, answer_sync=False)
    t0 = time.monotonic()
    with pytest.raises(NoRobot, match="no answer to SYNC0"):
        ArcosRobot(path, connect_timeout=0.6)
    assert time.monotonic() - t0 < 2.0
    p.stop()


def test_nothing_listening_at_a_tcp_address_is_no_robot():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # a port nobody listens on
    with pytest.raises(NoRobot, match=f"no robot at tcp:127.0.0.1:{port}"):
        ArcosRobot(f"tcp:127.0.0.1:{port}", connect_timeout=1.0)
