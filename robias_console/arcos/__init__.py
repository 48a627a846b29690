"""Driving a Pioneer over its own protocol (ARCOS; AMRISim and MobileSim speak it on TCP).

Modules: :mod:`~.packet` (framing, checksum), :mod:`~.commands` (client commands),
:mod:`~.sip` (decoding SIPs, laser and simulator status packets), :mod:`~.laser` (scans
from laser packets), :mod:`~.link` (TCP and serial links), :mod:`~.robot`
(:class:`ArcosRobot`, the simulator's interface for the session), :mod:`~.errors`,
:mod:`~.amrisim` (starting AMRISim for tests and figures). The protocol is described
in ``docs/arcos.md``.
"""

from robias_console.arcos.errors import AddressError, NoRobot, RobotError, RobotLost
from robias_console.arcos.link import parse_address
from robias_console.arcos.robot import ArcosRobot

__all__ = ["AddressError", "ArcosRobot", "NoRobot", "RobotError", "RobotLost", "parse_address"]
