"""Client commands of the Pioneer protocol (ARCOS, P2OS, and the MobileSim/AMRISim extras).

A command is a packet whose ID is the command number; an integer argument is a type byte
(``ARGINT`` 0x3B for a value >= 0, ``NEGINT`` 0x1B for a negative one) followed by the
absolute value as an unsigned 16-bit little-endian number. Velocities are mm/s and deg/s.

Examples
--------
>>> vel(-250)[3:7]
b'\\x0b\\x1b\\xfa\\x00'
>>> rvel(12)[3:7]
b'\\x15;\\x0c\\x00'
"""

from __future__ import annotations

import math
import struct

from robias_console.arcos.packet import frame

# command numbers
SYNC0, SYNC1, SYNC2 = 0, 1, 2
PULSE = 0
OPEN = 1
CLOSE = 2
ENABLE = 4
SETA = 5
SETV = 6
SETRV = 10
VEL = 11
RVEL = 21
SETRA = 23
SONAR = 28
STOP = 29
VEL2 = 32
ESTOP = 55
# MobileSim/AMRISim only
SIM_SET_POSE = 224
SIM_LRF_ENABLE = 230
SIM_STAT = 237

ARGINT = 0x3B
NEGINT = 0x1B
ARGSTR = 0x2B

INT_LIMIT = 0xFFFF


def _int_arg(value: int) -> bytes:
    v = int(value)
    if abs(v) > INT_LIMIT:
        raise ValueError(f"integer argument out of range (|v| <= {INT_LIMIT}): {v}")
    return struct.pack("<BH", NEGINT if v < 0 else ARGINT, abs(v))


def command(number: int) -> bytes:
    """A command without argument (PULSE, OPEN, CLOSE, SYNCn)."""
    return frame(number)


def command_int(number: int, value: int, *extra: int) -> bytes:
    """A command with one integer argument, then ``extra`` unsigned bytes (the simulator's
    laser commands take the laser's index after it)."""
    return frame(number, _int_arg(value) + bytes(extra))


def vel(mm_per_s: float) -> bytes:
    """VEL: translational velocity (mm/s, forward positive), rounded to a whole mm/s."""
    return command_int(VEL, round(mm_per_s))


def rvel(deg_per_s: float) -> bytes:
    """RVEL: rotational velocity (deg/s, counter-clockwise positive), whole degrees."""
    return command_int(RVEL, round(deg_per_s))


def velocity(v: float, w: float, max_v: float = 1.5, max_w: float = math.radians(300)) -> bytes:
    """VEL then RVEL for a command in SI (``v`` m/s, ``w`` rad/s), clipped to the limits.

    RVEL takes whole degrees per second; the rounding is the protocol's resolution.
    """
    v = max(-max_v, min(max_v, float(v)))
    w = max(-max_w, min(max_w, float(w)))
    return vel(v * 1000.0) + rvel(math.degrees(w))


def enable(on: bool = True) -> bytes:
    """ENABLE: motors on (1) or off (0)."""
    return command_int(ENABLE, 1 if on else 0)


def sonar(on: bool = True) -> bytes:
    return command_int(SONAR, 1 if on else 0)


def lrf_enable(on: bool = True, laser: int = 0) -> bytes:
    """SIM_LRF_ENABLE: the simulator sends laser packets (0x60) after every SIP."""
    return command_int(SIM_LRF_ENABLE, 1 if on else 0, laser)


def sim_set_pose(x_mm: int, y_mm: int, theta_deg: int) -> bytes:
    """SIM_SET_POSE: move the simulated robot to this true pose (odometry is not changed);
    a type byte, then three signed 32-bit little-endian integers (mm, mm, degrees)."""
    return frame(SIM_SET_POSE, bytes([ARGINT]) + struct.pack("<iii", int(x_mm), int(y_mm),
                                                             int(theta_deg)))


def sim_stat(mode: int = 2) -> bytes:
    """SIM_STAT: 1 asks for one simulator status packet (0x62), 2 for one every cycle."""
    return command_int(SIM_STAT, mode)
