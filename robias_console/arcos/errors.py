"""What can go wrong with a robot link."""

from __future__ import annotations


class RobotError(Exception):
    """A robot link problem; the message names the address and what happened."""


class AddressError(RobotError):
    """A ``--robot`` address that is not ``tcp:HOST:PORT`` or a serial device path."""


class NoRobot(RobotError):
    """Nothing answers at the address (refused, no device, no handshake in time)."""


class RobotLost(RobotError):
    """The link dropped or went silent while the robot was being driven."""
