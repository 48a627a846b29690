"""Decoding what a Pioneer sends: the standard SIP, the simulator's laser and status packets.

Data fields are little-endian. Robot units become SI through the robot's conversion factors
(:class:`Conversion`, from ARIA's parameter files); positions in a SIP are 16-bit and wrap
every 65.536 robot units, which :class:`Unwrapper` undoes.

Examples
--------
>>> import struct
>>> body = struct.pack("<hhhhhBHhHBB", 1000, -20, 1024, 300, 310, 130, 0x0101, 0, 1, 0, 0)
>>> sip = decode_sip(body + bytes(5) + struct.pack("<hBh", 130, 0, 50))
>>> sip.x, sip.y, sip.theta_units, sip.stall_left, sip.stall_right, sip.motors_on, sip.rotvel
(1000, -20, 1024, True, True, True, 5.0)
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

SIP_IDS = (0x32, 0x33)
LASER_ID = 0x60
SIMSTAT_ID = 0x62
CONFIG_ID = 0x20


class PacketError(ValueError):
    """A packet too short or malformed for its type."""


@dataclass(frozen=True, slots=True)
class Conversion:
    """Robot units to mm, radians and mm/s (the ``*ConvFactor`` of ARIA's ``params/*.p``)."""

    dist: float = 1.0        # mm per position unit
    angle: float = 0.001534  # rad per heading unit (2 pi / 4096)
    range: float = 1.0       # mm per sonar unit
    vel: float = 1.0         # mm/s per wheel velocity unit
    diff: float = 0.0056     # rad/s per mm/s of wheel speed difference


CONVERSIONS: dict[str, Conversion] = {
    # from AriaCoda params/<subclass>.p
    "peoplebot-sh": Conversion(1.0, 0.001534, 1.0, 1.0, 0.006),
    "p3dx-sh": Conversion(1.0, 0.001534, 1.0, 1.0, 0.0056),
    "p3dx-sh-nolaser": Conversion(1.0, 0.001534, 1.0, 1.0, 0.0056),
    "p2pb": Conversion(0.424, 0.001534, 0.268, 1.0, 0.0056),
    "p2de": Conversion(0.969, 0.001534, 0.268, 1.0, 0.0056),
}


def conversion_for(subclass: str) -> Conversion:
    """The conversion factors of a robot subclass (SYNC2's third string); ARCOS defaults
    (those of every ``*-sh`` model) for one we do not know."""
    return CONVERSIONS.get(subclass.strip().lower(), Conversion())


@dataclass(frozen=True, slots=True)
class Sip:
    """A standard server information packet, in robot units.

    ``x``, ``y`` wrap at 16 bits; ``theta_units`` is the heading in angle units; wheel
    velocities in velocity units; ``sonar`` the (index, range units) pairs in this packet;
    ``rotvel`` the controller's rotational velocity (deg/s) or ``None`` when not sent.
    """

    x: int
    y: int
    theta_units: int
    left_vel: int
    right_vel: int
    battery_dv: int
    stall_bumpers: int
    flags: int
    sonar: tuple[tuple[int, int], ...]
    rotvel: float | None

    @property
    def stall_left(self) -> bool:
        return bool(self.stall_bumpers & 0x0001)

    @property
    def stall_right(self) -> bool:
        return bool(self.stall_bumpers & 0x0100)

    @property
    def front_bumpers(self) -> int:
        """Bits 1..7 of the stall word: front bumper segments (bit 1 first)."""
        return (self.stall_bumpers >> 1) & 0x7F

    @property
    def rear_bumpers(self) -> int:
        """Bits 9..15: rear bumper segments."""
        return (self.stall_bumpers >> 9) & 0x7F

    @property
    def motors_on(self) -> bool:
        return bool(self.flags & 0x0001)


def decode_sip(data: bytes) -> Sip:
    """A SIP's data (after the ID byte). Raises :class:`PacketError` when too short."""
    try:
        x, y, th, lv, rv, batt, stall, _control, flags, _compass, n = \
            struct.unpack_from("<hhhhhBHhHBB", data, 0)
        off = 19
        sonar = []
        for _ in range(n):
            idx, rng = struct.unpack_from("<BH", data, off)
            sonar.append((idx, rng))
            off += 3
    except struct.error:
        raise PacketError(f"SIP too short ({len(data)} bytes)") from None
    rotvel = None
    off += 5 + 2 + 1  # gripper, analog port, analog, digin, digout; battery; charge state
    if len(data) >= off + 2:
        rotvel = struct.unpack_from("<h", data, off)[0] / 10.0
    return Sip(x, y, th, lv, rv, batt, stall, flags, tuple(sonar), rotvel)


@dataclass(frozen=True, slots=True)
class LaserPart:
    """Part of a simulated laser scan (packet 0x60): readings ``first..first+len-1`` of
    ``total``, ranges in mm, with the odometric pose (mm, mm, deg; 16-bit) they were taken at."""

    x: int
    y: int
    theta_deg: int
    total: int
    first: int
    ranges_mm: tuple[int, ...]


def decode_laser(data: bytes) -> LaserPart:
    try:
        x, y, th, total, first, n = struct.unpack_from("<hhhHHB", data, 0)
        ranges = struct.unpack_from(f"<{n}H", data, 11)
    except struct.error:
        raise PacketError(f"laser packet too short ({len(data)} bytes)") from None
    return LaserPart(x, y, th, total, first, ranges)


def _string(data: bytes, off: int) -> tuple[str, int]:
    end = data.find(b"\0", off)
    if end < 0:
        raise PacketError("string without its terminating NUL")
    return data[off:end].decode("latin-1"), end + 1


@dataclass(frozen=True, slots=True)
class SimStat:
    """The simulator's status packet (0x62): the robot's true pose (mm, mm, deg)."""

    x_mm: int
    y_mm: int
    theta_deg: int
    sim_interval_ms: int
    real_interval_ms: int


def decode_simstat(data: bytes) -> SimStat:
    try:
        _, off = _string(data, 0)
        _, off = _string(data, off)
        _flags, sim_int, real_int, _last, x, y, _z, th = struct.unpack_from("<IHHHiiii",
                                                                           data, off)
    except struct.error:
        raise PacketError(f"SIMSTAT packet too short ({len(data)} bytes)") from None
    return SimStat(x, y, th, sim_int, real_int)


def decode_identity(data: bytes) -> tuple[str, str, str]:
    """SYNC2's answer: the robot's name, class and subclass."""
    out = []
    off = 0
    for _ in range(3):
        if off >= len(data):
            out.append("")
            continue
        try:
            s, off = _string(data, off)
        except PacketError:
            s, off = data[off:].decode("latin-1"), len(data)
        out.append(s)
    return out[0], out[1], out[2]


class Unwrapper:
    """Turns a 16-bit wrapping counter into an unbounded one (the first value is kept).

    >>> u = Unwrapper()
    >>> [u(v) for v in (32000, 32767, -32768, -32000)]
    [32000, 32767, 32768, 33536]
    """

    def __init__(self) -> None:
        self._last: int | None = None
        self._value = 0

    def __call__(self, raw: int) -> int:
        if self._last is None:
            self._value = raw
        else:
            d = (raw - self._last + 0x8000) % 0x10000 - 0x8000
            self._value += d
        self._last = raw
        return self._value


def nearest_congruent(raw16: int, near: int) -> int:
    """The integer equal to ``raw16`` modulo 65536 nearest to ``near`` (a laser packet's
    16-bit pose, placed beside the unwrapped SIP pose).

    >>> nearest_congruent(-32000, 33000)
    33536
    """
    return near + ((raw16 - near + 0x8000) % 0x10000 - 0x8000)


def heading(theta_units: int, conv: Conversion) -> float:
    """Heading (rad, wrapped to [-pi, pi)) of a SIP's angle units."""
    a = theta_units * conv.angle
    return (a + math.pi) % (2 * math.pi) - math.pi
