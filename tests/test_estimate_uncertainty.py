"""The estimate's own uncertainty (core/uncertainty.py, core/estimate.py): grown by driving and
turning after the odometry error model, shrunk by fixes, and the gate of every fix."""

from __future__ import annotations

import math

import numpy as np

from core.doors import DoorGap
from core.estimate import Estimate
from core.frames import LASER_ANGLES, LaserScan, SensorFrame
from core.geometry import Pose
from core.interpoints import (
    Door,
    Localization,
    LocalizationKind,
    Orientation,
    Point,
    parse_interpoints,
)
from core.localgrid import LocalGrid
from core.localization import localize_any
from core.navconfig import NavConfig
from core.uncertainty import OdometryErrorModel, Uncertainty
from core.world import parse_world

WORLD = parse_world("width 10000\nheight 6000\n0 0 10000 0\n0 3000 10000 3000")
WALL_POINT = Point(32, 5.0, 2.0, 0.0,
                   Localization(LocalizationKind.WALL, Orientation.HORIZONTAL, coord=3.0))


def _estimate():
    events: list[tuple[str, str]] = []
    est = Estimate(WORLD, NavConfig(), LocalGrid(WORLD),
                   lambda kind, text, **data: events.append((kind, text)))
    return est, events


def _frame(cycle: int, odometry: Pose, laser: LaserScan | None = None) -> SensorFrame:
    return SensorFrame(cycle, (cycle + 1) * 0.1, odometry, (0.0, 0.0), laser, True,
                       np.full(16, np.inf))


def _drive(est: Estimate, poses: list[Pose]) -> None:
    for k, p in enumerate(poses):
        est.begin(_frame(k, p))


def _wall_scan(distance: float, pose: Pose, stamp: float) -> LaserScan:
    """A scan of a straight line ``distance`` m to the left of ``pose`` (heading 0)."""
    with np.errstate(divide="ignore"):
        r = np.where(np.sin(LASER_ANGLES) > 0.2, distance / np.sin(LASER_ANGLES), np.inf)
    return LaserScan(r, stamp, pose)


def test_the_uncertainty_starts_at_the_start_uncertainty_and_grows_with_distance_driven():
    est, _ = _estimate()
    start = est.uncertainty
    assert (start.x, start.y, math.degrees(start.theta)) == (0.3, 0.3, 10.0)
    est.uncertainty = Uncertainty(0.02, 0.02, math.radians(1.0))   # as after a fix
    _drive(est, [Pose(0.1 * k, 2.0, 0.0) for k in range(11)])       # 1 m along x
    one = est.uncertainty
    _drive(est, [Pose(1.0 + 0.1 * k, 2.0, 0.0) for k in range(11)])  # another metre
    two = est.uncertainty
    cfg = NavConfig()                   # the error model: a scale error, a drift per metre
    assert math.isclose(one.x, 0.02 + cfg.odometry_scale_error * 1.0)
    assert math.isclose(one.theta, math.radians(1.0 + cfg.odometry_drift_deg_per_m * 1.0))
    assert 0.02 < one.y < two.y and one.x < two.x and one.theta < two.theta
    assert two.y - one.y > one.y - 0.02                             # the heading bound builds up


def test_turning_on_the_spot_grows_only_the_heading_uncertainty():
    est, _ = _estimate()
    est.uncertainty = before = Uncertainty(0.02, 0.02, math.radians(1.0))
    _drive(est, [Pose(1.0, 2.0, math.radians(10.0 * k)) for k in range(10)])   # 90 deg
    after = est.uncertainty
    assert (after.x, after.y) == (before.x, before.y)
    scale = NavConfig().odometry_scale_error
    assert math.isclose(after.theta, math.radians(1.0) + scale * math.radians(90.0))


