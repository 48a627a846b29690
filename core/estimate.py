"""The pose estimate and every fix that corrects it (thesis 3.4.3).

The estimate is the odometry composed with a correction transform: ``estimate = correction ⊕
odometry``. A localization fix replaces the correction, it never moves the robot. Fixes come
from

- the feature of a waypoint (corner, corridor or wall, :func:`core.localization.localize`),
  asked for with :meth:`Estimate.request` and taken from the next laser scan;
- whatever the map offers in view once the robot has driven ``relocalize_every_m`` (or turned
  ``relocalize_every_deg``) since the last fix (:func:`core.localization.localize_any`);
- a door gap in a corridor wall seen ahead while driving by (the one feature that fixes the
  position along a corridor), and the opening measured in a door check.

The estimate keeps its own uncertainty (:mod:`core.uncertainty`): a bound per axis that the
odometry error model grows with every step driven or turned and a fix shrinks in the
components it determines (it starts at ``start_uncertainty_m``/``start_uncertainty_deg``).
Every fix is gated by it: one that would move the estimate by more than the bound (plus
``fix_tolerance_m``/``fix_tolerance_deg``) is a wrong match -- a flat obstacle taken for the
wall, another corner -- and is rejected with a ``badfix`` event. A door opening is taken
as far off as the bound along its wall allows: a start pose off along the corridor is found
at the first door or corner.

Units: metres, radians, seconds.

Examples
--------
>>> from core.geometry import Pose
>>> from core.world import parse_world
>>> from core.localgrid import LocalGrid
>>> from core.navconfig import NavConfig
>>> world = parse_world("width 6000\\nheight 6000\\n0 0 6000 0")
>>> est = Estimate(world, NavConfig(), LocalGrid(world), lambda kind, text, **data: None)
>>> est.correction = Pose(0.1, 0.0, 0.0)         # a fix found the robot 10 cm further on
>>> est.at(Pose(2.0, 1.0, 0.0)).x
2.1
"""

from __future__ import annotations

import math
from collections.abc import Callable

from core.doorcheck import measure_opening, shifted_along
from core.doors import DoorGap
from core.events import LocalizationFix
from core.frames import SensorFrame
from core.geometry import IDENTITY, Pose, compose, inverse, wrap_angle
from core.interpoints import Orientation, Point, Waypoints
from core.localgrid import LocalGrid
from core.localization import LocalizationResult, localize, localize_any
from core.navconfig import NavConfig
from core.uncertainty import OdometryErrorModel, Uncertainty
from core.world import World

Emit = Callable[..., None]
"""``emit(kind, text, **data)``: how the estimate reports an event."""


