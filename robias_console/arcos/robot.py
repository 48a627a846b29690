"""``ArcosRobot``: a Pioneer driven over its own protocol, behind the simulator's interface.

It does what :class:`sim.simulator.Simulator` does for the session -- ``step(command)``
returns a :class:`core.frames.SensorFrame` each 100 ms cycle, ``truth()`` what really
happened -- but the robot is a real controller (serial port) or AMRISim/MobileSim (TCP).

Connecting: SYNC0, SYNC1, SYNC2 (answered with the robot's name, class and subclass), OPEN,
ENABLE 1, SONAR 1; a simulator is also asked for laser packets (SIM_LRF_ENABLE; its
SICK's 181 readings over -90..+90 degrees) and for its status packet, with the robot's
true pose, every cycle (SIM_STAT 2). The robot sends a SIP every 100 ms;
:meth:`ArcosRobot.step` sends the velocity (VEL, RVEL; a PULSE keeps the watchdog quiet
while it does not change) and waits for the next SIP, which paces the session to the
robot's real time. Silence for ``lost_after`` seconds or a closed link is
:class:`~robias_console.arcos.errors.RobotLost`; :meth:`ArcosRobot.close` stops the motors
and sends CLOSE (whatever happened before).

Odometry is put in the map frame the navigator expects: the first SIP after
:meth:`ArcosRobot.begin` is the start pose it was given. Stalls (the simulator has no
bumpers) are reported as the middle front bumper when driving forward, the middle rear one
when backing. Against a real robot there is no truth: ``truth()`` is ``None``.

Example
-------
>>> robot = ArcosRobot("tcp:127.0.0.1:8101")          # doctest: +SKIP
>>> robot.begin(Pose(21.6, 9.6, math.pi))             # doctest: +SKIP
>>> frame = robot.step(VelocityCommand(0.2, 0.0))     # doctest: +SKIP
>>> robot.close()                                     # doctest: +SKIP
"""

from __future__ import annotations

import math
import time

import numpy as np

from core.frames import (
    BUMPER_COUNT,
    CYCLE_S,
    SONAR_COUNT,
    SONAR_MAX_RANGE,
    STOP,
    LaserScan,
    SensorFrame,
    VelocityCommand,
)
from core.geometry import Pose, compose, inverse, wrap_angle
from core.truth import Truth
from robias_console.arcos import commands as cmd
from robias_console.arcos.errors import NoRobot, RobotError, RobotLost
from robias_console.arcos.laser import ScanAssembler
from robias_console.arcos.link import Address, Link, open_link, parse_address
from robias_console.arcos.packet import Packet, PacketReader
from robias_console.arcos.sip import (
    LASER_ID,
    SIMSTAT_ID,
    SIP_IDS,
    Conversion,
    PacketError,
    SimStat,
    Unwrapper,
    conversion_for,
    decode_identity,
    decode_laser,
    decode_simstat,
    decode_sip,
    nearest_congruent,
)

SIMULATORS = ("AMRISim", "MobileSim")
"""SYNC2 names of simulators: they get the SIM_* commands (laser, true pose)."""

LASER_PERIOD_S = 0.2
"""A scan goes into the frame at most this often (the SICK's pace, as our simulator)."""

FRONT_MIDDLE, REAR_MIDDLE = 2, 7
RESEND_S = 1.0
"""A SYNC not answered within this is sent again (until the connect timeout)."""


