"""Line extraction from laser scans (core.lines): blocks, TLS lines in Hesse form, splitting.

Scans are ray-cast here against a few segments, with the simulator's noise (5 mm range,
0.04 deg angle) from a seeded generator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.frames import LASER_ANGLES
from core.lines import LineParams, extract_lines, scan_points
from tests.scanhelpers import box, cast_scan


def cast(pose, segments, rng=None, **noise):
    """Ranges seen from ``pose`` (x, y, theta) along LASER_ANGLES against (N, 4) segments."""
    return cast_scan(*pose, segments, rng, **noise)


def angle_between(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def test_scan_points_are_in_the_robot_frame_with_nan_for_no_return():
    r = np.full(LASER_ANGLES.shape, np.inf)
    r[0], r[180], r[360] = 1.0, 2.0, 3.0          # right, ahead, left
    p = scan_points(r)
    assert np.allclose(p[[0, 180, 360]], [[0.0, -1.0], [2.0, 0.0], [0.0, 3.0]], atol=1e-12)
    assert np.isnan(p[1]).all() and np.isnan(p[359]).all()


def test_scan_points_treat_max_range_and_nonpositive_as_no_return():
    p = scan_points(np.array([8.0, 0.0, -1.0, np.nan, 7.9]), np.zeros(5))
    assert np.isnan(p[:4, 0]).all() and p[4, 0] == pytest.approx(7.9)


def test_scan_of_wrong_length_is_a_clear_error():
    with pytest.raises(ValueError, match="360 ranges but 361 beam angles"):
        extract_lines(np.ones(360))


def test_scan_without_returns_has_no_lines():
    assert extract_lines(np.full(LASER_ANGLES.shape, np.inf)) == ()


def test_oblique_wall_is_recovered_within_millimetres_and_tenths_of_a_degree():
    rng = np.random.default_rng(1)
    alpha, d = math.radians(20.0), 2.5               # x cos a + y sin a = d
    c, s = math.cos(alpha), math.sin(alpha)
    foot = np.array([c * d, s * d])
    along = np.array([-s, c])
    wall = [*(foot - 3.0 * along), *(foot + 3.0 * along)]
    (seg,) = extract_lines(cast((0.0, 0.0, 0.0), [wall], rng))
    assert angle_between(seg.alpha, alpha) < math.radians(0.2)
    assert seg.d == pytest.approx(d, abs=0.003)


def test_sigma_is_the_rms_distance_of_the_points_from_the_line():
    rng = np.random.default_rng(2)
    (seg,) = extract_lines(cast((0.0, 0.0, 0.0), [[2.0, -1.5, 2.0, 1.5]], rng))
    assert 0.004 < seg.sigma < 0.006                 # 5 mm range noise, normal incidence
    (clean,) = extract_lines(cast((0.0, 0.0, 0.0), [[2.0, -1.5, 2.0, 1.5]]))
    assert clean.sigma < 1e-9


def test_end_points_are_the_extreme_points_projected_on_the_line():
    (seg,) = extract_lines(cast((0.0, 0.0, 0.0), [[2.0, -1.5, 2.0, 1.5]]))
    assert seg.start == pytest.approx((2.0, -1.5), abs=0.03)
    assert seg.end == pytest.approx((2.0, 1.5), abs=0.03)
    assert seg.length == pytest.approx(math.dist(seg.start, seg.end))
    assert seg.n == seg.last - seg.first + 1


def test_room_corner_is_split_into_two_connected_lines():
    rng = np.random.default_rng(3)
    walls = [[3.0, -4.0, 3.0, 2.0], [3.0, 2.0, -1.0, 2.0]]   # x = 3 and y = 2 meet at (3, 2)
    lines = extract_lines(cast((0.0, 0.0, 0.0), walls, rng))
    assert len(lines) == 2
    a, b = lines
    assert angle_between(a.alpha, 0.0) < math.radians(0.3) and a.d == pytest.approx(3.0, abs=0.003)
    assert angle_between(b.alpha, math.pi / 2) < math.radians(0.3)
    assert b.d == pytest.approx(2.0, abs=0.003)
    assert (a.next, b.prev) == (1, 0) and a.prev is None and b.next is None
    assert a.block == b.block and a.parent == b.parent == (a.first, b.last)
    assert b.first - a.last == 2                     # the split point is in neither line


def test_corner_with_a_short_arm_is_split_at_the_corner():
    rng = np.random.default_rng(4)
    # a box's 0.4 m end at x = 2 and its 2 m long side along y = 0.5, seen from (0, -1)
    lines = extract_lines(cast((0.0, -1.0, 0.0), box(2.0, 0.5, 4.0, 0.9), rng))
    assert len(lines) == 2
    long_, short = lines                  # scan order: right to left
    assert angle_between(long_.alpha, math.pi / 2) < math.radians(0.5)
    assert long_.d == pytest.approx(1.5, abs=0.005)
    assert angle_between(short.alpha, 0.0) < math.radians(1.5)   # 14 points over 0.4 m
    assert short.midpoint[0] == pytest.approx(2.0, abs=0.005)
    assert long_.next == 1 and short.prev == 0
    assert math.dist(long_.end, (2.0, 1.5)) < 0.08 and math.dist(short.start, (2.0, 1.5)) < 0.08


def test_small_step_in_a_wall_splits_the_line():
    # a 5 cm door jamb: sigma barely grows, but one point lies farther than split_distance
    walls = [[2.0, -1.5, 2.0, 0.6], [2.0, 0.6, 2.05, 0.6], [2.05, 0.6, 2.05, 0.9]]
    lines = extract_lines(cast((0.0, 0.0, 0.0), walls, np.random.default_rng(5)))
    main = max(lines, key=lambda s: s.n)
    assert main.d == pytest.approx(2.0, abs=0.003)
    assert angle_between(main.alpha, 0.0) < math.radians(0.3)


def test_clutter_blocks_with_too_few_points_are_dropped():
    rng = np.random.default_rng(6)
    # table legs, 2 cm square: at most 3 returns each, fewer than min_points
    posts = [s for cx, cy in ((1.5, -1.0), (1.8, 0.7), (1.2, 1.4))
             for s in box(cx - 0.01, cy - 0.01, cx + 0.01, cy + 0.01)]
    lines = extract_lines(cast((0.0, 0.0, 0.0), [[4.0, -6.0, 4.0, 6.0], *posts], rng))
    assert lines, "the wall behind the posts is found"
    assert all(s.midpoint[0] == pytest.approx(4.0, abs=0.01) for s in lines)


def test_gap_between_returns_starts_a_new_unconnected_block():
    walls = [[2.0, -2.0, 2.0, -0.3], [2.0, 0.3, 2.0, 2.0], [5.0, -0.5, 5.0, 0.5]]  # a door, far
    lines = extract_lines(cast((0.0, 0.0, 0.0), walls, np.random.default_rng(7)))
    near = [s for s in lines if abs(s.d - 2.0) < 0.01]
    assert len(near) == 2
    assert near[0].block != near[1].block
    assert all(s.prev is None and s.next is None and s.parent is None for s in near)


def test_minimum_points_parameter_drops_short_lines():
    r = cast((0.0, 0.0, 0.0), [[2.0, -0.05, 2.0, 0.05]])     # 6 beams hit a 10 cm board
    assert len(extract_lines(r, LineParams(min_points=4))) == 1
    assert extract_lines(r, LineParams(min_points=7)) == ()


def test_lines_come_in_scan_order():
    walls = [[3.0, -4.0, 3.0, 2.0], [3.0, 2.0, -1.0, 2.0], [-2.0, -1.0, 1.0, -1.0]]
    lines = extract_lines(cast((0.0, 0.0, 0.0), walls, np.random.default_rng(8)))
    assert [s.first for s in lines] == sorted(s.first for s in lines)
    assert all(a.last < b.first for a, b in zip(lines, lines[1:], strict=False))


def test_same_scan_gives_identical_lines():
    r = cast((0.3, -0.2, 0.1), box(1.0, 1.0, 2.0, 2.0) + [[3.0, -4.0, 3.0, 4.0]],
             np.random.default_rng(9))
    assert extract_lines(r) == extract_lines(r.copy())


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(-math.pi, math.pi), d=st.floats(0.5, 5.0))
def test_any_noise_free_straight_wall_is_recovered_exactly(alpha, d):
    c, s = math.cos(alpha), math.sin(alpha)
    foot = np.array([c * d, s * d])
    along = np.array([-s, c])
    wall = [*(foot - 20.0 * along), *(foot + 20.0 * along)]
    lines = extract_lines(cast((0.0, 0.0, 0.0), [wall]))
    if math.cos(alpha) < -0.2:       # behind the robot: the laser does not see it
        return
    assert lines
    for seg in lines:
        assert angle_between(seg.alpha, alpha) < 1e-6
        assert seg.d == pytest.approx(d, abs=1e-6)
