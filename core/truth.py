"""What really happened in a simulated cycle, as plain data (never given to the navigator).

The simulator builds a :class:`Truth` after every step; the session puts it in the cycle
record, the recorder writes it, the reader gives it back and the console draws it. It lives
in ``core`` (which imports neither ``sim`` nor ``robias_console``) so that all of them can
share the one type without the console or the recording importing the simulator.
All values SI: metres, radians, seconds.

Examples
--------
>>> from core.geometry import Pose
>>> t = Truth(time=0.1, pose=Pose(1.0, 2.0, 0.0), bumpers=(False,) * 10, contacts=0,
...           doors={(1.8, 8.35): False}, door_boxes={(1.8, 8.35): (1.3, 8.3, 2.3, 8.4)},
...           obstacles=(TrueObstacle(1, "circle", (3.0, 2.0, 0.3), True, True, "post"),),
...           people=(), odometry=Pose(1.0, 2.0, 0.0))
>>> t.obstacles[0].contains(3.1, 2.1), t.doors[(1.8, 8.35)]
(True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core.geometry import Pose


@dataclass(frozen=True, slots=True)
class TrueObstacle:
    """An obstacle as placed: ``kind`` "box" ``(x1, y1, x2, y2)`` or "circle" ``(x, y, r)`` (m).

    ``laser`` and ``sonar`` say which sensors see it; ``id`` is the simulator's (for removing
    it again), ``name`` the scenario's or operator's label.
    """

    id: int
    kind: str
    geometry: tuple[float, ...]
    laser: bool
    sonar: bool
    name: str = ""

    def contains(self, x: float, y: float) -> bool:
        """Whether the point ``(x, y)`` (m) is inside the obstacle (its border included).

        >>> TrueObstacle(1, "box", (0.0, 0.0, 1.0, 1.0), True, True).contains(1.0, 0.5)
        True
        """
        g = self.geometry
        if self.kind == "box":
            return g[0] <= x <= g[2] and g[1] <= y <= g[3]
        return math.hypot(x - g[0], y - g[1]) <= g[2]


@dataclass(frozen=True, slots=True)
class Truth:
    """Ground truth after one simulator step.

    Attributes
    ----------
    time : float
        Simulated time (s).
    pose : Pose
        True robot pose (m, rad).
    bumpers : tuple[bool, ...]
        Bumpers pressed during the last step.
    contacts : int
        Number of collisions (contacts begun) since the start.
    doors : dict[tuple[float, float], bool]
        DOOR centre (m) -> open.
    door_boxes : dict[tuple[float, float], tuple[float, float, float, float]]
        DOOR centre (m) -> the gap box the door closes (m).
    obstacles : tuple[TrueObstacle, ...]
    people : tuple[tuple[float, float, float], ...]
        ``(x, y, r)`` of every person (m).
    odometry : Pose
        The odometric pose reported in the last frame.
    """

    time: float
    pose: Pose
    bumpers: tuple[bool, ...]
    contacts: int
    doors: dict[tuple[float, float], bool]
    door_boxes: dict[tuple[float, float], tuple[float, float, float, float]]
    obstacles: tuple[TrueObstacle, ...]
    people: tuple[tuple[float, float, float], ...]
    odometry: Pose