class ArcosRobot:
    """A Pioneer over ARCOS; connects on construction.

    Parameters
    ----------
    address : str or Address
        ``tcp:HOST:PORT`` or a serial device (``/dev/ttyS0[:BAUD]``).
    connect_timeout : float
        Seconds for the handshake and the first SIP (and for TCP to connect).
    lost_after : float
        Seconds without a SIP that mean the robot is lost.
    laser_wait : float
        Seconds to wait, after connecting, for a first laser scan; without one the robot
        has no laser (``laser_ok`` False in every frame).
    link : Link, optional
        An open link to use instead of opening ``address`` (tests).

    Raises
    ------
    NoRobot
        Nothing at the address, or no handshake / SIP within ``connect_timeout``.
    """

    def __init__(self, address: str | Address, *, connect_timeout: float = 4.0,
                 lost_after: float = 1.0, laser_wait: float = 2.0, link: Link | None = None):
        self.address = parse_address(address) if isinstance(address, str) else address
        self.lost_after = float(lost_after)
        self._link = link if link is not None else open_link(self.address, connect_timeout)
        self._reader = PacketReader()
        self._closed = False
        self.name = self.robot_class = self.subclass = ""
        self.conv = Conversion()
        self.cycle = 0
        self._ux, self._uy = Unwrapper(), Unwrapper()
        self._raw: Pose | None = None          # robot odometry (m, rad), robot frame
        self._raw_mm: tuple[int, int] = (0, 0)  # unwrapped SIP position (robot units)
        self._origin: Pose | None = None       # map pose = origin (+) raw
        self._start: Pose | None = None
        self._sip = None
        self._sonar_mm: dict[int, int] = {}
        self._sonar_seen = False
        self._laser = ScanAssembler()
        self._last_scan_t: float | None = None
        self._scan_due = 0.0
        self._simstat: SimStat | None = None
        self._last_cmd: VelocityCommand | None = None
        self._since_sent = 0
        self._contacts = 0
        self._was_contact = False
        self._bumpers: tuple[bool, ...] = (False,) * BUMPER_COUNT
        self._odometry = Pose(0.0, 0.0, 0.0)
        try:
            self._handshake(connect_timeout)
            self._open(connect_timeout, laser_wait)
        except RobotLost as exc:
            self._link.close()
            raise NoRobot(f"no robot at {self.address}: {exc}") from None
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ connecting
    @property
    def simulated(self) -> bool:
        """True for AMRISim/MobileSim (laser packets and true pose over the link)."""
        return self.name in SIMULATORS

    @property
    def has_laser(self) -> bool:
        return self._laser.scans > 0

    @property
    def has_truth(self) -> bool:
        return self._simstat is not None

    def _packets(self, timeout: float) -> list[Packet]:
        return list(self._reader.feed(self._link.read(timeout)))

    def _handshake(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        seq = 0
        self._link.write(cmd.command(cmd.SYNC0))
        resend = time.monotonic() + RESEND_S
        while seq < 3:
            now = time.monotonic()
            if now >= deadline:
                raise NoRobot(f"no robot at {self.address}: no answer to SYNC{seq} within "
                              f"{timeout:g} s")
            if now >= resend:
                self._link.write(cmd.command(seq))
                resend = now + RESEND_S
            for p in self._packets(min(0.1, max(0.0, deadline - now))):
                if p.id in SIP_IDS and seq == 0:
                    # still connected from an earlier client: close that first, as ARIA does
                    self._link.write(cmd.command(cmd.CLOSE))
                    resend = time.monotonic() + RESEND_S
                elif p.id == seq:
                    if seq == 2:
                        self.name, self.robot_class, self.subclass = decode_identity(p.data)
                        self.conv = conversion_for(self.subclass)
                    seq += 1
                    if seq == 3:
                        break
                    self._link.write(cmd.command(seq))
                    resend = time.monotonic() + RESEND_S

    def _open(self, timeout: float, laser_wait: float) -> None:
        out = cmd.command(cmd.OPEN) + cmd.command(cmd.PULSE) + cmd.enable(True) + cmd.sonar(True)
        if self.simulated:
            # the simulated SICK keeps its 1 degree resolution (181 readings, spread onto our
            # 361 beams): changing it while AMRISim sends packets trips an assertion there
            out += cmd.lrf_enable(True) + cmd.sim_stat(2)
        self._link.write(out)
        deadline = time.monotonic() + timeout
        while self._sip is None:
            if time.monotonic() >= deadline:
                raise NoRobot(f"the robot at {self.address} ({self.name or 'unnamed'}) "
                              f"answered the handshake but sends no SIP within {timeout:g} s")
            self._handle(self._packets(0.1))
        if self.simulated:  # a simulator's laser and status packets follow the first SIPs
            deadline = time.monotonic() + laser_wait
            truth_deadline = deadline
            while time.monotonic() < min(deadline, truth_deadline) and \
                    not (self.has_laser and self.has_truth):
                self._handle(self._packets(0.1))
                if self.has_laser and truth_deadline == deadline:
                    truth_deadline = time.monotonic() + 0.5
        self._laser.take()  # a scan from before begin() belongs to no frame

    # ------------------------------------------------------------------ packets
    def _handle(self, packets: list[Packet]) -> bool:
        """Fold packets into the state; True when one was a SIP."""
        got_sip = False
        for p in packets:
            try:
                if p.id in SIP_IDS:
                    self._on_sip(decode_sip(p.data))
                    got_sip = True
                elif p.id == LASER_ID:
                    self._laser.add(decode_laser(p.data))
                    self._last_scan_t = time.monotonic()
                elif p.id == SIMSTAT_ID:
                    self._simstat = decode_simstat(p.data)
            except PacketError:
                continue  # a malformed packet is skipped like a bad checksum
        return got_sip

    def _on_sip(self, sip) -> None:
        self._sip = sip
        x, y = self._ux(sip.x), self._uy(sip.y)
        self._raw_mm = (x, y)
        th = wrap_angle(sip.theta_units * self.conv.angle)
        self._raw = Pose(x * self.conv.dist / 1000.0, y * self.conv.dist / 1000.0, th)
        for idx, rng in sip.sonar:
            self._sonar_mm[idx] = rng
            self._sonar_seen = True

    # ------------------------------------------------------------------ the cycle
    def begin(self, start: Pose) -> None:
        """Put odometry in the map frame: the robot's present pose is ``start``.

        A simulator is also told to put its robot there (SIM_SET_POSE): AMRISim at this
        commit starts the robot at the map's home with the home's heading in degrees taken
        as radians (180 becomes -126.8 degrees), and nothing in the protocol can tell
        a navigator so.
        """
        self._start = start
        self._origin = None
        if self.simulated:
            self._link.write(cmd.sim_set_pose(round(start.x * 1000), round(start.y * 1000),
                                              round(math.degrees(start.theta))))
            self._moved_to(start)

    def _moved_to(self, start: Pose, timeout: float = 2.0) -> None:
        """Wait (``timeout`` s at most) until the simulator's status says its robot stands at
        ``start``, then for one more whole scan, which is dropped: the scans before (and one
        begun before) were taken where the robot stood before it was moved, and the start's
        localization would look for the map's walls in them (on a loaded machine AMRISim
        moves its robot a few cycles late). A simulator that sends no status is not waited
        for."""
        if not self.has_truth:
            return
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            t = self.truth()
            if t is not None and t.pose.distance_to(start) < 0.05 and \
                    abs(wrap_angle(t.pose.theta - start.theta)) < math.radians(2.0):
                break
            self._handle(self._packets(0.05))
        self._laser.take()
        while time.monotonic() < deadline and self._laser.take() is None:
            self._handle(self._packets(0.05))

    def _to_map(self, raw: Pose) -> Pose:
        if self._origin is None:
            start = self._start if self._start is not None else raw
            self._origin = compose(start, inverse(raw))
        p = compose(self._origin, raw)
        return Pose(p.x, p.y, wrap_angle(p.theta))

    def _send(self, command: VelocityCommand) -> None:
        if command != self._last_cmd:
            self._link.write(cmd.velocity(command.v, command.w))
            self._last_cmd = command
            self._since_sent = 0
        else:
            self._since_sent += 1
            if self._since_sent >= 5:
                self._link.write(cmd.command(cmd.PULSE))
                self._since_sent = 0

    def _wait_sip(self) -> None:
        deadline = time.monotonic() + self.lost_after
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise RobotLost(f"robot lost: no data from {self.address} for "
                                f"{self.lost_after:g} s")
            try:
                packets = self._packets(left)
            except RobotLost as exc:
                raise RobotLost(f"robot lost: {exc}") from None
            if self._handle(packets):
                break
        # what is already waiting (the laser packets that follow a SIP, SIPs we are behind)
        while True:
            try:
                packets = self._packets(0.005)
            except RobotLost:
                break  # reported at the next cycle
            if not packets:
                break
            self._handle(packets)

    def step(self, command: VelocityCommand) -> SensorFrame:
        """Send ``command``, wait for the next SIP, return the frame (map frame, SI).

        Raises
        ------
        RobotLost
            The link closed or no SIP came within ``lost_after`` seconds; the motors are
            stopped (as far as the link still carries it) and the link closed.
        """
        if self._closed:
            raise RobotLost(f"robot lost: the link to {self.address} is closed")
        try:
            self._send(command)
            self._wait_sip()
        except RobotLost:
            self.close()
            raise
        cycle = self.cycle
        self.cycle += 1
        t = self.cycle * CYCLE_S
        sip = self._sip
        assert self._raw is not None and sip is not None
        odom = self._to_map(self._raw)
        self._odometry = odom
        v = (sip.left_vel + sip.right_vel) / 2.0 * self.conv.vel / 1000.0
        if sip.rotvel is not None:
            w = math.radians(sip.rotvel)
        else:
            w = (sip.right_vel - sip.left_vel) * self.conv.vel * self.conv.diff / 2.0
        scan = self._scan(t, odom)
        now = time.monotonic()
        laser_ok = self.has_laser and self._last_scan_t is not None and \
            now - self._last_scan_t < self.lost_after
        self._bumpers = self._bumpers_of(sip, command)
        contact = any(self._bumpers)
        if contact and not self._was_contact:
            self._contacts += 1
        self._was_contact = contact
        return SensorFrame(cycle=cycle, time=t, odometry=odom, velocity=(v, w), laser=scan,
                           laser_ok=laser_ok, sonar=self._sonar(), bumpers=self._bumpers)

    def _scan(self, t: float, odom: Pose) -> LaserScan | None:
        if t + 1e-9 < self._scan_due:
            return None
        done = self._laser.take()
        if done is None:
            return None
        self._scan_due = t + LASER_PERIOD_S
        # the packet's pose is the 16-bit odometry the scan was taken at: put it beside ours
        x = nearest_congruent(done.x, self._raw_mm[0])
        y = nearest_congruent(done.y, self._raw_mm[1])
        raw = Pose(x * self.conv.dist / 1000.0, y * self.conv.dist / 1000.0,
                   wrap_angle(math.radians(done.theta_deg)))
        pose = self._to_map(raw) if self._raw.distance_to(raw) < 1.0 else odom
        ranges = done.ranges
        ranges.setflags(write=False)
        return LaserScan(ranges=ranges, stamp=t, pose=pose)

    def _sonar(self) -> np.ndarray | None:
        if not self._sonar_seen:
            return None
        out = np.full(SONAR_COUNT, np.inf)
        high = 16 if any(i >= 16 for i in self._sonar_mm) else 0  # PeopleBot's upper ring
        for ours in range(8):
            for dst, src in ((ours, ours), (8 + ours, high + ours)):
                r = self._sonar_mm.get(src)
                if r is not None:
                    m = r * self.conv.range / 1000.0
                    out[dst] = m if 0.0 < m < SONAR_MAX_RANGE else np.inf
        out.setflags(write=False)
        return out

    @staticmethod
    def _bumpers_of(sip, command: VelocityCommand) -> tuple[bool, ...]:
        b = [False] * BUMPER_COUNT
        for i in range(5):
            b[i] = bool(sip.front_bumpers >> i & 1)
            b[5 + i] = bool(sip.rear_bumpers >> i & 1)
        if (sip.stall_left or sip.stall_right) and not any(b):
            b[REAR_MIDDLE if command.v < 0 else FRONT_MIDDLE] = True
        return tuple(b)

    def truth(self) -> Truth | None:
        """The simulator's true pose (its status packet) as a :class:`~sim.simulator.Truth`,
        or ``None`` against a real robot (there is no truth)."""
        s = self._simstat
        if s is None:
            return None
        pose = Pose(s.x_mm / 1000.0, s.y_mm / 1000.0, wrap_angle(math.radians(s.theta_deg)))
        return Truth(time=self.cycle * CYCLE_S, pose=pose, bumpers=self._bumpers,
                     contacts=self._contacts, doors={}, door_boxes={}, obstacles=(),
                     people=(), odometry=self._odometry)

    # ------------------------------------------------------------------ closing
    def close(self) -> None:
        """Stop the motors, disable them, send CLOSE and close the link (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            self._link.write(cmd.velocity(STOP.v, STOP.w) + cmd.command(cmd.STOP)
                             + cmd.enable(False) + cmd.command(cmd.CLOSE))
        except RobotError:
            pass
        self._link.close()

    def __enter__(self) -> ArcosRobot:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def describe(self) -> str:
        kind = "simulator" if self.simulated else "robot"
        return (f"{kind} {self.name or '?'} ({self.robot_class} {self.subclass}) at "
                f"{self.address}; laser {'yes' if self.has_laser else 'no'}, "
                f"true pose {'yes' if self.has_truth else 'no'}")
