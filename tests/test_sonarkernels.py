"""The compiled sonar marks (core/sonarkernels.py) give the answers of the NumPy code they
replace, bit for bit (issue 15). The former NumPy ``SonarLayer.add`` is kept here as the
specification; both are driven through the same drive of a local
grid past a box the laser sees and a crate only the sonar sees, with echoes of the map's
walls, short echoes of nothing, readings that say nothing (``nan``, 0 or less) and marks
that cones erase."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from core.frames import LASER_ANGLES, SONAR_ANGLES_DEG
from core.geometry import Pose
from core.localgrid import GridConfig, LocalGrid
from core.sonarmodel import (
    SONAR_RAD,
    SonarLayer,
    _spreads,
    cone_interior,
    confirm,
    laser_saw_free,
    lattice_index,
    neighbourhood,
)
from core.world import parse_world
from tests.scanhelpers import box, cast_scan

WORLD = parse_world("width 8000\nheight 6000\n0 0 8000 0\n0 6000 8000 6000\n0 0 0 6000\n"
                    "8000 0 8000 6000\n3000 0 3000 2500\n3000 3500 3000 6000\n")
BOX = box(4.5, 2.0, 4.9, 2.3)                  # seen by the laser and the sonar
CRATE = box(5.6, 3.3, 6.0, 3.6)                # seen by the sonar alone (under the laser)


def numpy_add(layer: SonarLayer, ranges, pose, time, config, map_dist, laser_seen):
    """SonarLayer.add as it was (NumPy)."""
    cfg = config
    shape = layer.until.shape
    r = np.asarray(ranges, dtype=float)
    if time < layer.last_until:
        empty = cone_interior(ranges, pose, cfg.sonar_ring_radius, cfg.sonar_box_m,
                              cfg.sonar_clear_margin, cfg.sonar_half_angle_deg,
                              0.75 * layer.resolution)
        ei, ej = lattice_index(empty, layer.resolution, layer.pad, shape)
        layer.until[ei, ej] = -np.inf
    ok = (r > 0) & (r < cfg.sonar_box_m)
    if not ok.any():
        return np.zeros((0, 2))
    spread = _spreads(cfg.sonar_cone_half_angle_deg, cfg.sonar_cone_samples,
                      cfg.sonar_half_angle_deg, cfg.sonar_arc_samples)
    ax = SONAR_RAD[ok]
    ang = ax[:, None] + spread[None, :]
    px = cfg.sonar_ring_radius * np.cos(ax)[:, None] + r[ok][:, None] * np.cos(ang)
    py = cfg.sonar_ring_radius * np.sin(ax)[:, None] + r[ok][:, None] * np.sin(ang)
    wx, wy = pose.to_world(px, py)
    both = np.stack((wx, wy), axis=-1)
    cone, marks = both[:, :cfg.sonar_cone_samples], both[:, cfg.sonar_cone_samples:]
    ci, cj = lattice_index(cone, layer.resolution, layer.pad, shape)
    explained = (map_dist[ci, cj] <= cfg.sonar_map_gate).any(axis=1)
    seen = neighbourhood(laser_seen, ci, cj)
    explained |= ((time - seen) < cfg.laser_memory_s).any(axis=(1, 2))
    if explained.all():
        return np.zeros((0, 2))
    marks = marks[~explained]
    mi, mj = lattice_index(marks, layer.resolution, layer.pad, shape)
    free = laser_saw_free(marks, layer.scans, time, cfg.sonar_free_memory_s, cfg)
    keep = ~free | free.all(axis=1, keepdims=True)
    mi, mj = mi[keep], mj[keep]
    confirm(layer.until, mi, mj, time, cfg.sonar_half_life_s, cfg.sonar_confirm_cap)
    if mi.size:
        layer.last_until = max(layer.last_until, float(layer.until[mi, mj].max()))
    return marks[keep]


def sonar_ranges(pose: Pose, segments, rng: np.random.Generator) -> np.ndarray:
    """Each transducer's range (m) along its axis from its place on the ring, some replaced
    by short echoes of nothing and by readings that say nothing."""
    out = np.empty(SONAR_RAD.size)
    for k, a in enumerate(SONAR_RAD):
        sx = pose.x + 0.2 * math.cos(pose.theta + a)
        sy = pose.y + 0.2 * math.sin(pose.theta + a)
        out[k] = cast_scan(sx, sy, pose.theta + a - LASER_ANGLES[180], segments)[180]
    out += rng.normal(0.0, 0.01, out.shape)
    ghost = rng.random(out.shape) < 0.1
    out[ghost] = rng.uniform(0.3, 1.4, ghost.sum())
    out[rng.random(out.shape) < 0.05] = np.nan
    out[rng.random(out.shape) < 0.03] = 0.0
    out[rng.random(out.shape) < 0.02] = -0.5
    return out


@pytest.mark.parametrize("config", [GridConfig(), GridConfig(sonar_cone_samples=1,
                                                             sonar_arc_samples=4)])
def test_a_drive_past_a_box_and_a_crate_leaves_the_marks_of_the_numpy_code(config):
    rng = np.random.default_rng(11)
    ours, ref = LocalGrid(WORLD, config), LocalGrid(WORLD, config)
    # the map's distances as the NumPy code had them: SciPy's transform of the whole lattice
    map_dist = distance_transform_edt(~ref._map) * config.resolution
    laser_segs = np.vstack((np.asarray(WORLD.segments, dtype=float), BOX))
    sonar_segs = np.vstack((laser_segs, CRATE))
    marked = erased = 0
    for k in range(160):
        t = 0.1 * (k + 1)
        pose = Pose(3.6 + 0.02 * k, 2.9 + 0.3 * math.sin(0.04 * k), 0.6 * math.sin(0.05 * k))
        scan = cast_scan(pose.x, pose.y, pose.theta, laser_segs, rng)
        if k % 7 != 3:  # a few cycles without a scan: the laser's memory runs out
            ours.add_laser(scan, pose, t)
            ref.add_laser(scan, pose, t)
        sonar = sonar_ranges(pose, sonar_segs, rng)
        live = (ref._sonar.until > t).sum()
        a = ours._sonar.add(sonar.tolist() if k == 9 else sonar, pose, t, config,
                            ours._map_near, ours._seen)
        b = numpy_add(ref._sonar, sonar, pose, t, config, map_dist, ref._seen)
        assert a.tobytes() == b.tobytes() and a.shape == b.shape
        assert ours._sonar.until.tobytes() == ref._sonar.until.tobytes()
        assert ours._sonar.last_until == ref._sonar.last_until
        marked += b.shape[0] > 0
        erased += (ref._sonar.until > t).sum() < live
    assert marked > 10 and erased > 5  # the drive made marks and erased some


def test_sonar_ranges_of_the_wrong_length_are_a_clear_error():
    layer = SonarLayer((10, 10), 0.1, 2)
    with pytest.raises(ValueError, match="expected 16 ranges"):
        layer.add(np.ones(len(SONAR_ANGLES_DEG) - 1), Pose(0.0, 0.0, 0.0), 0.0, GridConfig(),
                  np.zeros((10, 10), dtype=bool), np.zeros((10, 10)))
