"""Ray casting against analytic cases, and the bucket grid's culling."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.raycast import SegmentGrid, box_segments, cast_from, cast_rays


def _cast(angle, segs, circles=None, origin=(0.0, 0.0), max_range=8.0):
    a = np.atleast_1d(np.asarray(angle, dtype=float))
    return cast_rays(origin[0], origin[1], np.cos(a), np.sin(a), np.asarray(segs, dtype=float),
                     circles, max_range)


@given(dist=st.floats(0.2, 7.5), wall_angle=st.floats(-1.2, 1.2), ray=st.floats(-1.0, 1.0))
def test_wall_at_known_distance_and_angle(dist, wall_angle, ray):
    # a long wall whose foot of the perpendicular from the origin is at `dist`, direction
    # wall_angle; a ray at angle `ray` from that normal meets it at dist / cos(ray)
    nx, ny = math.cos(wall_angle), math.sin(wall_angle)
    px, py = dist * nx, dist * ny
    tx, ty = -ny, nx
    seg = [[px - 50 * tx, py - 50 * ty, px + 50 * tx, py + 50 * ty]]
    r = _cast(wall_angle + ray, seg, max_range=100.0)[0]
    assert math.isclose(r, dist / math.cos(ray), rel_tol=1e-9)


def test_corner_each_wall_and_the_corner_itself():
    # walls x = 2 (y <= 3) and y = 3 (x <= 2) meet in the corner (2, 3)
    segs = [[2.0, -5.0, 2.0, 3.0], [-5.0, 3.0, 2.0, 3.0]]
    r = _cast([0.0, math.pi / 2, math.atan2(3.0, 2.0), math.atan2(2.0, 2.0)], segs)
    assert math.isclose(r[0], 2.0)
    assert math.isclose(r[1], 3.0)
    assert math.isclose(r[2], math.hypot(2.0, 3.0))
    assert math.isclose(r[3], math.hypot(2.0, 2.0))  # hits x = 2 at y = 2, before the corner


def test_nothing_within_max_range_reads_inf():
    segs = [[9.0, -1.0, 9.0, 1.0]]
    assert _cast(0.0, segs)[0] == math.inf
    assert _cast(0.0, segs, max_range=10.0)[0] == 9.0


def test_ray_pointing_away_and_parallel_miss():
    segs = [[2.0, -1.0, 2.0, 1.0], [0.0, 1.0, 5.0, 1.0]]
    r = _cast([math.pi, 0.0], segs)
    assert r[0] == math.inf          # behind
    assert math.isclose(r[1], 2.0)   # the parallel wall y = 1 is not hit, x = 2 is


def test_circle_analytic_and_origin_inside():
    circles = np.array([[4.0, 0.0, 0.5]])
    r = _cast([0.0, math.atan2(0.5, 4.0) * 0.5, 1.0], np.zeros((0, 4)), circles)
    assert math.isclose(r[0], 3.5)
    assert 3.5 < r[1] < 4.0
    assert r[2] == math.inf
    inside = _cast(0.3, np.zeros((0, 4)), np.array([[0.1, 0.0, 0.5]]))
    assert inside[0] == 0.0


def test_box_segments_close_the_box():
    segs = box_segments(1.0, 1.0, 2.0, 3.0)
    r = _cast([0.0, math.pi / 2], segs, origin=(1.5, 2.0))
    assert math.isclose(r[0], 0.5) and math.isclose(r[1], 1.0)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), x=st.floats(0.0, 20.0), y=st.floats(0.0, 15.0),
       reach=st.sampled_from([5.2, 8.0]))
def test_grid_candidates_give_the_same_cast_as_all_segments(seed, x, y, reach):
    rng = np.random.default_rng(seed)
    a = rng.uniform([0, 0], [20, 15], size=(120, 2))
    b = a + rng.normal(0.0, 2.0, size=(120, 2))
    segs = np.hstack([a, b])
    grid = SegmentGrid(segs, 20.0, 15.0)
    ang = np.linspace(-math.pi, math.pi, 181)
    full = cast_rays(x, y, np.cos(ang), np.sin(ang), segs, None, reach)
    culled = cast_rays(x, y, np.cos(ang), np.sin(ang), grid.candidates(x, y, reach), None, reach)
    assert np.array_equal(full, culled)
    assert len(grid.candidates(x, y, reach)) <= len(segs)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 10_000), x=st.floats(0.0, 20.0), y=st.floats(0.0, 15.0),
       heading=st.floats(-math.pi, math.pi), spread=st.sampled_from([0.26, 1.6, 3.2]))
def test_culling_rays_by_angle_gives_the_same_cast_bit_for_bit(seed, x, y, heading, spread):
    # random walls (some through the origin's neighbourhood), rays in ascending angle
    # around any heading (past +-pi too): testing each wall only against the rays within the
    # angle it subtends must change no distance at all
    rng = np.random.default_rng(seed)
    a = rng.uniform([0, 0], [20, 15], size=(80, 2))
    b = a + rng.normal(0.0, 2.0, size=(80, 2))
    near = np.array([[x - 0.3, y + 0.0005, x + 0.3, y + 0.0005], [x + 0.02, y, x + 1.0, y + 1.0]])
    segs = np.vstack([np.hstack([a, b]), near])
    # rays aimed at the walls' end points too (and a hair beside them), some a turn away
    ends = np.arctan2(segs[:, 1::2] - y, segs[:, 0::2] - x).ravel()
    ends = ends + 2 * math.pi * rng.integers(-1, 2, ends.size)
    ang = np.sort(np.concatenate([heading + rng.uniform(-spread, spread, 361), ends,
                                  ends + 1e-9, ends - 1e-9]))
    c = np.array([[x + 1.0, y, 0.2]])
    full = cast_rays(x, y, np.cos(ang), np.sin(ang), segs, c, 8.0)
    culled = cast_from(np.array([x]), np.array([y]), ang.size, np.cos(ang), np.sin(ang),
                       segs[:60], segs[60:], c, 8.0, angles=ang)
    assert np.array_equal(full, culled)
