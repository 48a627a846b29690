"""The sonar model of the local grid: what the map and the laser explain, what fades, what
a later cone erases (core.sonarmodel, through core.localgrid's add_sonar)."""

from __future__ import annotations

import math

import numpy as np

from core.frames import LASER_ANGLES, LASER_BEAMS, SONAR_ANGLES_DEG
from core.geometry import Pose
from core.localgrid import GridConfig, LocalGrid
from tests.test_localgrid import lattice, no_laser, no_sonar, occupied_world_cells, world

ROBOT = Pose(5.0, 5.0, 0.0)
K = 3                                        # the low row's +10 deg transducer
AXIS = math.radians(SONAR_ANGLES_DEG[K])
RING = 0.2


def on_cone(bearing_deg: float, r: float = 1.0) -> tuple[float, float]:
    """World point at range ``r`` from transducer K along ``bearing_deg`` (robot frame)."""
    b = math.radians(bearing_deg)
    return (ROBOT.x + RING * math.cos(AXIS) + r * math.cos(b),
            ROBOT.y + RING * math.sin(AXIS) + r * math.sin(b))


def echo(r: float = 1.0) -> np.ndarray:
    ranges = no_sonar()
    ranges[K] = r
    return ranges


def marked(grid: LocalGrid, time: float) -> set[tuple[int, int]]:
    return occupied_world_cells(grid.window((ROBOT.x, ROBOT.y), time), "sensor_occ")


def arc_cells(half_angle_deg: float = 7.5) -> set[tuple[int, int]]:
    axis = SONAR_ANGLES_DEG[K]
    return {lattice(*on_cone(axis + d)) for d in np.linspace(-half_angle_deg, half_angle_deg, 60)}


def test_an_echo_of_what_the_laser_sees_is_not_smeared_over_the_arc():
    # the chair is at the cone's edge (22 deg): the laser has it, where it is
    x, y = on_cone(22.0)
    beam = int(np.argmin(np.abs(LASER_ANGLES - math.atan2(y - ROBOT.y, x - ROBOT.x))))
    laser = no_laser()
    laser[beam] = math.hypot(x - ROBOT.x, y - ROBOT.y)
    grid = LocalGrid(world())
    grid.add_laser(laser, ROBOT, 0.0)
    laser_only = marked(grid, 0.0)
    grid.add_sonar(echo(), ROBOT, 0.0)
    assert marked(grid, 0.0) == laser_only == {lattice(x, y)}
    blind = LocalGrid(world())                 # without the laser the arc is all there is
    blind.add_sonar(echo(), ROBOT, 0.0)
    assert marked(blind, 0.0) & arc_cells()


def test_arc_cells_a_laser_beam_crossed_are_not_marked():
    laser = np.where(LASER_ANGLES <= AXIS, 3.0, np.nan)   # beams up to +10 deg see 3 m free
    grid = LocalGrid(world())
    grid.add_laser(laser, ROBOT, 0.0)
    laser_only = marked(grid, 0.1)
    grid.add_sonar(echo(), ROBOT, 0.1)
    cells = marked(grid, 0.1) - laser_only
    assert cells and cells <= arc_cells()
    assert lattice(*on_cone(SONAR_ANGLES_DEG[K] + 7.5)) in cells     # the side no beam crossed
    assert lattice(*on_cone(SONAR_ANGLES_DEG[K] - 7.5)) not in cells  # the side the laser saw


def test_an_arc_the_laser_saw_wholly_free_is_marked_as_something_it_cannot_see():
    grid = LocalGrid(world())
    grid.add_laser(np.full(LASER_BEAMS, 3.0), ROBOT, 0.0)   # free through the whole arc
    grid.add_sonar(echo(), ROBOT, 0.1)
    ends = {lattice(*on_cone(SONAR_ANGLES_DEG[K] + d)) for d in (-7.5, 0.0, 7.5)}
    assert len(ends) == 3 and ends <= marked(grid, 0.1)


def test_a_cone_reaching_past_a_mark_erases_it():
    grid = LocalGrid(world(), GridConfig(sonar_half_life_s=5.0))
    grid.add_sonar(echo(1.0), ROBOT, 0.0)
    assert marked(grid, 0.1)
    grid.add_sonar(echo(1.4), ROBOT, 0.1)                  # now it reads past the old arc
    cells = marked(grid, 0.1)
    assert cells and not cells & arc_cells()


def test_the_other_rows_longer_reading_does_not_erase_a_mark():
    ranges = echo(1.0)
    ranges[K + 8] = np.inf                     # the high row, same angle, sees over the bench
    grid = LocalGrid(world(), GridConfig(sonar_half_life_s=0.5, sonar_confirm_cap=8.0))
    for k in range(10):
        grid.add_sonar(ranges, ROBOT, 0.1 * k)
    # the low row's echoes add up (an erased mark would start again from one echo each cycle)
    assert arc_cells() & marked(grid, 0.9 + 1.0)