class Estimate:
    """The pose estimate of the navigator, its pending localization and its fixes.

    Parameters
    ----------
    world : World
    config : NavConfig
        ``localization``, the outer gates ``fix_gate_m``/``fix_gate_deg``, the uncertainty's
        ``odometry_*``, ``start_uncertainty_*``, ``fix_accuracy_*`` and ``fix_tolerance_*``,
        ``scan_wait_s`` and ``relocalize_every_m``.
    grid : LocalGrid
        Its sensor memory is cleared when a fix moves the estimate by more than 3 cm.
    emit : callable
        ``emit(kind, text, **data)`` reports an event (``fix``, ``nofix``, ``badfix``).
        A fix rejected as a wrong match has ``uncertainty`` in its data: the bound, ``[x mm,
        y mm, theta deg]``.

    Attributes
    ----------
    pending : Point | None
        The point whose feature the next usable scan is to find.
    fix : LocalizationFix | None
        The fix taken in the current cycle.
    localized_once : bool
        Whether any fix was taken yet (the start pose is known).
    uncertainty : Uncertainty
        How far off the estimate can be, per axis (m, m, rad).
    """

    def __init__(self, world: World, config: NavConfig, grid: LocalGrid, emit: Emit) -> None:
        self.world = world
        self.config = config
        self.grid = grid
        self._emit = emit
        self.correction = IDENTITY
        self.odometry = IDENTITY
        self._pose_of = (None, None, IDENTITY)   # (correction, odometry, their composition)
        self._at_of = (None, None, IDENTITY)     # the same, of the last other odometry
        self.started = False
        self.localized_once = False
        self.since_fix_m = 0.0            # driven since the last fix (m)
        self.since_fix_rad = 0.0          # turned since the last fix (rad)
        self.pending: Point | None = None
        self.requested_at = 0.0
        self.fix: LocalizationFix | None = None
        self._cycle = 0
        self._time = 0.0
        self.waypoints: Waypoints | None = None
        self._gaps: dict[tuple[float, float], DoorGap] = {}
        self._doors_passed: set[tuple[float, float]] = set()
        self.model = OdometryErrorModel(config.odometry_scale_error,
                                        math.radians(config.odometry_drift_deg_per_m))
        self.uncertainty = Uncertainty(
            config.start_uncertainty_m, config.start_uncertainty_m,
            math.radians(config.start_uncertainty_deg))
        self._accuracy = Uncertainty(config.fix_accuracy_m, config.fix_accuracy_m,
                                     math.radians(config.fix_accuracy_deg))
        self._tolerance = Uncertainty(config.fix_tolerance_m, config.fix_tolerance_m,
                                      math.radians(config.fix_tolerance_deg))

    def load(self, waypoints: Waypoints, gaps: dict[tuple[int, int], DoorGap]) -> None:
        """Use these waypoints (corners, points) and door gaps (by edge, as
        :func:`core.doors.door_gaps`)."""
        self.waypoints = waypoints
        self._gaps = {(round(g.door.x, 3), round(g.door.y, 3)): g for g in gaps.values()}
        self._doors_passed = set()

    @property
    def pose(self) -> Pose:
        # asked for several times a cycle: composed again only when either part was replaced
        # (poses are frozen, so the same two objects give the same pose)
        c, o = self.correction, self.odometry
        key = self._pose_of
        if key[0] is c and key[1] is o:
            return key[2]
        pose = compose(c, o)
        self._pose_of = (c, o, pose)
        return pose

    def at(self, odometry: Pose) -> Pose:
        """The estimate at the time the odometry read ``odometry``."""
        # asked for the scan's pose several times a cycle: as :attr:`pose`, composed again
        # only when either part was replaced
        c = self.correction
        key = self._at_of
        if key[0] is c and key[1] is odometry:
            return key[2]
        if odometry is self.odometry:
            return self.pose
        pose = compose(c, odometry)
        self._at_of = (c, odometry, pose)
        return pose

    def begin(self, frame: SensorFrame) -> bool:
        """A new cycle; True on the very first frame, whose odometry is the start pose."""
        self._cycle, self._time = frame.cycle, frame.time
        self.fix = None
        first = not self.started
        if first:
            self.odometry = frame.odometry
            self.started = True
        self.since_fix_m += frame.odometry.distance_to(self.odometry)
        self.since_fix_rad += abs(wrap_angle(frame.odometry.theta - self.odometry.theta))
        self._grow(self.odometry, frame.odometry)
        self.odometry = frame.odometry
        return first

    def _grow(self, p0: Pose, p1: Pose) -> None:
        """Widen the uncertainty by the odometry's step from ``p0`` to ``p1``."""
        dth = wrap_angle(p1.theta - p0.theta)
        mid = p0.theta + 0.5 * dth
        ds = (p1.x - p0.x) * math.cos(mid) + (p1.y - p0.y) * math.sin(mid)
        # the estimate's heading is the odometry's plus the correction's rotation
        self.uncertainty = self.uncertainty.grown(ds, dth, mid + self.correction.theta,
                                                  self.model)

    # ------------------------------------------------------------------ at a waypoint
    def request(self, point: Point) -> None:
        """Localize with ``point``'s feature from the next scan (nothing when localization is
        off or the point has no localization info)."""
        if not self.config.localization or point.localization is None:
            return
        self.pending = point
        self.requested_at = self._time

    def take(self, frame: SensorFrame) -> None:
        """Try the pending localization with this frame's scan; it ends (with a fix, a
        rejected or a missing one) unless there is no new scan yet and ``scan_wait_s`` has not
        passed."""
        point = self.pending
        scan = frame.laser
        if scan is None or scan.stamp <= self.requested_at:
            if self._time - self.requested_at > self.config.scan_wait_s:
                self._emit("nofix", f"no laser scan to localize at {point.number}")
                self.pending = None
            return
        estimate = self.at(scan.pose)
        result = localize(scan.ranges, estimate, point, self.waypoints.corners)
        if result is None:
            self._emit("nofix", f"no {point.localization.kind.value.lower()} found at "
                       f"{point.number}: going on without a fix", point=point.number)
        else:
            corrected = result.pose
            dist = estimate.distance_to(corrected)
            dth = math.degrees(abs(wrap_angle(corrected.theta - estimate.theta)))
            if result.rejected or dist > self.config.fix_gate_m or \
                    dth > self.config.fix_gate_deg:
                self._emit("badfix", f"localization at {point.number} rejected: it would "
                           f"correct {dist:.2f} m, {dth:.0f} deg", point=point.number)
            elif self.consistent(estimate, corrected, result.fixed, point, result.method):
                self.apply(corrected, scan.pose, point, result.method, result.fixed)
        self.pending = None

    def refusal(self, before: Pose, corrected: Pose, fixed: tuple[str, ...]) -> str:
        """Why moving the estimate from ``before`` to ``corrected`` in the components
        ``fixed`` is more than its uncertainty allows (empty when it is not)."""
        correction = (corrected.x - before.x, corrected.y - before.y,
                      wrap_angle(corrected.theta - before.theta))
        return self.uncertainty.refuses(fixed, correction, self._tolerance)

    def consistent(self, before: Pose, corrected: Pose, fixed: tuple[str, ...], point: Point,
                   method: str) -> bool:
        """Whether the fix ``before -> corrected`` agrees with the estimate's uncertainty; a
        fix that does not is a wrong match, rejected with a ``badfix`` event."""
        why = self.refusal(before, corrected, fixed)
        if why:
            self._emit("badfix", f"localization at {point.number} by {method} rejected as a "
                       f"wrong match: it would move {why}", point=point.number, method=method,
                       uncertainty=self.uncertainty.as_list())
        return not why

    def apply(self, corrected: Pose, odometry_at_scan: Pose, point: Point, method: str,
              fixed: tuple[str, ...] = ("x", "y", "theta")) -> None:
        """Take a fix: the robot was at ``corrected`` when the odometry read
        ``odometry_at_scan``; ``point`` and ``method`` name it in the event; ``fixed`` are the
        components it determines (their uncertainty becomes ``fix_accuracy_*``)."""
        before = self.at(odometry_at_scan)
        self.correction = compose(corrected, inverse(odometry_at_scan))
        self.fix = LocalizationFix(self._cycle, point.number, method, before, corrected)
        self.localized_once = True
        self.since_fix_m = self.since_fix_rad = 0.0
        self.uncertainty = self.uncertainty.after_fix(fixed, self._accuracy)
        if before.distance_to(corrected) > 0.03:
            self.grid.clear_sensors()  # what was seen before was placed with the old estimate
        moved = before.distance_to(corrected)
        turned = math.degrees(abs(wrap_angle(corrected.theta - before.theta)))
        self._emit("fix", f"localized at {point.number} by {method}: corrected "
                   f"{moved:.3f} m, {turned:.1f} deg", point=point.number, method=method,
                   moved_m=round(moved, 4), turned_deg=round(turned, 2))

    def door_fix(self, at_scan: Pose, odometry_at_scan: Pose, gap: DoorGap, offset: float,
                 point: Point, method: str = "door", fixed: tuple[str, ...] = ()) -> bool:
        """Correct along the wall of ``gap`` by a door opening measured ``offset`` (m) off,
        when the uncertainty allows it (else a ``badfix`` event); ``at_scan`` may already be
        corrected in the components ``fixed`` (a wall seen with the door). True when taken."""
        fixed = tuple(dict.fromkeys(fixed + (_along(gap),)))
        corrected = shifted_along(at_scan, gap, offset)
        if not self.consistent(self.at(odometry_at_scan), corrected, fixed, point, method):
            return False
        self.apply(corrected, odometry_at_scan, point, method, fixed)
        return True

    # ------------------------------------------------------------------ on the way
    def on_the_way(self, frame: SensorFrame, last_point: int) -> None:
        """While following (no localization pending): a door gap passed by, else -- after
        ``relocalize_every_m`` of driving -- whatever the map offers in view. Fixes are named
        after ``last_point``, the point reached last."""
        if frame.laser is None or self.pending is not None or not self.config.localization:
            return
        self._passing_door_fix(frame, last_point)
        if self._relocalize_due():
            self._fix_on_the_way(frame, last_point)

    def _relocalize_due(self) -> bool:
        """Whether the estimate has driven ``relocalize_every_m`` or turned
        ``relocalize_every_deg`` since the last fix (or try): the odometry errs in a turn on
        the spot as in a drive, and a heading a few degrees off rotates every laser return it
        places -- a passage beside a box looks narrower than it is."""
        cfg = self.config
        return self.since_fix_m >= cfg.relocalize_every_m or \
            self.since_fix_rad >= math.radians(cfg.relocalize_every_deg)

    def _fix_on_the_way(self, frame: SensorFrame, last_point: int) -> None:
        """Localize between waypoints with a corner, corridor or wall in view: detours and
        long legs must not let the estimate drift."""
        scan = frame.laser
        at_scan = self.at(scan.pose)
        result = localize_any(scan.ranges, at_scan, self.waypoints.corners, self.world,
                              accept=self._agrees)
        self.since_fix_m = self.since_fix_rad = 0.0  # tried: wait another stretch whatever came
        if result is None or result.rejected:
            return
        point = self.waypoints.points[last_point]
        if self.consistent(at_scan, result.pose, result.fixed, point, result.method):
            self.apply(result.pose, scan.pose, point, result.method, result.fixed)

    def _agrees(self, result: LocalizationResult) -> bool:
        """Whether a fix found anywhere is within the uncertainty (``localize_any`` then
        takes it, else goes on to the next feature in view)."""
        return not self.refusal(result.estimate, result.pose, result.fixed)

    def _passing_door_fix(self, frame: SensorFrame, last_point: int) -> None:
        """Fix the coordinate along a wall from a door opening seen ahead while driving by.

        A door gap is taken once as the robot approaches it (1..2.5 m ahead, 0.5..2 m aside).
        """
        scan = frame.laser
        at_scan = self.at(scan.pose)
        for key, gap in self._gaps.items():
            door = gap.door
            horizontal = door.orientation is Orientation.HORIZONTAL
            along = (door.x - at_scan.x) if horizontal else (door.y - at_scan.y)
            across = abs(door.y - at_scan.y) if horizontal else abs(door.x - at_scan.x)
            heading = math.cos(at_scan.theta) if horizontal else math.sin(at_scan.theta)
            if key in self._doors_passed:
                if abs(along) > 5.0:
                    self._doors_passed.discard(key)
                continue
            if not (1.0 <= abs(along) <= 2.5 and 0.5 <= across <= 2.0 and
                    along * heading > 0.0 and abs(heading) > 0.9):
                continue
            # heading errors shift far wall points along the wall: fix heading first
            method, fixed = "door", ()
            first = localize_any(scan.ranges, at_scan, self.waypoints.corners, self.world,
                                 accept=self._agrees)
            if first is not None and not first.rejected and \
                    first.method != "corner" and self._agrees(first):
                at_scan, method, fixed = first.pose, f"{first.method}+door", first.fixed
            opening = measure_opening(scan.ranges, at_scan, gap, width_tol=0.15)
            if opening is None:
                continue
            self._doors_passed.add(key)   # taken or rejected: once per door
            self.door_fix(at_scan, scan.pose, gap, opening.offset,
                          self.waypoints.points[last_point], method, fixed)
            return


def _along(gap: DoorGap) -> str:
    """The pose component a door opening fixes: the coordinate along its wall."""
    return "x" if gap.door.orientation is Orientation.HORIZONTAL else "y"
