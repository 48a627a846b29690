"""The interface between a robot (real or simulated) and the navigator.

The navigator knows the robot only through a :class:`SensorFrame` each 100 ms cycle and
answers with a :class:`VelocityCommand`. A real robot driver would implement the same.
All values are SI: metres, radians, seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from core.geometry import Pose

CYCLE_S = 0.1
"""Length of one control cycle in seconds."""

LASER_BEAMS = 361
LASER_MAX_RANGE = 8.0
LASER_ANGLES = np.linspace(-np.pi / 2, np.pi / 2, LASER_BEAMS)
"""Beam angles of the SICK LMS200 relative to the robot heading (rad), right to left."""

# PeopleBot sonar: two rows of 8 at the Pioneer front-ring angles, from left (+90) to right
# (-90): indices 0..7 the low row (about 0.2 m above the floor), 8..15 the high row (1.2 m).
SONAR_ANGLES_DEG = (90, 50, 30, 10, -10, -30, -50, -90) * 2
SONAR_COUNT = 16
SONAR_MIN_RANGE = 0.15
SONAR_MAX_RANGE = 5.0
SONAR_RING = 0.2
"""Radius (m) of the ring the transducers sit on, around the robot centre."""
SONAR_HALF_ANGLE = math.radians(15.0)
"""Half opening angle (rad) of one transducer's cone."""
SONAR_CONE_RAYS = 7
"""Rays a simulated cone is sampled by (the shortest return wins)."""
BUMPER_COUNT = 10  # 0..4 front (left to right), 5..9 rear (right to left)


@dataclass(frozen=True, slots=True)
class LaserScan:
    """One laser scan: ``ranges[i]`` metres along ``LASER_ANGLES[i]``; ``inf`` means no return.

    ``pose`` is the odometric pose at which the scan was taken (the laser is slow: a scan may
    be older than the frame carrying it) and ``stamp`` its simulated time in seconds.
    """

    ranges: np.ndarray
    stamp: float
    pose: Pose


@dataclass(frozen=True, slots=True)
class SensorFrame:
    """What the robot reports in one cycle.

    Attributes
    ----------
    cycle : int
        Cycle number, 0-based.
    time : float
        Simulated time in seconds at the end of the cycle: ``(cycle + 1) * CYCLE_S``.
    odometry : Pose
        Integrated wheel odometry; drifts without bound.
    velocity : tuple[float, float]
        Measured translational (m/s) and rotational (rad/s) velocity.
    laser : LaserScan | None
        A new scan when one completed this cycle, else ``None``.
    laser_ok : bool
        False when the laser has stopped answering (a missing sensor, not stale data).
    sonar : np.ndarray | None
        16 ranges in metres (``inf`` = no echo), or ``None`` when the sonar is missing.
    bumpers : tuple[bool, ...]
        10 bumper states, see ``BUMPER_COUNT``.
    """

    cycle: int
    time: float
    odometry: Pose
    velocity: tuple[float, float]
    laser: LaserScan | None
    laser_ok: bool
    sonar: np.ndarray | None
    bumpers: tuple[bool, ...] = field(default=(False,) * BUMPER_COUNT)

    @property
    def bumped(self) -> bool:
        return any(self.bumpers)

    @property
    def missing(self) -> str:
        """The sensor that is not answering: ``"laser"``, ``"sonar"`` or ``""`` (none)."""
        return "laser" if not self.laser_ok else "sonar" if self.sonar is None else ""


@dataclass(frozen=True, slots=True)
class VelocityCommand:
    """Translational ``v`` (m/s, forward positive) and rotational ``w`` (rad/s, CCW positive)."""

    v: float = 0.0
    w: float = 0.0


STOP = VelocityCommand(0.0, 0.0)
