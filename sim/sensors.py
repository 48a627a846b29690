"""Laser and sonar models on top of the vectorised ray caster.

Laser (SICK LMS200): 361 beams over the front 180 deg (``core.frames.LASER_ANGLES``), from
the robot centre (the real scanner sits a little ahead of it; the simulator puts it at the
centre, so the scan pose is the robot pose). Range noise is Gaussian with
``laser_range_sigma`` (5 mm), each beam's direction is off by a Gaussian ``laser_angle_sigma``
(0.04 deg); no return within 8 m reads ``inf``. Ranges are reported in whole millimetres, as
the LMS200 reports them.

Sonar: 16 transducers on a ring of radius ``SONAR_RING`` (m) at ``SONAR_ANGLES_DEG``; each
is a cone of half-angle ``SONAR_HALF_ANGLE`` sampled by ``SONAR_CONE_RAYS`` rays, the shortest
return wins (the ring's constants live in :mod:`core.frames`). Echoes closer than 0.15 m
read 0.15 m, none within 5 m reads ``inf``; noise is Gaussian with ``sonar_range_sigma`` plus
1 % of the range; whole millimetres, as the Pioneer reports them. Both rows sit at the same
angles; indices 0..7 form the ``"low"`` row, 8..15 the ``"high"`` row: scenario objects can be
visible to one row only.
"""

from __future__ import annotations

import numpy as np

from core.frames import (
    LASER_ANGLES,
    LASER_MAX_RANGE,
    SONAR_ANGLES_DEG,
    SONAR_CONE_RAYS,
    SONAR_COUNT,
    SONAR_HALF_ANGLE,
    SONAR_MAX_RANGE,
    SONAR_MIN_RANGE,
    SONAR_RING,
)
from core.geometry import Pose
from sim.contents import SensorGeometry
from sim.draws import NormalDraws
from sim.raycast import SegmentGrid, as_rows, laser_kernel, sense_kernel, sonar_kernel
from sim.scenario import SensorParams

_SONAR_ANG = np.radians(np.array(SONAR_ANGLES_DEG, dtype=float))
_CONE = np.linspace(-SONAR_HALF_ANGLE, SONAR_HALF_ANGLE, SONAR_CONE_RAYS)
_BEHIND_MARGIN = 0.05
_NO_DRAWS = np.empty(0)
_NO_DRAWS.setflags(write=False)  # the same array type as the draws' read-only views
_NO_SEGS = as_rows(None, 4)


def _draws(held: NormalDraws | None, rng: np.random.Generator) -> NormalDraws:
    """The block draws of ``rng`` (new ones when the generator changed)."""
    return held if held is not None and held.rng is rng else NormalDraws(rng)


class Laser:
    """The laser model over the laser-visible world segments (``grid``)."""

    def __init__(self, grid: SegmentGrid, params: SensorParams):
        self.grid = grid
        self.params = params
        self._draws: NormalDraws | None = None

    def scan(self, pose: Pose, dyn: SensorGeometry, rng: np.random.Generator) -> np.ndarray:
        """361 ranges (m, ``inf`` = no return) from the true ``pose``.

        Draws from ``rng`` the beams' angle errors, then their range errors (361 standard
        normal numbers each), taken from blocks (:class:`sim.draws.NormalDraws`).
        """
        x, y = pose.x, pose.y
        self._draws = d = _draws(self._draws, rng)
        p = self.params
        return laser_kernel(x, y, pose.theta, LASER_ANGLES, d.take(2 * LASER_ANGLES.shape[0]),
                            p.laser_angle_sigma, p.laser_range_sigma, _BEHIND_MARGIN,
                            self.grid.candidates(x, y, LASER_MAX_RANGE),
                            as_rows(dyn.segments["laser"], 4), as_rows(dyn.circles["laser"], 3),
                            LASER_MAX_RANGE)


