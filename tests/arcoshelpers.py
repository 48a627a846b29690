"""A scripted Pioneer on the far end of a pseudo-terminal (or any file descriptor pair).

It answers the handshake as a controller does (SYNC0, SYNC1, SYNC2 with name, class and
subclass), starts sending SIPs every ``period`` seconds after OPEN, optionally laser
packets (0x60, 361 readings) and a SIMSTAT, drives its pose by the VEL/RVEL it receives,
records every command, and can drop the link (close its end) after a number of SIPs. As a
simulator it moves its robot on SIM_SET_POSE ``set_pose_after`` SIPs later (None: never), and
its laser then sees ``moved_wall_mm`` (None: the same wall).
"""

from __future__ import annotations

import math
import os
import select
import struct
import threading
import time

from robias_console.arcos import commands as cmd
from robias_console.arcos.packet import PacketReader, frame


def sip_bytes(x: int, y: int, th_units: int, lvel: int = 0, rvel: int = 0, stall: int = 0,
              motors: bool = True, sonar: tuple[tuple[int, int], ...] = (),
              rotvel_dd: int = 0) -> bytes:
    body = struct.pack("<hhhhhBHhHBB", x, y, th_units, lvel, rvel, 130, stall, 0,
                       1 if motors else 0, 0, len(sonar))
    for idx, r in sonar:
        body += struct.pack("<BH", idx, r)
    body += bytes(5) + struct.pack("<hBh", 130, 0, rotvel_dd)
    return frame(0x32, body)


def laser_bytes(x: int, y: int, th_deg: int, ranges: list[int]) -> bytes:
    out = b""
    for first in range(0, len(ranges), 32):
        part = ranges[first:first + 32]
        out += frame(0x60, struct.pack("<hhhHHB", x, y, th_deg, len(ranges), first, len(part))
                     + struct.pack(f"<{len(part)}H", *part))
    return out


def simstat_bytes(x: int, y: int, th_deg: int) -> bytes:
    return frame(0x62, b"\0\0" + struct.pack("<IHHHiiii", 0, 100, 100, 100, x, y, 0, th_deg)
                 + struct.pack("<iiii", 0, 0, 0, -1))


class ScriptedPioneer(threading.Thread):
    """The robot end of a link, on file descriptor ``fd`` (closed when it stops)."""

    def __init__(self, fd: int, *, name: str = "robias-test", subclass: str = "peoplebot-sh",
                 laser: bool = False, simstat: bool = False, drop_after_sips: int | None = None,
                 answer_sync: bool = True, period: float = 0.1, wall_mm: int = 3000,
                 sonar_mm: int = 2500, stall: bool = False, set_pose_after: int | None = 0,
                 moved_wall_mm: int | None = None):
        super().__init__(daemon=True)
        self.fd = fd
        self.name_, self.subclass = name, subclass
        self.laser, self.simstat = laser, simstat
        self.drop_after_sips = drop_after_sips
        self.answer_sync = answer_sync
        self.period = period
        self.wall_mm, self.sonar_mm, self.stall = wall_mm, sonar_mm, stall
        self.set_pose_after, self.moved_wall_mm = set_pose_after, moved_wall_mm
        self.moved: tuple[int, int, int, int, int, float] | None = None  # where it was moved
        # to (mm, mm, deg) and the odometry then (mm, mm, rad): the truth follows from there
        self._moving: tuple[int, tuple[int, int, int]] | None = None
        self.received: list[tuple[int, bytes]] = []
        self.sips_sent = 0
        self.opened = False
        self.dropped = threading.Event()
        self.x = self.y = 0.0          # mm, odometry
        self.th = 0.0                  # rad
        self.v = 0.0                   # mm/s
        self.w = 0.0                   # deg/s
        self._halt = threading.Event()

    def ids(self) -> list[int]:
        return [i for i, _ in self.received]

    def stop(self) -> None:
        self._halt.set()
        self.join(2.0)

    def _write(self, data: bytes) -> bool:
        try:
            os.write(self.fd, data)
            return True
        except OSError:
            return False

    def _command(self, pid: int, data: bytes) -> None:
        self.received.append((pid, data))
        if not self.opened:
            if pid in (0, 1) and self.answer_sync:
                self._write(frame(pid))
            elif pid == 2 and self.answer_sync:
                self._write(frame(2, b"%s\0Pioneer\0%s\0" % (self.name_.encode(),
                                                           self.subclass.encode())))
            if pid == cmd.OPEN:
                self.opened = True
            return
        if pid in (cmd.VEL, cmd.RVEL) and len(data) >= 3:
            t, mag = struct.unpack_from("<BH", data)
            val = -mag if t == cmd.NEGINT else mag
            if pid == cmd.VEL:
                self.v = float(val)
            else:
                self.w = float(val)
        elif pid == cmd.CLOSE:
            self.opened = False
            self.v = self.w = 0.0
        elif pid == cmd.SIM_SET_POSE and self.set_pose_after is not None and len(data) >= 13:
            self._moving = (self.set_pose_after, struct.unpack_from("<iii", data, 1))

    def run(self) -> None:
        reader = PacketReader()
        next_sip = time.monotonic()
        try:
            while not self._halt.is_set():
                ready, _, _ = select.select([self.fd], [], [], 0.01)
                if ready:
                    try:
                        data = os.read(self.fd, 4096)
                    except OSError:
                        return
                    if not data:
                        return
                    for p in reader.feed(data):
                        self._command(p.id, p.data)
                now = time.monotonic()
                if self.opened and now >= next_sip:
                    next_sip = now + self.period
                    if self.drop_after_sips is not None and \
                            self.sips_sent >= self.drop_after_sips:
                        self.dropped.set()
                        return
                    self._tick()
        finally:
            try:
                os.close(self.fd)
            except OSError:
                pass

    def _tick(self) -> None:
        dt = self.period
        self.th += math.radians(self.w) * dt
        self.x += self.v * dt * math.cos(self.th)
        self.y += self.v * dt * math.sin(self.th)
        xi, yi = int(round(self.x)), int(round(self.y))
        xw = (xi + 0x8000) % 0x10000 - 0x8000
        yw = (yi + 0x8000) % 0x10000 - 0x8000
        th_units = int(round(math.remainder(self.th, 2 * math.pi) / 0.001534))
        if self._moving is not None:
            left, pose = self._moving
            self._moving = (left - 1, pose) if left > 0 else None
            if left == 0:
                self.moved = (*pose, xi, yi, self.th)
                if self.moved_wall_mm is not None:
                    self.wall_mm = self.moved_wall_mm
        out = b""
        if self.simstat and self.moved is not None:
            mx, my, mth, ox, oy, oth = self.moved
            out += simstat_bytes(mx + xi - ox, my + yi - oy,
                                 mth + int(round(math.degrees(self.th - oth))))
        elif self.simstat:
            out += simstat_bytes(xi + 1000, yi + 2000, int(round(math.degrees(self.th))))
        sonar = tuple((i, self.sonar_mm) for i in range(24))
        stall = 0x0101 if self.stall else 0
        out += sip_bytes(xw, yw, th_units, int(self.v), int(self.v), stall, True, sonar[:8],
                         int(self.w * 10))
        out += sip_bytes(xw, yw, th_units, int(self.v), int(self.v), stall, True, sonar[8:],
                         int(self.w * 10))
        if self.laser:
            out += laser_bytes(xw, yw, int(round(math.degrees(self.th))),
                               [self.wall_mm] * 361)
        if self._write(out):
            self.sips_sent += 1
