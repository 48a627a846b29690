"""Simulator speed on the IAS floor, and the odometry figures of the default error model.

Prints:
- steps per second with laser (200 ms period), sonar and three people walking, driving
  along the corridor and into the rooms (goal: >= 10,000 steps/s, 1,000x real time, one
  core), by the wall clock and by CPU time (``time.process_time``: steadier when the machine
  is loaded); the first run also pays numba's loading of the compiled ray caster;
- the cost of one laser scan and of one sonar reading, and of one physics step;
- the odometry error after a 5 m corridor leg and after a whole tour, over seeds.

Run: ``.venv/bin/python benchmarks/bench_sim.py [--quick]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from simhelpers import drive, ias, path_length, tour_path  # noqa: E402

from core.frames import VelocityCommand  # noqa: E402
from sim.scenario import parse_scenario  # noqa: E402
from sim.simulator import Simulator  # noqa: E402

# three people walking beside the route of the scripted tour (seen, never in the way)
THREE_PEOPLE = """
name = "bench: three people"
[[people]]
path = [[3000, 10450], [20500, 10450]]
speed = 0.7
loop = true
[[people]]
path = [[22500, 9600], [35000, 9600]]
speed = 0.5
loop = true
[[people]]
path = [[20000, 10450], [6000, 10450]]
speed = 0.6
loop = true
"""


def _sim(text: str = "", seed: int = 0) -> Simulator:
    world, waypoints = ias()
    scenario = parse_scenario(text or 'name = "nominal"', waypoints, "bench.toml")
    return Simulator(world, waypoints, scenario, seed)


GOAL_STEPS = 10_000


def steps_per_second() -> tuple[float, float, int]:
    """Steps/s (wall, CPU) of the full simulator with people, driving the whole tour."""
    sim = _sim(THREE_PEOPLE)
    path = tour_path()
    t0, c0 = time.perf_counter(), time.process_time()
    frames = drive(sim, path)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    if sim.truth().contacts:
        print("warning: the scripted tour touched something", file=sys.stderr)
    return len(frames) / dt, len(frames) / dc, len(frames)


def per_call(fn, n: int) -> float:
    """CPU seconds per call of ``fn`` (after one warm-up call)."""
    fn()
    t0 = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer steps and seeds")
    args = ap.parse_args()
    runs = [steps_per_second() for _ in range(1 if args.quick else 3)]
    best = max(r[0] for r in runs)
    best_cpu = max(r[1] for r in runs)
    print(f"simulator, IAS floor, whole tour ({runs[0][2]} steps), laser 200 ms + sonar + "
          f"3 people, pure-pursuit driver included (goal >= {GOAL_STEPS:,} steps/s):")
    for name, rate in (("wall", best), ("CPU ", best_cpu)):
        verdict = "met" if rate >= GOAL_STEPS else "NOT met"
        print(f"  {name} {rate:8,.0f} steps/s ({rate * 0.1:,.0f}x real time, "
              f"{1e3 / rate:.3f} ms/step; goal {GOAL_STEPS:,}: {verdict})")

    sim = _sim(THREE_PEOPLE)
    for _ in range(20):
        sim.step(VelocityCommand(0.4, 0.0))
    pose = sim.truth().pose
    geom = sim._geometry()
    reps = 2000
    t_laser = per_call(lambda: sim.laser.scan(pose, geom, sim._rng_laser), reps)
    t_sonar = per_call(lambda: sim.sonar.ranges(pose, geom, sim._rng_sonar), reps)
    print(f"one laser scan (361 beams, corridor): {t_laser * 1e3:.3f} ms CPU; "
          f"one sonar reading (16 cones x 7 rays): {t_sonar * 1e3:.3f} ms CPU")
    bare = _sim()

    def physics() -> None:
        bare.robot.command(0.0, 0.2)
        bare.robot.advance(0.025, 4)  # as Simulator.step runs the substeps

    t_phys = per_call(physics, reps)
    print(f"one physics step (4 substeps): {t_phys * 1e3:.3f} ms CPU")

    seeds = range(10 if args.quick else 30)
    leg = [(21.6, 9.6), (16.6, 9.6)]
    errs = []
    for s in seeds:
        sim = _sim(seed=s)
        frames = drive(sim, leg)
        t, o = sim.truth().pose, frames[-1].odometry
        errs.append(math.hypot(t.x - o.x, t.y - o.y))
    e = np.array(errs)
    print(f"odometry after a 5 m corridor leg ({len(e)} seeds): mean {e.mean():.3f} m, "
          f"std {e.std():.3f} m, max {e.max():.3f} m (must stay < 0.2 m)")
    path = tour_path()
    terrs, theads = [], []
    for s in list(seeds)[: 3 if args.quick else 6]:
        sim = _sim(seed=s)
        frames = drive(sim, path)
        t, o = sim.truth().pose, frames[-1].odometry
        terrs.append(math.hypot(t.x - o.x, t.y - o.y))
        theads.append(abs(math.degrees(math.remainder(t.theta - o.theta, 2 * math.pi))))
    print(f"odometry after a whole tour ({path_length(path):.0f} m, {len(terrs)} seeds): "
          f"position error min {min(terrs):.2f} m, max {max(terrs):.2f} m; heading error "
          f"{min(theads):.0f}..{max(theads):.0f} deg (must be > 0.5 m)")


if __name__ == "__main__":
    main()