class Sonar:
    """The sonar ring model over the sonar-visible world segments (``grid``)."""

    def __init__(self, grid: SegmentGrid, params: SensorParams):
        self.grid = grid
        self.params = params
        self._draws: NormalDraws | None = None

    def ranges(self, pose: Pose, dyn: SensorGeometry, rng: np.random.Generator) -> np.ndarray:
        """16 ranges (m, ``inf`` = no echo) from the true ``pose``; 16 draws from ``rng``."""
        x, y = pose.x, pose.y
        same = dyn.rows_same
        if same is None:
            same = (np.array_equal(dyn.segments["low"], dyn.segments["high"])
                    and np.array_equal(dyn.circles["low"], dyn.circles["high"]))
        self._draws = d = _draws(self._draws, rng)
        return sonar_kernel(x, y, pose.theta, SONAR_RING, _SONAR_ANG, _CONE,
                            self.grid.candidates(x, y, SONAR_MAX_RANGE + SONAR_RING),
                            as_rows(dyn.segments["low"], 4), as_rows(dyn.circles["low"], 3),
                            as_rows(dyn.segments["high"], 4), as_rows(dyn.circles["high"], 3),
                            not same, d.take(SONAR_COUNT), self.params.sonar_range_sigma, 0.01,
                            SONAR_MIN_RANGE, SONAR_MAX_RANGE, SONAR_MAX_RANGE)


def _rows_same(dyn: SensorGeometry) -> bool:
    if dyn.rows_same is not None:
        return dyn.rows_same
    return bool(np.array_equal(dyn.segments["low"], dyn.segments["high"])
                and np.array_equal(dyn.circles["low"], dyn.circles["high"]))


def sense_geometry(dyn: SensorGeometry) -> tuple:
    """The moving geometry as :func:`sense` takes it: ``(laser segments, laser circles,
    low-row segments, low-row circles, high-row segments, high-row circles, split)``, arrays
    ready for the kernel, ``split`` when the two sonar rows see different geometry."""
    seg, circ = dyn.segments, dyn.circles
    return (as_rows(seg["laser"], 4), as_rows(circ["laser"], 3), as_rows(seg["low"], 4),
            as_rows(circ["low"], 3), as_rows(seg["high"], 4), as_rows(circ["high"], 3),
            not _rows_same(dyn))


def sense(laser: Laser, sonar: Sonar, x: float, y: float, th: float, geom: tuple,
          laser_rng: np.random.Generator | None,
          sonar_rng: np.random.Generator | None) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The laser scan (when ``laser_rng`` is given) and the sonar reading (when ``sonar_rng``
    is) from the true pose ``(x, y, th)`` (m, rad), in one compiled call.

    ``geom`` is :func:`sense_geometry` of the moving geometry. The same ranges, bit for bit,
    and the same draws as ``laser.scan`` then ``sonar.ranges`` at that pose; ``None`` for a
    sensor not read.
    """
    if laser_rng is not None:
        laser._draws = ld = _draws(laser._draws, laser_rng)
        l_draws = ld.take(2 * LASER_ANGLES.shape[0])
        l_segs = laser.grid.candidates(x, y, LASER_MAX_RANGE)
    else:
        l_draws, l_segs = _NO_DRAWS, _NO_SEGS
    if sonar_rng is not None:
        sonar._draws = sd = _draws(sonar._draws, sonar_rng)
        s_draws = sd.take(SONAR_COUNT)
        s_segs = sonar.grid.candidates(x, y, SONAR_MAX_RANGE + SONAR_RING)
    else:
        s_draws, s_segs = _NO_DRAWS, _NO_SEGS
    l_seg, l_circ, lo_seg, lo_circ, hi_seg, hi_circ, split = geom
    scan, ring = sense_kernel(
        x, y, th, LASER_ANGLES, l_draws, laser.params.laser_angle_sigma,
        laser.params.laser_range_sigma, _BEHIND_MARGIN, l_segs, l_seg, l_circ, LASER_MAX_RANGE,
        _SONAR_ANG, _CONE, SONAR_RING, s_segs, lo_seg, lo_circ, hi_seg, hi_circ, split, s_draws,
        sonar.params.sonar_range_sigma, SONAR_MIN_RANGE, SONAR_MAX_RANGE)
    return (scan if laser_rng is not None else None), (ring if sonar_rng is not None else None)
