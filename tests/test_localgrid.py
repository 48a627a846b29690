"""The local occupancy grid: map raster, laser and sonar filling, memory, windows."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from core.frames import LASER_ANGLES, LASER_BEAMS, SONAR_ANGLES_DEG, LaserScan, SensorFrame
from core.geometry import Pose
from core.localgrid import GridConfig, LocalGrid, laser_points, rasterize_segments
from core.world import parse_world

ROOT = Path(__file__).resolve().parents[1]


def world(extra: str = "", w: int = 20000, h: int = 20000):
    return parse_world(f"width {w}\nheight {h}\n{extra}\n")


def occupied_world_cells(win, layer="occ"):
    """The occupied cells of a window as world lattice indices (cell centres at k * res)."""
    ii, jj = np.nonzero(getattr(win, layer))
    return {(int(i + win.cell0[0]), int(j + win.cell0[1])) for i, j in zip(ii, jj, strict=True)}


def lattice(x: float, y: float, res: float = 0.1) -> tuple[int, int]:
    return (math.floor(x / res + 0.5), math.floor(y / res + 0.5))


def no_laser() -> np.ndarray:
    return np.full(LASER_BEAMS, np.inf)


def no_sonar() -> np.ndarray:
    return np.full(16, np.inf)


# ------------------------------------------------------------------------------- the map
def test_horizontal_wall_fills_exactly_the_cells_on_its_line():
    grid = LocalGrid(world("5000 5000 6000 5000"))
    win = grid.window((5.5, 5.5), 0.0)
    assert occupied_world_cells(win) == {(k, 50) for k in range(50, 61)}


def test_diagonal_wall_leaves_no_diagonal_gap():
    grid = LocalGrid(world("5000 5000 6000 6000"))
    cells = occupied_world_cells(grid.window((5.5, 5.5), 0.0))
    assert (50, 50) in cells and (60, 60) in cells
    # every cell touches the next one through a side or a corner, from one end to the other
    seen, todo = {(50, 50)}, [(50, 50)]
    while todo:
        i, j = todo.pop()
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                c = (i + di, j + dj)
                if c in cells and c not in seen:
                    seen.add(c)
                    todo.append(c)
    assert (60, 60) in seen
    assert all(abs(i - j) <= 1 for i, j in cells)


def test_invisible_table_tops_are_in_the_map():
    grid = LocalGrid(world(";@visible none\n3000 3000 4000 3000\n;@visible all"))
    cells = occupied_world_cells(grid.window((3.5, 3.5), 0.0), "map_occ")
    assert {(k, 30) for k in range(30, 41)} <= cells


def test_cells_outside_the_world_rectangle_are_occupied():
    grid = LocalGrid(world(w=4000, h=4000))
    win = grid.window((0.5, 2.0), 0.0)
    i, j = win.cell_of(-0.3, 2.0)
    assert win.map_occ[i, j]
    i, j = win.cell_of(0.3, 2.0)
    assert not win.map_occ[i, j]


def test_ias_map_door_opening_stays_free():
    text = (ROOT / "maps" / "ias" / "Ias.wld").read_text(encoding="utf-8")
    grid = LocalGrid(parse_world(text))
    win = grid.window((16.2, 8.4), 0.0)
    # the PC-Labor 2 door spans x = 15.7 .. 16.7 m in the walls y = 8.3 and 8.4 m
    row = [win.map_occ[win.cell_of(x, 8.4)] for x in np.arange(15.6, 16.85, 0.1)]
    assert row == [True, True] + [False] * 9 + [True, True]


def test_rasterize_segments_on_a_free_grid():
    occ = rasterize_segments(np.array([[0.05, 0.15, 0.05, 0.45]]), (0.0, 0.0), (3, 6), 0.1)
    assert occ[0].tolist() == [False, True, True, True, True, False]
    assert not occ[1:].any()


# ------------------------------------------------------------------------------- laser
@pytest.mark.parametrize("pose", [Pose(3.0, 2.0, math.radians(30.0)),
                                  Pose(7.25, 4.6, math.radians(-135.0))])
def test_laser_points_land_where_the_pose_estimate_puts_them(pose):
    ranges = no_laser()
    ranges[180] = 1.5                       # straight ahead
    ranges[360] = 2.0                       # to the left (+90 deg)
    grid = LocalGrid(world())
    grid.add_laser(ranges, pose, 0.0)
    win = grid.window((pose.x, pose.y), 0.0)
    ahead = (pose.x + 1.5 * math.cos(pose.theta), pose.y + 1.5 * math.sin(pose.theta))
    left = (pose.x - 2.0 * math.sin(pose.theta), pose.y + 2.0 * math.cos(pose.theta))
    assert occupied_world_cells(win, "sensor_occ") == {lattice(*ahead), lattice(*left)}


def test_laser_offset_moves_points_forward():
    ranges = no_laser()
    ranges[180] = 1.0
    pts = laser_points(ranges, Pose(1.0, 1.0, math.pi / 2), offset=0.3)
    assert np.allclose(pts, [[1.0, 2.3]])


def test_laser_no_return_and_max_range_are_ignored():
    ranges = no_laser()
    ranges[:10] = 8.0                      # at the maximum range: no return
    ranges[10] = np.nan
    assert laser_points(ranges, Pose(0.0, 0.0, 0.0)).shape == (0, 2)


def test_laser_with_the_wrong_number_of_ranges_is_refused():
    with pytest.raises(ValueError, match="361"):
        laser_points(np.ones(180), Pose(0.0, 0.0, 0.0))


def test_laser_fill_is_one_vectorised_call_for_a_whole_scan():
    ranges = np.full(LASER_BEAMS, 2.0)
    pts = laser_points(ranges, Pose(5.0, 5.0, 0.0))
    assert pts.shape == (LASER_BEAMS, 2)
    assert np.allclose(np.hypot(pts[:, 0] - 5.0, pts[:, 1] - 5.0), 2.0)
    assert np.allclose(np.arctan2(pts[:, 1] - 5.0, pts[:, 0] - 5.0), LASER_ANGLES)


# ------------------------------------------------------------------------------- sonar
def test_sonar_reading_marks_its_arc_at_the_range_from_the_transducer():
    pose = Pose(4.0, 6.0, math.radians(60.0))
    ranges = no_sonar()
    ranges[3] = 1.0                         # the +10 deg transducer
    cfg = GridConfig()
    grid = LocalGrid(world(), cfg)
    grid.add_sonar(ranges, pose, 0.0)
    win = grid.window((pose.x, pose.y), 0.0)
    ax = pose.theta + math.radians(SONAR_ANGLES_DEG[3])
    ox, oy = pose.x + 0.2 * math.cos(ax), pose.y + 0.2 * math.sin(ax)
    arc = {lattice(ox + math.cos(ax + d), oy + math.sin(ax + d))
           for d in np.radians(np.linspace(-cfg.sonar_half_angle_deg, cfg.sonar_half_angle_deg,
                                           50))}
    h = math.radians(cfg.sonar_half_angle_deg)
    ends = {lattice(ox + math.cos(ax + d), oy + math.sin(ax + d)) for d in (-h, 0.0, h)}
    cells = occupied_world_cells(win, "sensor_occ")
    assert ends <= cells <= arc
    assert len(ends) == 3


def test_sonar_reading_outside_the_sonar_box_is_ignored():
    pose = Pose(5.0, 5.0, 0.0)
    grid = LocalGrid(world(), GridConfig(sonar_box_m=1.5))
    far = no_sonar()
    far[4] = 1.6
    grid.add_sonar(far, pose, 0.0)
    assert not grid.window((5.0, 5.0), 0.0).sensor_occ.any()
    near = no_sonar()
    near[4] = 1.4
    grid.add_sonar(near, pose, 0.0)
    assert grid.window((5.0, 5.0), 0.0).sensor_occ.any()


def test_sonar_echo_explained_by_a_map_wall_is_dropped():
    pose = Pose(5.0, 5.0, 0.0)
    ranges = no_sonar()
    ranges[0] = 0.8                          # the +90 deg transducer: the wall at y = 6.0
    walled = LocalGrid(world("3000 6000 7000 6000"))
    walled.add_sonar(ranges, pose, 0.0)
    assert not walled.window((5.0, 5.0), 0.0).sensor_occ.any()
    open_floor = LocalGrid(world())
    open_floor.add_sonar(ranges, pose, 0.0)
    assert lattice(5.0, 6.0) in occupied_world_cells(open_floor.window((5.0, 5.0), 0.0),
                                                     "sensor_occ")


# ------------------------------------------------------------------------------- memory
def test_a_single_sonar_echo_fades_after_one_half_life():
    ranges = no_sonar()
    ranges[3] = 1.0
    grid = LocalGrid(world(), GridConfig(sonar_half_life_s=0.5))
    grid.add_sonar(ranges, Pose(5.0, 5.0, 0.0), 0.2)
    assert grid.window((5.0, 5.0), 0.2).sensor_occ.any()
    assert grid.window((5.0, 5.0), 0.65).sensor_occ.any()
    assert not grid.window((5.0, 5.0), 0.75).sensor_occ.any()


def test_a_sonar_echo_confirmed_every_cycle_lasts_longer_but_not_for_ever():
    ranges = no_sonar()
    ranges[3] = 1.0
    grid = LocalGrid(world(), GridConfig(sonar_half_life_s=0.5, sonar_confirm_cap=8.0))
    for k in range(20):
        grid.add_sonar(ranges, Pose(5.0, 5.0, 0.0), 0.1 * k)
    last = 1.9
    assert grid.window((5.0, 5.0), last + 1.5).sensor_occ.any()       # 3 half-lives
    assert not grid.window((5.0, 5.0), last + 2.05).sensor_occ.any()  # log2(2 * 8) = 4 at most


def test_laser_return_stays_while_no_scan_sees_through_it():
    ranges = no_laser()
    ranges[180] = 1.0
    grid = LocalGrid(world(), GridConfig(memory_s=1.0, laser_memory_s=4.0))
    grid.add_laser(ranges, Pose(5.0, 5.0, 0.0), 0.2)
    cell = lattice(6.0, 5.0)
    # the robot turns away: scans that do not cover the cell leave it
    grid.add_laser(np.full(LASER_BEAMS, 2.0), Pose(5.0, 5.0, math.pi), 3.0)
    assert cell in occupied_world_cells(grid.window((5.0, 5.0), 3.0), "sensor_occ")
    assert cell in occupied_world_cells(grid.window((5.0, 5.0), 4.1), "sensor_occ")
    assert cell not in occupied_world_cells(grid.window((5.0, 5.0), 4.2), "sensor_occ")


def test_a_scan_seeing_through_a_cell_clears_it():
    ranges = no_laser()
    ranges[180] = 1.0
    grid = LocalGrid(world())
    grid.add_laser(ranges, Pose(5.0, 5.0, 0.0), 0.0)
    cell = lattice(6.0, 5.0)
    farther = no_laser()
    farther[180] = 3.0                         # the person walked away: the beam goes on
    grid.add_laser(farther, Pose(5.0, 5.0, 0.0), 0.2)
    cells = occupied_world_cells(grid.window((5.0, 5.0), 0.2), "sensor_occ")
    assert cell not in cells and lattice(8.0, 5.0) in cells


def test_a_beam_without_a_reading_clears_nothing():
    ranges = no_laser()
    ranges[180] = 1.0
    grid = LocalGrid(world())
    grid.add_laser(ranges, Pose(5.0, 5.0, 0.0), 0.0)
    silent = np.full(LASER_BEAMS, np.nan)
    grid.add_laser(silent, Pose(4.0, 5.0, 0.0), 0.1)
    assert lattice(6.0, 5.0) in occupied_world_cells(grid.window((5.0, 5.0), 0.1), "sensor_occ")


def test_a_scan_clears_only_short_of_its_returns_and_within_its_range():
    grid = LocalGrid(world(), GridConfig(laser_clear_range=5.0, laser_clear_margin=0.15))
    grid.add_points(np.array([[6.0, 5.0]]), 0.0)        # not a laser return: not cleared
    one = no_laser()
    one[180] = 1.0
    grid.add_laser(one, Pose(4.0, 5.0, 0.0), 0.0)          # a return at (5.0, 5.0)
    grid.add_laser(one, Pose(2.0, 5.0, math.pi / 2), 0.0)  # a return at (2.0, 6.0)
    grid.add_laser(no_laser(), Pose(-1.0, 6.0, 0.0), 0.1)  # sees 5 m: through (2.0, 6.0) only
    grid.add_laser(no_laser(), Pose(0.2, 5.0, 0.0), 0.1)   # (5.0, 5.0) is 4.8 m away
    cells = occupied_world_cells(grid.window((5.0, 5.0), 0.1), "sensor_occ")
    assert lattice(6.0, 5.0) in cells
    assert lattice(2.0, 6.0) not in cells
    assert lattice(5.0, 5.0) not in cells
    far = LocalGrid(world(), GridConfig(laser_clear_range=3.0))
    far.add_laser(one, Pose(4.0, 5.0, 0.0), 0.0)
    far.add_laser(no_laser(), Pose(0.5, 5.0, 0.0), 0.1)    # 4.5 m away: beyond the range
    assert lattice(5.0, 5.0) in occupied_world_cells(far.window((5.0, 5.0), 0.1), "sensor_occ")


def test_a_newer_point_renews_the_memory():
    grid = LocalGrid(world(), GridConfig(memory_s=1.0))
    grid.add_points(np.array([[6.0, 5.0]]), 0.0)
    grid.add_points(np.array([[6.0, 5.0]]), 0.8)
    assert grid.window((5.0, 5.0), 1.5).sensor_occ.any()


def test_clear_sensors_forgets_everything_seen():
    ranges = np.full(LASER_BEAMS, 1.0)
    grid = LocalGrid(world())
    grid.add_laser(ranges, Pose(5.0, 5.0, 0.0), 0.0)
    grid.clear_sensors()
    assert not grid.window((5.0, 5.0), 0.0).sensor_occ.any()


# ------------------------------------------------------------------------------- windows
def test_window_is_centred_on_the_robot_cell():
    grid = LocalGrid(world(), GridConfig(size_m=10.0, resolution=0.1))
    win = grid.window((7.33, 2.61), 0.0)
    assert win.shape == (100, 100)
    assert win.cell_of(7.33, 2.61) == (50, 50)
    assert win.centre(50, 50) == pytest.approx((7.3, 2.6))
    assert win.origin == pytest.approx((7.3 - 5.05, 2.6 - 5.05))


def test_window_reaching_beyond_the_world_is_occupied_there():
    grid = LocalGrid(world(w=6000, h=6000))
    win = grid.window((0.5, 0.5), 0.0)
    assert win.shape == (100, 100)
    assert win.map_occ[:40, :].all() and win.map_occ[:, :40].all()
    assert not win.map_occ[60, 60]


def test_window_arrays_are_read_only():
    win = LocalGrid(world()).window((5.0, 5.0), 0.0)
    with pytest.raises(ValueError):
        win.occ[0, 0] = True


def test_same_readings_give_bit_identical_windows():
    rng = np.random.default_rng(7)
    scans = [(np.where(rng.random(LASER_BEAMS) < 0.2, np.inf, rng.uniform(0.3, 7.0, LASER_BEAMS)),
              rng.uniform(0.15, 2.0, 16), Pose(*rng.uniform(3, 7, 2), rng.uniform(-3, 3)))
             for _ in range(10)]
    windows = []
    for _ in range(2):
        grid = LocalGrid(world("4000 4000 8000 4000"))
        for t, (laser, sonar, pose) in enumerate(scans):
            grid.add_laser(laser, pose, 0.1 * t)
            grid.add_sonar(sonar, pose, 0.1 * t)
        windows.append(grid.window((5.0, 5.0), 0.95))
    assert np.array_equal(windows[0].occ, windows[1].occ)
    assert windows[0].occ.any()


# ------------------------------------------------------------------------------- navigator hooks
def test_update_places_the_scan_with_the_estimate_at_its_own_pose():
    ranges = no_laser()
    ranges[180] = 1.0
    frame = SensorFrame(cycle=5, time=0.5, odometry=Pose(1.0, 0.0, 0.0), velocity=(0.0, 0.0),
                        laser=LaserScan(ranges, 0.4, Pose(0.8, 0.0, 0.0)), laser_ok=True,
                        sonar=no_sonar())
    shift = Pose(4.0, 3.0, math.pi / 2)          # estimate = shift composed with odometry

    def estimate_at(p: Pose) -> Pose:
        return shift.compose(p.x, p.y, p.theta)

    grid = LocalGrid(world())
    grid.update(frame, estimate_at)
    assert grid.time == 0.5
    # scan pose (0.8, 0, 0) -> map (4.0, 3.8, 90 deg); the return 1 m ahead is (4.0, 4.8)
    assert occupied_world_cells(grid.window((4.0, 4.0), grid.time), "sensor_occ") == \
        {lattice(4.0, 4.8)}


def test_update_without_laser_or_sonar_adds_nothing():
    frame = SensorFrame(cycle=1, time=0.1, odometry=Pose(5.0, 5.0, 0.0), velocity=(0.0, 0.0),
                        laser=LaserScan(np.full(LASER_BEAMS, 1.0), 0.1, Pose(5.0, 5.0, 0.0)),
                        laser_ok=False, sonar=None)
    grid = LocalGrid(world())
    grid.update(frame, lambda p: p)
    assert not grid.window((5.0, 5.0), 0.1).sensor_occ.any()


def test_a_pressed_front_bumper_marks_the_obstacle_ahead_for_the_contact_memory():
    grid = LocalGrid(world(), GridConfig(contact_memory_s=5.0))
    grid.time = 2.0
    bumpers = (False, False, True) + (False,) * 7
    grid.mark_contact(Pose(5.0, 5.0, math.pi), bumpers, 0.27)
    cell = lattice(5.0 - 0.245, 5.0)          # a quarter cell inside the robot's circle
    assert cell in occupied_world_cells(grid.window((5.0, 5.0), 6.9), "sensor_occ")
    assert cell not in occupied_world_cells(grid.window((5.0, 5.0), 7.0), "sensor_occ")


def test_occupied_near_sees_a_sensor_obstacle_in_the_clearance_circle():
    ranges = no_laser()
    ranges[180] = 2.0
    grid = LocalGrid(world())
    grid.add_laser(ranges, Pose(5.0, 5.0, 0.0), 0.0)
    assert grid.occupied_near(7.2, 5.0, 0.35)
    assert not grid.occupied_near(7.6, 5.0, 0.35)
    assert not grid.occupied_near(7.2, 5.0, 0.35, which="map")


def test_circle_occupied_counts_a_cell_touching_the_circle():
    grid = LocalGrid(world("5000 5000 5000 5000.1"))  # one tiny wall piece in cell (50, 50)
    win = grid.window((5.0, 5.0), 0.0)
    assert win.circle_occupied(5.3, 5.0, 0.26)        # the cell's edge is 0.25 m away
    assert not win.circle_occupied(5.3, 5.0, 0.24)
    with pytest.raises(ValueError, match="which"):
        win.circle_occupied(5.3, 5.0, 0.3, which="laser")
