"""What the console shows of one moment, distilled from cycle records (live or replayed).

:class:`ViewBuilder` turns the stream of :class:`~robias_console.record.CycleRecord` (live or
read back from a recording) into :class:`RobotView` values:
the robot's estimate and (in simulation) true pose, the last laser scan and sonar ranges as
world points, the navigator's state, plan and last localization fix, doors, obstacles, people.
Pure data in, pure data out; the widgets only draw it.

The readings are drawn where the robot *believes* they are: a scan taken at odometric pose
``P_s`` while the robot's odometry reads ``P_o`` and its estimate is ``E`` lands at
``E ∘ P_o⁻¹ ∘ P_s``. A scan that does not match the walls therefore shows a localization
error, as in the thesis (4.1.2.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from core.frames import LASER_ANGLES, SONAR_ANGLES_DEG, SONAR_RING, LaserScan
from core.geometry import Pose, wrap_angle
from core.truth import TrueObstacle, Truth
from robias_console.record import CycleRecord

SONAR_ANGLES = np.radians(np.array(SONAR_ANGLES_DEG, dtype=float))


def relative(a: Pose, b: Pose) -> tuple[float, float, float]:
    """``a⁻¹ ∘ b``: pose ``b`` expressed in the frame of pose ``a`` (m, m, rad).

    >>> [round(v, 6) for v in relative(Pose(1, 0, math.pi / 2), Pose(1, 2, math.pi / 2))]
    [2.0, 0.0, 0.0]
    """
    c, s = math.cos(a.theta), math.sin(a.theta)
    dx, dy = b.x - a.x, b.y - a.y
    return (c * dx + s * dy, -s * dx + c * dy, wrap_angle(b.theta - a.theta))


def scan_points(scan: LaserScan, odometry: Pose, estimate: Pose,
                angles: np.ndarray = LASER_ANGLES) -> np.ndarray:
    """The returns of ``scan`` as an ``(N, 2)`` array of world points (m), no-return beams dropped.

    >>> s = LaserScan(np.array([1.0, np.inf, 2.0]), 0.0, Pose(0, 0, 0))
    >>> scan_points(s, Pose(0, 0, 0), Pose(5, 5, 0), np.array([-np.pi / 2, 0, np.pi / 2])).round(6)
    array([[5., 4.],
           [5., 7.]])
    """
    r = np.asarray(scan.ranges, dtype=float)
    ok = np.isfinite(r)
    dx, dy, dth = relative(odometry, scan.pose)
    origin = estimate.compose(dx, dy, dth)
    a = origin.theta + np.asarray(angles, dtype=float)[ok]
    rr = r[ok]
    return np.column_stack((origin.x + rr * np.cos(a), origin.y + rr * np.sin(a)))


def sonar_points(ranges: np.ndarray, pose: Pose, ring_radius: float = 0.0) -> np.ndarray:
    """The sonar echoes as an ``(M, 2)`` array of world points (m); ``inf`` = no echo, dropped."""
    r = np.asarray(ranges, dtype=float)
    ok = np.isfinite(r)
    a = pose.theta + SONAR_ANGLES[: r.size][ok]
    rr = r[ok] + ring_radius
    return np.column_stack((pose.x + rr * np.cos(a), pose.y + rr * np.sin(a)))


def box_corners(pose: Pose, front: float, back: float, half_width: float) -> np.ndarray:
    """The ``(4, 2)`` world corners of a box around ``pose`` (``front``/``back`` along it)."""
    local = np.array([[front, half_width], [front, -half_width],
                      [-back, -half_width], [-back, half_width]])
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return np.column_stack((pose.x + c * local[:, 0] - s * local[:, 1],
                            pose.y + s * local[:, 0] + c * local[:, 1]))


@dataclass(frozen=True, eq=False)
class RobotView:
    """One moment as the console shows it (SI units). Compared by identity (it holds arrays)."""

    cycle: int = -1
    time: float = 0.0
    state: str = "ready"
    target: int | None = None
    waypoint: int | None = None
    sequence: tuple[int, ...] = ()
    estimate: Pose | None = None
    truth: Pose | None = None
    velocity: tuple[float, float] = (0.0, 0.0)
    laser_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    laser_ok: bool = True
    sonar_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    sonar_ok: bool = True
    fix: object | None = None             # core.events.LocalizationFix
    outcome: object | None = None         # core.events.Outcome of the last GoTo/Resume
    doors: dict = field(default_factory=dict)   # (x, y) -> open
    obstacles: tuple[TrueObstacle, ...] = ()
    people: tuple[tuple[float, float, float], ...] = ()
    bumped: bool = False

    @property
    def error(self) -> tuple[float, float] | None:
        """Distance (m) and heading difference (rad) of the estimate from the truth."""
        if self.estimate is None or self.truth is None:
            return None
        return (self.estimate.distance_to(self.truth),
                wrap_angle(self.estimate.theta - self.truth.theta))


def truth_fields(truth: Truth | None) -> tuple[Pose | None, dict, tuple[TrueObstacle, ...],
                                               tuple[tuple[float, float, float], ...]]:
    """``(pose, doors, obstacles, people)`` of the simulator's truth (live or replayed);
    nothing but empty values for a robot without one."""
    if truth is None:
        return None, {}, (), ()
    return truth.pose, dict(truth.doors), truth.obstacles, truth.people


def make_view(rec: CycleRecord, scan_rec: CycleRecord | None = None, fix=None,
              outcome=None) -> RobotView:
    """The view of record ``rec``; the laser comes from ``scan_rec`` (the last record with a
    scan, ``rec`` itself by default), ``fix``/``outcome`` are the last ones up to ``rec``."""
    frame, out = rec.frame, rec.output
    est = out.estimate
    scan_rec = scan_rec if scan_rec is not None else rec
    laser_xy = np.zeros((0, 2))
    if frame.laser_ok and scan_rec.frame.laser is not None:
        # the scan's pose is odometric; place it with the estimate of the record it came with
        laser_xy = scan_points(scan_rec.frame.laser, scan_rec.frame.odometry,
                               scan_rec.output.estimate)
    sonar = (sonar_points(frame.sonar, est, SONAR_RING) if frame.sonar is not None
             else np.zeros((0, 2)))
    pose, doors, obstacles, people = truth_fields(rec.truth)
    return RobotView(
        cycle=rec.cycle, time=frame.time,
        state=out.state.value,
        target=out.target, waypoint=out.waypoint, sequence=tuple(out.sequence),
        estimate=est, truth=pose, velocity=tuple(frame.velocity),
        laser_xy=laser_xy, laser_ok=frame.laser_ok, sonar_xy=sonar,
        sonar_ok=frame.sonar is not None,
        fix=out.fix if out.fix is not None else fix,
        outcome=out.outcome if out.outcome is not None else outcome,
        doors=doors, obstacles=obstacles, people=people, bumped=frame.bumped)


class ViewBuilder:
    """Folds cycle records into the current :class:`RobotView`, keeping the last scan, fix and
    outcome. Folding is cheap; the view itself is computed when asked for."""

    def __init__(self, start: Pose | None = None):
        self._rec = None
        self._scan_rec = None
        self._fix = None
        self._outcome = None
        self._view: RobotView | None = RobotView(estimate=start, truth=None)

    def update(self, rec: CycleRecord) -> None:
        """Fold one cycle record."""
        if rec.frame.laser is not None:
            self._scan_rec = rec
        if self._rec is not None:
            prev = self._rec.output
            self._fix = prev.fix if prev.fix is not None else self._fix
            self._outcome = prev.outcome if prev.outcome is not None else self._outcome
        self._rec = rec
        self._view = None

    @property
    def view(self) -> RobotView:
        if self._view is None:
            self._view = make_view(self._rec, self._scan_rec or self._rec, self._fix,
                                   self._outcome)
        return self._view
