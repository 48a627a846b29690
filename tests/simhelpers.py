"""Test helpers for the simulator: the IAS map, small worlds, and a pure-pursuit driver.

The driver steers on the *true* pose (the navigator does not exist in these tests): it is
a way to move the simulated robot along a polyline, not a model of the navigation.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

from core.frames import SensorFrame, VelocityCommand
from core.geometry import wrap_angle
from core.interpoints import Waypoints, parse_interpoints
from core.world import World, parse_world
from sim.scenario import Scenario, parse_scenario
from sim.simulator import Simulator

ROOT = Path(__file__).resolve().parents[1]
IAS = ROOT / "maps" / "ias"
SCENARIOS = IAS / "scenarios"

# A whole tour along the waypoint graph of maps/ias/interpoints.txt, every station visited,
# back to the start (point numbers).
TOUR = (1, 32, 33, 43, 2, 43, 45, 3, 45, 43, 33, 34, 42, 44, 10, 44, 42, 41, 40, 46, 9, 46, 40,
        39, 7, 8, 7, 38, 4, 5, 6, 5, 4, 38, 37, 36, 35, 34, 33, 32, 1)


@lru_cache(maxsize=1)
def ias() -> tuple[World, Waypoints]:
    """The IAS world and waypoints, parsed once."""
    world = parse_world((IAS / "Ias.wld").read_text(encoding="utf-8"))
    waypoints = parse_interpoints((IAS / "interpoints.txt").read_text(encoding="utf-8"), world)
    return world, waypoints


def ias_sim(scenario_text: str = "", seed: int = 0) -> Simulator:
    """A simulator on the IAS floor with a scenario given as TOML text."""
    world, waypoints = ias()
    scenario = parse_scenario(scenario_text, waypoints, source="test.toml") if scenario_text \
        else Scenario.default()
    return Simulator(world, waypoints, scenario, seed)


def box_world(width_mm: int = 10000, height_mm: int = 10000, extra: str = "",
              start: tuple[float, float, float] = (5000, 5000, 0)) -> World:
    """A walled rectangle with optional extra world lines and a start position."""
    text = (f"width {width_mm}\nheight {height_mm}\n0 0 {width_mm} 0\n{width_mm} 0 {width_mm} "
            f"{height_mm}\n{width_mm} {height_mm} 0 {height_mm}\n0 {height_mm} 0 0\n{extra}\n"
            f"position {start[0]} {start[1]} {start[2]}\n")
    return parse_world(text)


def tour_path(points: tuple[int, ...] = TOUR) -> list[tuple[float, float]]:
    """The waypoint coordinates (m) of a sequence of point numbers."""
    _, waypoints = ias()
    return [(waypoints.points[n].x, waypoints.points[n].y) for n in points]


def path_length(path: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in zip(path, path[1:], strict=False))


def drive(sim: Simulator, path: list[tuple[float, float]], speed: float = 0.4,
          tolerance: float = 0.1, max_steps: int = 20000) -> list[SensorFrame]:
    """Drive along ``path`` (m) by pure pursuit on the true pose; return all frames.

    Turns on the spot when the next point is more than 60 degrees off the heading, and
    stops within ``tolerance`` of the last point.
    """
    frames: list[SensorFrame] = []
    i = 1
    for _ in range(max_steps):
        pose = sim.truth().pose
        gx, gy = path[i]
        d = math.hypot(gx - pose.x, gy - pose.y)
        last = i == len(path) - 1
        if d < (tolerance if last else 0.3):
            if last:
                break
            i += 1
            continue
        alpha = wrap_angle(math.atan2(gy - pose.y, gx - pose.x) - pose.theta)
        if abs(alpha) > math.radians(60.0):
            cmd = VelocityCommand(0.0, math.copysign(math.radians(60.0), alpha))
        else:
            v = min(speed, 0.8 * d + 0.05) if last else speed
            cmd = VelocityCommand(v, max(-1.2, min(1.2, 2.5 * alpha)))
        frames.append(sim.step(cmd))
    for _ in range(10):  # come to rest
        frames.append(sim.step(VelocityCommand(0.0, 0.0)))
    return frames


def run(sim: Simulator, cmd: VelocityCommand, steps: int) -> list[SensorFrame]:
    """Apply one command for ``steps`` cycles."""
    return [sim.step(cmd) for _ in range(steps)]
