"""Byte links to a robot: TCP (AMRISim, MobileSim, a serial-to-network bridge) and serial ports.

Addresses: ``tcp:HOST:PORT`` (e.g. ``tcp:127.0.0.1:8101``), or a serial device path with an
optional baud rate, ``/dev/ttyS0`` or ``/dev/ttyUSB0:115200`` (9600, 19200, 38400, 57600 or
115200; 9600 by default, the rate a Pioneer controller starts at).

Examples
--------
>>> parse_address("tcp:127.0.0.1:8101")
Address(kind='tcp', target='127.0.0.1', port=8101)
>>> parse_address("/dev/ttyUSB0:38400")
Address(kind='serial', target='/dev/ttyUSB0', port=38400)
"""

from __future__ import annotations

import select
import socket
from dataclasses import dataclass
from typing import Protocol

from robias_console.arcos.errors import AddressError, NoRobot, RobotLost

BAUD_RATES = (9600, 19200, 38400, 57600, 115200)
DEFAULT_BAUD = 9600


@dataclass(frozen=True, slots=True)
class Address:
    """``kind`` "tcp" (``target`` host, ``port``) or "serial" (``target`` path, ``port`` baud)."""

    kind: str
    target: str
    port: int

    def __str__(self) -> str:
        if self.kind == "tcp":
            return f"tcp:{self.target}:{self.port}"
        return f"{self.target}:{self.port}"


def parse_address(text: str) -> Address:
    """Parse a ``--robot`` address; :class:`AddressError` says what was expected."""
    t = text.strip()
    expected = "expected tcp:HOST:PORT or a serial device such as /dev/ttyS0[:BAUD]"
    if t.startswith("tcp:"):
        host, sep, port = t[4:].rpartition(":")
        if not sep or not host:
            raise AddressError(f"robot address {text!r}: {expected}")
        try:
            p = int(port)
        except ValueError:
            raise AddressError(f"robot address {text!r}: the port must be a number, "
                               f"not {port!r}") from None
        if not 1 <= p <= 65535:
            raise AddressError(f"robot address {text!r}: the port must be 1..65535")
        return Address("tcp", host.strip("[]"), p)
    if t.startswith("serial:"):
        t = t[7:]
    if t.startswith("/"):
        path, sep, baud = t.rpartition(":")
        if not sep:
            return Address("serial", t, DEFAULT_BAUD)
        try:
            b = int(baud)
        except ValueError:
            raise AddressError(f"robot address {text!r}: the baud rate must be a number, "
                               f"not {baud!r}") from None
        if b not in BAUD_RATES:
            raise AddressError(f"robot address {text!r}: baud rate {b} is not one of "
                               f"{', '.join(map(str, BAUD_RATES))}")
        return Address("serial", path, b)
    raise AddressError(f"robot address {text!r}: {expected}")


class Link(Protocol):
    """A bidirectional byte stream to the robot."""

    def read(self, timeout: float) -> bytes:
        """What arrived within ``timeout`` s (``b""`` if nothing); :class:`RobotLost` when
        the other end closed or the link failed."""

    def write(self, data: bytes) -> None:
        """Send ``data``; :class:`RobotLost` when the link failed."""

    def close(self) -> None: ...


class TcpLink:
    """A TCP connection (``connect_timeout`` s to connect)."""

    def __init__(self, address: Address, connect_timeout: float = 3.0):
        self.address = address
        try:
            self._sock = socket.create_connection((address.target, address.port),
                                                  timeout=connect_timeout)
        except TimeoutError:
            raise NoRobot(f"no robot at {address}: no answer within {connect_timeout:g} s"
                          ) from None
        except OSError as exc:
            raise NoRobot(f"no robot at {address}: {exc.strerror or exc}") from None
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock.setblocking(False)

    def read(self, timeout: float) -> bytes:
        try:
            ready, _, _ = select.select([self._sock], [], [], max(0.0, timeout))
            if not ready:
                return b""
            data = self._sock.recv(65536)
        except (OSError, ValueError) as exc:
            raise RobotLost(f"the link to {self.address} failed: {exc}") from None
        if not data:
            raise RobotLost(f"the robot at {self.address} closed the link")
        return data

    def write(self, data: bytes) -> None:
        try:
            self._sock.settimeout(1.0)
            self._sock.sendall(data)
            self._sock.setblocking(False)
        except (OSError, ValueError) as exc:
            raise RobotLost(f"the link to {self.address} failed: {exc}") from None

    def close(self) -> None:
        try:
            self._sock.close()
        except OSError:
            pass


class SerialLink:
    """A serial port at ``address.port`` baud, 8N1, through pyserial."""

    def __init__(self, address: Address):
        import serial  # pyserial

        self.address = address
        self._serial_error = serial.SerialException
        try:
            self._port = serial.Serial(address.target, address.port, timeout=0,
                                       write_timeout=1.0)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise NoRobot(f"no robot at {address}: {exc}") from None

    def read(self, timeout: float) -> bytes:
        try:
            ready, _, _ = select.select([self._port.fileno()], [], [], max(0.0, timeout))
            if not ready:
                return b""
            data = self._port.read(self._port.in_waiting or 1)
        except (self._serial_error, OSError, ValueError) as exc:
            raise RobotLost(f"the link to {self.address} failed: {exc}") from None
        if not data:  # readable but nothing: the other side hung up
            raise RobotLost(f"the serial link {self.address} was closed")
        return data

    def write(self, data: bytes) -> None:
        try:
            self._port.write(data)
        except (self._serial_error, OSError, ValueError) as exc:
            raise RobotLost(f"the link to {self.address} failed: {exc}") from None

    def close(self) -> None:
        try:
            self._port.close()
        except (self._serial_error, OSError):
            pass


def open_link(address: Address | str, connect_timeout: float = 3.0) -> Link:
    """Open the link an address names."""
    a = parse_address(address) if isinstance(address, str) else address
    if a.kind == "tcp":
        return TcpLink(a, connect_timeout)
    return SerialLink(a)
