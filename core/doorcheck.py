"""The door check: is the expected opening there in the laser scan?

Before a door edge the navigator turns to face the door (:meth:`DoorCheck.heading_error`)
and decides from one scan taken after the turn (:meth:`DoorCheck.look`): the opening is
measured (the door is open, and where it is seen corrects the estimate along the wall,
:func:`shifted_along`), or enough beams through it stop short (the door is closed).

Examples
--------
>>> from core.interpoints import Door, Orientation
>>> check = DoorCheck(32, 33, DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0))
>>> round(math.degrees(check.heading_error(Pose(2.5, 1.8, 0.0))))    # the door is to the left
90
>>> scan = LaserScan(np.full(361, 0.9), 1.0, Pose(2.5, 1.8, np.pi / 2))  # a leaf 0.9 m ahead
>>> check.look(scan, 0.5, 1.0, lambda odometry: odometry, 1.0, 0.5)[0]
<DoorVerdict.CLOSED: 'closed'>
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from core.approach import turn_command
from core.doors import DoorGap
from core.frames import LASER_ANGLES, LaserScan, VelocityCommand
from core.geometry import Pose, wrap_angle
from core.interpoints import Orientation


def door_blocked_fraction(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, margin: float = 0.3, shrink: float = 0.15,
    max_range: float = 6.0,
) -> float | None:
    """Fraction of the beams through a door's opening that stop short of it.

    Parameters
    ----------
    ranges : ndarray
        Laser ranges (m) at ``core.frames.LASER_ANGLES``, ``inf`` for no return.
    pose : Pose
        The estimated pose at which the scan was taken (world frame).
    gap : DoorGap
        The door's opening; its outer ``shrink`` fraction on each side is ignored (the jambs).
    margin : float
        A beam is blocked when it ends before passing the door line by this much (m): an
        open door lets the beam through into the room behind it.
    max_range : float
        Beams that reach the opening only beyond this distance (m) are not counted.

    Returns
    -------
    float or None
        ``None`` when no beam passes through the opening within ``max_range`` (the door is not
        in view), else the blocked fraction in ``[0, 1]``.
    """
    t, through, _, _ = _through_gap(pose, gap, shrink, max_range)
    if not np.any(through):
        return None
    blocked = ranges[through] < t[through] + margin
    return float(np.count_nonzero(blocked)) / float(np.count_nonzero(through))


def door_shut(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, band: float = 0.15, shrink: float = 0.15,
    max_range: float = 3.5, min_beams: int = 8, fraction: float = 0.8, before: float = 0.3,
    incidence: float = math.radians(20.0),
) -> bool | None:
    """Whether the door leaf is seen shut in its gap: the beams through the opening end on
    the door's line.

    Unlike :func:`door_blocked_fraction` (anything short of the opening counts), a beam counts
    here only when its end point lies within ``band`` (m) of the door's centre line, as on a
    closed leaf; a person or a trolley in the doorway, whose front is before the line, is not
    a shut door. Watched while the robot drives a door edge, after the check said open.
    A robot within ``before`` (m) of the door line stands in the doorway (no door closes onto
    it, and the jambs beside it are on the line): not in view. So are beams that cross the
    line at less than ``incidence`` (rad): they graze the wall.

    Parameters
    ----------
    ranges : ndarray
        Laser ranges (m) at ``core.frames.LASER_ANGLES``, ``inf`` for no return.
    pose : Pose
        The estimated pose at which the scan was taken (world frame).
    gap : DoorGap
        The door's opening; its outer ``shrink`` fraction on each side is ignored (the jambs).
    max_range : float
        Only beams that reach the door line within this distance (m) are counted.
    min_beams : int
        Fewer beams through the opening than this: the door is not in view (``None``).
    fraction : float
        The door is shut when at least this fraction of those beams end on its line.

    Returns
    -------
    bool or None
        ``None`` when the door is not in view, else whether it is shut.

    Examples
    --------
    >>> from core.interpoints import Door, Orientation
    >>> gap = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
    >>> pose = Pose(2.5, 1.8, np.pi / 2)
    >>> with np.errstate(divide="ignore"):
    ...     leaf = 1.2 / np.sin(LASER_ANGLES + pose.theta)      # the line y = 3.0
    >>> door_shut(np.where(leaf > 0, leaf, np.inf), pose, gap)
    True
    >>> door_shut(np.where(leaf > 0, leaf - 0.4, np.inf), pose, gap)   # someone in the way
    False
    """
    horizontal = gap.door.orientation is Orientation.HORIZONTAL
    if abs(pose.y - gap.door.y if horizontal else pose.x - gap.door.x) < before:
        return None
    t, through, dx, dy = _through_gap(pose, gap, shrink, max_range)
    through &= np.abs(dy if horizontal else dx) >= math.sin(incidence)
    n = int(np.count_nonzero(through))
    if n < min_beams:
        return None
    r = ranges[through]
    ok = np.isfinite(r)
    ends = np.where(ok, pose.x + r * dx[through], np.nan), np.where(ok, pose.y + r * dy[through],
                                                                    np.nan)
    across = ends[1] - gap.door.y if horizontal else ends[0] - gap.door.x
    on_line = np.count_nonzero(np.abs(np.nan_to_num(across, nan=np.inf)) <= band)
    return bool(on_line >= fraction * n)


@dataclass(frozen=True, slots=True)
class Opening:
    """A door opening measured in a scan: its centre and width along the wall (m).

    ``offset`` is measured centre minus the map's centre: how far the pose estimate is off
    along the wall (the estimate sees the door shifted by ``offset``).
    """

    centre: float
    width: float
    offset: float


def measure_opening(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, band: float = 0.25, reach: float = 1.2,
    width_tol: float = 0.25,
) -> Opening | None:
    """Find the door's opening in a scan: the free interval of the wall line around the door.

    The scan points near the door's wall line (within ``band`` m across it, within ``reach`` m
    of the jambs along it) are projected on the wall; the widest interval without points that
    overlaps the map's gap is the opening. It is accepted when its width is within
    ``width_tol`` of the map's. ``None`` means no such opening: the door is closed (or
    blocked), or the wall is not in view on both sides.

    Examples
    --------
    >>> from core.interpoints import Door, Orientation
    >>> gap = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
    >>> ang = LASER_ANGLES + np.pi / 2
    >>> t = (3.0 - 1.8) / np.maximum(np.sin(ang), 1e-9)
    >>> x = 2.6 + t * np.cos(ang)          # the robot is really at x = 2.6, believes 2.5
    >>> r = np.where((x > 2.0) & (x < 3.0), np.inf, np.where(t > 0, t, np.inf))
    >>> o = measure_opening(r, Pose(2.5, 1.8, np.pi / 2), gap)
    >>> round(o.width, 1), round(o.offset, 2)
    (1.0, -0.1)
    """
    ang = LASER_ANGLES + pose.theta
    ok = np.isfinite(ranges)
    px = pose.x + ranges[ok] * np.cos(ang[ok])
    py = pose.y + ranges[ok] * np.sin(ang[ok])
    if gap.door.orientation is Orientation.HORIZONTAL:
        along, across, line = px, py, gap.door.y
    else:
        along, across, line = py, px, gap.door.x
    sel = (np.abs(across - line) <= band) & (along >= gap.a - reach) & (along <= gap.b + reach)
    s = np.sort(along[sel])
    left = s[s < 0.5 * (gap.a + gap.b)]
    right = s[s >= 0.5 * (gap.a + gap.b)]
    if left.size < 3 or right.size < 3:
        return None  # the wall is not seen on both sides of the door
    pts = np.concatenate(([gap.a - reach], s, [gap.b + reach]))
    widths = np.diff(pts)
    k = int(np.argmax(widths))
    lo, hi = pts[k], pts[k + 1]
    if hi < gap.a or lo > gap.b or abs((hi - lo) - gap.width) > width_tol:
        return None
    centre = 0.5 * float(lo + hi)
    return Opening(centre, float(hi - lo), centre - 0.5 * (gap.a + gap.b))


def shifted_along(pose: Pose, gap: DoorGap, offset: float) -> Pose:
    """``pose`` moved by ``-offset`` (m) along the wall of ``gap``'s door: the correction a
    measured :class:`Opening` gives.

    >>> from core.interpoints import Door, Orientation
    >>> gap = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
    >>> shifted_along(Pose(2.5, 1.8, 0.0), gap, -0.1).x
    2.6
    """
    if gap.door.orientation is Orientation.HORIZONTAL:
        return Pose(pose.x - offset, pose.y, pose.theta)
    return Pose(pose.x, pose.y - offset, pose.theta)


class DoorVerdict(Enum):
    """What a look at a door found."""

    WAITING = "waiting"          # no scan taken after the turn yet
    NO_SCAN = "no scan"          # none came in time: go on without a decision
    OPEN = "open"                # its opening is measured
    CLOSED = "closed"            # the beams through it stop short
    LOOKS_OPEN = "looks open"    # neither: not enough of it seen to call it closed


FACED = math.radians(4.0)
"""The robot faces the door when its centre is within this angle (rad) of the heading."""


@dataclass(frozen=True, slots=True)
class DoorCheck:
    """The door on the edge ``a`` -> ``b`` the navigator is checking; ``gap`` is None when
    the world has no gap at its DOOR centre (then there is nothing to check)."""

    a: int
    b: int
    gap: DoorGap | None

    def heading_error(self, pose: Pose) -> float:
        """How far (rad) the robot at ``pose`` must turn to face the door's centre."""
        cx, cy = self.gap.door.x, self.gap.door.y
        return wrap_angle(math.atan2(cy - pose.y, cx - pose.x) - pose.theta)

    def face(self, pose: Pose, turn_speed: float) -> VelocityCommand | None:
        """The turn towards the door, at most ``turn_speed`` (rad/s); None once it is faced."""
        err = self.heading_error(pose)
        return turn_command(err, turn_speed) if abs(err) > FACED else None

    def look(self, scan: LaserScan | None, since: float, time: float,
             estimate_at: Callable[[Pose], Pose], wait_s: float, blocked_fraction: float
             ) -> tuple[DoorVerdict, Opening | None, Pose | None]:
        """Decide from the first scan taken after ``since`` (s), waiting at most ``wait_s``:
        closed when at least ``blocked_fraction`` of the beams through the opening stop short
        of it. Returns the verdict, the opening measured and the estimate at the scan
        (``estimate_at`` maps the scan's odometry to it)."""
        if scan is None or scan.stamp <= since + 1e-9:
            verdict = DoorVerdict.NO_SCAN if time - since > wait_s else DoorVerdict.WAITING
            return verdict, None, None
        at_scan = estimate_at(scan.pose)
        opening = measure_opening(scan.ranges, at_scan, self.gap)
        if opening is not None:
            return DoorVerdict.OPEN, opening, at_scan
        fraction = door_blocked_fraction(scan.ranges, at_scan, self.gap)
        if fraction is not None and fraction >= blocked_fraction:
            return DoorVerdict.CLOSED, None, at_scan
        return DoorVerdict.LOOKS_OPEN, None, at_scan

    def event(self, verdict: DoorVerdict, opening: Opening | None) -> tuple[str, str, dict]:
        """The event (kind, text, data) that tells a verdict."""
        between = f"the door between {self.a} and {self.b}"
        if verdict is DoorVerdict.NO_SCAN:
            return "door", "no laser scan of the door: going on", {}
        if verdict is DoorVerdict.CLOSED:
            return "doorclosed", f"{between} is closed", {"door": [self.gap.door.x,
                                                                   self.gap.door.y]}
        if verdict is DoorVerdict.OPEN:
            return "dooropen", f"{between} is open ({opening.width:.2f} m wide)", {}
        return "dooropen", f"{between} looks open", {}


def _through_gap(pose: Pose, gap: DoorGap, shrink: float, max_range: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where each laser beam from ``pose`` crosses the door line of ``gap`` (its opening
    shrunk by ``shrink`` of its width at each end): the range ``t`` (m) to the line, which
    beams pass through the opening within ``max_range``, and the beams' directions."""
    (ax, ay), (bx, by) = gap.endpoints
    ax, ay, bx, by = (ax + (bx - ax) * shrink, ay + (by - ay) * shrink,
                      bx - (bx - ax) * shrink, by - (by - ay) * shrink)
    ang = LASER_ANGLES + pose.theta
    dx, dy = np.cos(ang), np.sin(ang)
    sx, sy = bx - ax, by - ay
    qx, qy = ax - pose.x, ay - pose.y
    den = dx * sy - dy * sx
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qx * sy - qy * sx) / den
        u = (qx * dy - qy * dx) / den
    through = (np.abs(den) > 1e-9) & (t > 0.05) & (t < max_range) & (u >= 0.0) & (u <= 1.0)
    return t, through, dx, dy
