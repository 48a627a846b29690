"""What can go wrong with a robot link."""

from __future__ import annotations


class RobotError(Exception):
    """A robot link problem; the message names the address and what happened."""


class AddressError(RobotError):
    """A ``--robot`` address that is not ``tcp:HOST:PORT`` or a serial device path."""


class NoRobot(RobotError):
    """Nothing answers at the address (refused, no device, no handshake in time)."""


class RobotLost(RobotError):
    """The link dropped or went silent while the robot was being driven.

    >>> str(RobotLost("the serial link /dev/ttyS0 was closed"))
    'robot lost: the serial link /dev/ttyS0 was closed'
    """

    def __init__(self, message: str) -> None:
        # one wording wherever the link fails (reading, writing, closing): what the operator
        # and the tour guide are told is "robot lost", then what happened
        if not message.startswith("robot lost"):
            message = f"robot lost: {message}"
        super().__init__(message)
