"""Same world, scenario, seed and commands give bit-identical frames."""

from __future__ import annotations

import numpy as np
from simhelpers import SCENARIOS, ias

from core.frames import VelocityCommand
from sim.scenario import load_scenario
from sim.simulator import Simulator


def _commands(n: int) -> list[VelocityCommand]:
    rng = np.random.default_rng(123)
    return [VelocityCommand(float(v), float(w))
            for v, w in zip(rng.uniform(-0.2, 0.8, n), rng.uniform(-1.0, 1.0, n), strict=True)]


def _run(seed: int, name: str = "tour_mix.toml", n: int = 250):
    world, waypoints = ias()
    sim = Simulator(world, waypoints, load_scenario(SCENARIOS / name, waypoints), seed)
    return [sim.step(c) for c in _commands(n)], sim.truth()


def _same(a, b) -> bool:
    if a.laser is None or b.laser is None:
        laser_same = a.laser is b.laser
    else:
        laser_same = (a.laser.ranges.tobytes() == b.laser.ranges.tobytes()
                      and a.laser.pose == b.laser.pose and a.laser.stamp == b.laser.stamp)
    return (laser_same and a.sonar.tobytes() == b.sonar.tobytes() and a.odometry == b.odometry
            and a.velocity == b.velocity and a.bumpers == b.bumpers and a.time == b.time
            and a.cycle == b.cycle and a.laser_ok == b.laser_ok)


def test_same_inputs_give_bit_identical_frames():
    first, truth1 = _run(seed=5)
    second, truth2 = _run(seed=5)
    assert all(_same(a, b) for a, b in zip(first, second, strict=True))
    assert truth1 == truth2


def test_another_seed_gives_other_noise_but_the_same_physics():
    first, truth1 = _run(seed=5, name="people.toml")
    other, truth2 = _run(seed=6, name="people.toml")
    assert first[-1].odometry != other[-1].odometry
    assert first[0].sonar.tobytes() != other[0].sonar.tobytes()
    assert truth1.pose == truth2.pose  # the noise is in the sensors, not in the world
