"""The door check: is the expected opening there in the laser scan?

Before a door edge the navigator turns to face the door (:meth:`DoorCheck.heading_error`)
and decides from a scan taken after the turn (:meth:`DoorCheck.look`): the opening is
measured (the door is open, and where it is seen corrects the estimate along the wall,
:func:`shifted_along`), or the gap is filled in the wall's line (a leaf: the door is closed,
:func:`gap_view`), or something that is no leaf stands in the gap or before it -- someone in
the doorway, round and moving: the navigator waits and looks again (``OCCUPIED``).

Examples
--------
>>> from core.interpoints import Door, Orientation
>>> check = DoorCheck(32, 33, DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0))
>>> round(math.degrees(check.heading_error(Pose(2.5, 1.8, 0.0))))    # the door is to the left
90
>>> pose = Pose(2.5, 1.8, np.pi / 2)
>>> with np.errstate(divide="ignore"):
...     leaf = 1.2 / np.sin(LASER_ANGLES + pose.theta)               # the line y = 3.0
>>> scan = LaserScan(np.where(leaf > 0, leaf, np.inf), 1.0, pose)
>>> check.look(scan, 0.5, 1.0, lambda odometry: odometry, 1.0, 0.5)[0]
<DoorVerdict.CLOSED: 'closed'>
>>> someone = LaserScan(np.full(361, 0.9), 1.0, pose)    # a round body 0.3 m before the gap
>>> check.look(someone, 0.5, 1.0, lambda odometry: odometry, 1.0, 0.5)[0]
<DoorVerdict.OCCUPIED: 'occupied'>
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


@dataclass(frozen=True, slots=True)
class GapView:
    """What the laser beams through a door's opening show, counted in beams.

    ``beams`` pass through the (shrunk) opening within range; of them ``blocked`` end short of
    it (before the door's line plus the margin: something is there) and ``leaf`` end on one
    straight line along the wall's line across the gap (a door leaf, shut). A round body -- a
    person in the doorway or just before or behind it -- blocks beams but lies on no such
    line, and fills only part of the gap.
    """

    beams: int
    blocked: int
    leaf: int

    def shut(self, fraction: float = 0.8) -> bool:
        """The gap is filled in the wall's line: at least ``fraction`` of the beams end on a
        leaf."""
        return self.leaf >= fraction * self.beams

    def blocked_fraction(self) -> float:
        """Fraction of the beams through the opening that stop short of it."""
        return self.blocked / self.beams


def gap_view(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, margin: float = 0.3, shrink: float = 0.15,
    max_range: float = 6.0, band: float = 0.15, flat: float = 0.03, tilt: float = math.radians(10),
    incidence: float = 0.0,
) -> GapView | None:
    """Look through a door's opening: how many beams pass it, how many stop short, and how
    many end on a leaf in the wall's line.

    The leaf is a straight line fitted (least squares, once again on its inliers) to the end
    points within ``band`` (m) of the door's centre line -- the estimate may be off that much
    across the wall -- tilted at most ``tilt`` (rad) from the wall; a beam ends on it when its
    end point lies within ``flat`` (m) of it.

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
    incidence : float
        Beams that cross the door line at less than this angle (rad) graze the wall: not
        counted.

    Returns
    -------
    GapView or None
        ``None`` when no beam passes through the opening within ``max_range`` (the door is not
        in view).

    Examples
    --------
    >>> from core.interpoints import Door, Orientation
    >>> gap = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
    >>> pose = Pose(2.5, 1.8, np.pi / 2)
    >>> with np.errstate(divide="ignore"):
    ...     leaf = 1.2 / np.sin(LASER_ANGLES + pose.theta)      # the line y = 3.0
    >>> v = gap_view(np.where(leaf > 0, leaf, np.inf), pose, gap)
    >>> v.shut(), v.blocked_fraction()
    (True, 1.0)
    >>> v = gap_view(np.full(361, 1.0), pose, gap)             # round, 0.2 m before the gap
    >>> v.shut(), v.blocked_fraction()
    (False, 1.0)
    """
    horizontal = gap.door.orientation is Orientation.HORIZONTAL
    t, through, dx, dy = _through_gap(pose, gap, shrink, max_range)
    if incidence > 0.0:
        through &= np.abs(dy if horizontal else dx) >= math.sin(incidence)
    n = int(np.count_nonzero(through))
    if n == 0:
        return None
    r, t = ranges[through], t[through]
    blocked = int(np.count_nonzero(r < t + margin))
    ok = np.isfinite(r)
    ex, ey = pose.x + r[ok] * dx[through][ok], pose.y + r[ok] * dy[through][ok]
    along, across = (ex, ey - gap.door.y) if horizontal else (ey, ex - gap.door.x)
    return GapView(n, blocked, _on_leaf(along, across, band, flat, tilt))


def blocked_ends(ranges: np.ndarray, pose: Pose, gap: DoorGap, *, margin: float = 0.3,
                 shrink: float = 0.15, max_range: float = 6.0) -> np.ndarray:
    """Where ``(K, 2)`` (m, world) the beams through the opening that stop short of it end:
    what stands in the doorway or before it, seen from ``pose``.

    >>> from core.interpoints import Door, Orientation
    >>> gap = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
    >>> xy = blocked_ends(np.full(361, 1.0), Pose(2.5, 1.8, np.pi / 2), gap)
    >>> len(xy) > 0, bool(np.all(np.hypot(xy[:, 0] - 2.5, xy[:, 1] - 1.8) < 1.0 + 1e-9))
    (True, True)
    """
    t, through, dx, dy = _through_gap(pose, gap, shrink, max_range)
    hit = through & (ranges < t + margin)
    r = ranges[hit]
    return np.column_stack((pose.x + r * dx[hit], pose.y + r * dy[hit]))


def _on_leaf(along: np.ndarray, across: np.ndarray, band: float, flat: float,
             tilt: float) -> int:
    """How many end points (``along``, ``across`` the door's line, m) lie within ``flat`` of
    one straight line near the door line (within ``band``) and along it (within ``tilt``)."""
    near = np.abs(across) <= band
    for _ in range(2):  # fit, then fit again on the inliers of the first fit
        if np.count_nonzero(near) < 3:
            return 0
        a, c = along[near], across[near]
        am = a.mean()
        var = float(((a - am) ** 2).sum())
        slope = float(((a - am) * (c - c.mean())).sum()) / var if var > 1e-12 else 0.0
        if abs(slope) > math.tan(tilt):
            return 0
        near = np.abs(across - (c.mean() + slope * (along - am))) <= flat
    return int(np.count_nonzero(near))


def door_blocked_fraction(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, margin: float = 0.3, shrink: float = 0.15,
    max_range: float = 6.0,
) -> float | None:
    """Fraction of the beams through a door's opening that stop short of it (a leaf or
    anything else: :func:`gap_view`); ``None`` when the door is not in view.

    >>> from core.interpoints import Door, Orientation
    >>> gap = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
    >>> door_blocked_fraction(np.full(361, np.inf), Pose(2.5, 1.8, np.pi / 2), gap)
    0.0
    """
    view = gap_view(ranges, pose, gap, margin=margin, shrink=shrink, max_range=max_range)
    return None if view is None else view.blocked_fraction()


def door_shut(
    ranges: np.ndarray, pose: Pose, gap: DoorGap, *, band: float = 0.15, shrink: float = 0.15,
    max_range: float = 3.5, min_beams: int = 8, fraction: float = 0.8, before: float = 0.3,
    incidence: float = math.radians(20.0),
) -> bool | None:
    """Whether the door leaf is seen shut in its gap: the beams through the opening end on
    one straight line in the door's line (:func:`gap_view`).

    Unlike :func:`door_blocked_fraction` (anything short of the opening counts), a beam counts
    here only when it ends on the leaf; a person or a trolley in the doorway, whose front is
    before the line and round, is not a shut door. Watched while the robot drives a door edge,
    after the check said open.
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
    band : float
        The leaf is looked for within this (m) of the door's centre line.
    max_range : float
        Only beams that reach the door line within this distance (m) are counted.
    min_beams : int
        Fewer beams through the opening than this: the door is not in view (``None``).
    fraction : float
        The door is shut when at least this fraction of those beams end on its leaf.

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
    view = gap_view(ranges, pose, gap, shrink=shrink, max_range=max_range, band=band,
                    incidence=incidence)
    if view is None or view.beams < min_beams:
        return None
    return view.shut(fraction)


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
    width_tol: float = 0.25, through: float = 0.8, past: float = 0.1,
) -> Opening | None:
    """Find the door's opening in a scan: the free interval of the wall line around the door.

    The scan points near the door's wall line (within ``band`` m across it, within ``reach`` m
    of the jambs along it) are projected on the wall; the widest interval without points that
    overlaps the map's gap is the opening. It is accepted when its width is within
    ``width_tol`` of the map's and the beams that cross the wall line in its inner part (its
    outer 15 % on each side left out) pass the line, at least ``through`` of them by ``past``
    (m) or more: an opening lets the beams through, the shadow of someone standing before a
    closed door has no points either but stops them. ``None`` means no such opening: the door
    is closed (or blocked), or the wall is not in view on both sides.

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
    c, sn = np.cos(ang), np.sin(ang)
    d_along, d_across = (c, sn) if gap.door.orientation is Orientation.HORIZONTAL else (sn, c)
    p_along, p_across = (pose.x, pose.y) if gap.door.orientation is Orientation.HORIZONTAL \
        else (pose.y, pose.x)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (line - p_across) / d_across
    cross = p_along + t * d_along
    inner = 0.15 * (hi - lo)
    sel = (t > 0.05) & (cross > lo + inner) & (cross < hi - inner)
    n = int(np.count_nonzero(sel))
    if n < 3 or np.count_nonzero(ranges[sel] > t[sel] + past) < through * n:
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
    CLOSED = "closed"            # the gap is filled in the wall's line: a leaf
    OCCUPIED = "occupied"        # the beams through it stop short, on no leaf: someone in it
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
        open when the opening is measured; closed when the gap is filled in the wall's line
        (:meth:`GapView.shut`); occupied when at least ``blocked_fraction`` of the beams
        through the opening stop short of it on no leaf (someone stands in the doorway or just
        before it). Returns the verdict, the opening measured and the estimate at the scan
        (``estimate_at`` maps the scan's odometry to it)."""
        if scan is None or scan.stamp <= since + 1e-9:
            verdict = DoorVerdict.NO_SCAN if time - since > wait_s else DoorVerdict.WAITING
            return verdict, None, None
        at_scan = estimate_at(scan.pose)
        opening = measure_opening(scan.ranges, at_scan, self.gap)
        if opening is not None:
            return DoorVerdict.OPEN, opening, at_scan
        view = gap_view(scan.ranges, at_scan, self.gap)
        if view is not None and view.shut():
            return DoorVerdict.CLOSED, None, at_scan
        if view is not None and view.blocked_fraction() >= blocked_fraction:
            return DoorVerdict.OCCUPIED, None, at_scan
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
        if verdict is DoorVerdict.OCCUPIED:
            return "doorway", f"something (no door leaf) is in {between}", {}
        return "dooropen", f"{between} looks open", {}

    def doorway_event(self, someone: bool, wait_s: float) -> tuple[str, str, dict]:
        """The event (kind, text, data) of a wait for what stands in the doorway: ``someone``
        when what came there moved (mover cells), ``wait_s`` the wait's bound (s)."""
        who = "someone is" if someone else "something (no door leaf) is"
        return ("doorway", f"{who} in the doorway between {self.a} and {self.b} or before it: "
                f"waiting up to {wait_s:.0f} s, then looking again",
                {"someone": someone, "wait_s": round(wait_s, 1)})

    def stays_event(self, waited_s: float) -> tuple[str, str, dict]:
        """The event when the doorway is still taken (on no leaf) after ``waited_s`` (s): the
        robot goes on and the leg's usual checkers (rules a, c) decide about what stays."""
        return ("doorway", f"the doorway between {self.a} and {self.b} is still taken after "
                f"{waited_s:.1f} s (no door leaf): going on", {"waited_s": round(waited_s, 1)})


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