def test_a_fix_shrinks_the_uncertainty_of_the_components_it_fixes_only():
    est, _ = _estimate()
    est.uncertainty = Uncertainty(0.4, 0.3, math.radians(8.0))
    est.apply(Pose(2.0, 2.1, 0.0), Pose(2.0, 2.0, 0.0), WALL_POINT, "wall", ("y", "theta"))
    u = est.uncertainty
    assert u.x == 0.4 and u.y == 0.03 and math.isclose(math.degrees(u.theta), 1.0)


def test_a_wall_fix_beyond_the_uncertainty_is_rejected_as_a_wrong_match():
    est, events = _estimate()
    est.load(parse_interpoints("1 4000 2000 0\n32 5000 2000 0 WALL 3000 HORIZONTAL\n"
                               "EDGE 1 32\n"), {})
    _drive(est, [Pose(4.0 + 0.1 * k, 2.0, 0.0) for k in range(11)])
    est.uncertainty = Uncertainty(0.05, 0.05, math.radians(2.0))
    est.request(WALL_POINT)
    # a cabinet face 0.35 m in front of the wall at y = 3: the wall seems 0.65 m away
    est.take(_frame(11, Pose(5.0, 2.0, 0.0), _wall_scan(0.65, Pose(5.0, 2.0, 0.0), 1.2)))
    assert est.fix is None and est.pose == Pose(5.0, 2.0, 0.0)
    assert events[-1][0] == "badfix" and "wrong match" in events[-1][1]
    # the wall itself, 2 cm off the estimate, is taken
    est.request(WALL_POINT)
    est.take(_frame(12, Pose(5.0, 2.0, 0.0), _wall_scan(0.98, Pose(5.0, 2.0, 0.0), 1.3)))
    assert est.fix is not None and math.isclose(est.pose.y, 2.02, abs_tol=1e-3)


def test_a_door_opening_is_taken_as_far_off_as_the_uncertainty_along_its_wall_allows():
    gap = DoorGap(Door(5.0, 3.0, Orientation.HORIZONTAL), 4.5, 5.5)
    est, events = _estimate()
    _drive(est, [Pose(3.0, 2.0, 0.0)])
    est.uncertainty = Uncertainty(0.4, 0.05, math.radians(2.0))   # x known to 0.4 m only
    assert est.door_fix(Pose(3.0, 2.0, 0.0), Pose(3.0, 2.0, 0.0), gap, -0.33, WALL_POINT)
    assert math.isclose(est.pose.x, 3.33) and est.uncertainty.x == 0.03
    est.uncertainty = Uncertainty(0.05, 0.05, math.radians(2.0))  # x known to 5 cm
    assert not est.door_fix(Pose(3.33, 2.0, 0.0), Pose(3.0, 2.0, 0.0), gap, -0.33, WALL_POINT)
    assert math.isclose(est.pose.x, 3.33) and events[-1][0] == "badfix"


def test_the_bound_grows_linearly_with_a_systematic_scale_error():
    model = OdometryErrorModel(scale_error=0.03, drift_per_m=0.0)
    u = Uncertainty(0.0, 0.0, 0.0)
    for _ in range(100):
        u = u.grown(0.1, 0.0, 0.0, model)
    assert math.isclose(u.x, 0.3) and u.y == 0.0 and u.theta == 0.0


def test_localize_anywhere_goes_on_to_the_next_feature_when_the_gate_refuses_one():
    world = parse_world("width 10000\nheight 4000\n0 1000 10000 1000\n0 3400 10000 3400")
    a = LASER_ANGLES
    with np.errstate(divide="ignore"):     # really at y = 2.15 in the corridor, estimate 2.2
        r = np.where(np.sin(a) > 0, 1.25 / np.sin(a), -1.15 / np.sin(a))
    r[np.abs(np.sin(a)) < 0.3] = np.inf
    first = localize_any(r, Pose(5.0, 2.2, 0.0), [], world)
    other = localize_any(r, Pose(5.0, 2.2, 0.0), [], world,
                         accept=lambda res: res.method != "corridor")
    assert first.method == "corridor" and other.method == "wall"
    assert math.isclose(other.pose.y, 2.15, abs_tol=1e-3)
