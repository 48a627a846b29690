"""Navigator speed and quality on the IAS floor.

Prints:
- the navigator's time per 100 ms cycle over the whole tour 2..10 (median, 99th percentile, max),
- the real-time factor of that tour headless, simulator included,
- success rate, mean and worst final error over nominal GoTo runs (every station, several seeds).

Usage: ``python benchmarks/bench_nav.py [--seeds N] [--quick]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from robias_console.legs import run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

SCENARIOS = default_map_dir() / "scenarios"
TOUR = list(range(2, 11))


def timed_tour(scenario: str) -> None:
    session = Session(None, SCENARIOS / f"{scenario}.toml")
    nav = session.navigator
    per_cycle: list[float] = []
    step = nav.step

    def timed(frame):
        t0 = time.perf_counter()
        out = step(frame)
        per_cycle.append(time.perf_counter() - t0)
        return out

    nav.step = timed  # measure the navigator alone, inside the real session loop
    t0 = time.perf_counter()
    results = [run_leg(session, s, max_time_s=600, on_error="resume") for s in TOUR]
    wall = time.perf_counter() - t0
    ms = np.array(per_cycle) * 1e3
    print(f"tour 2..10 ({scenario}): {sum(r.ok for r in results)}/{len(results)} legs OK, "
          f"{session.time:.0f} s simulated in {wall:.1f} s wall: "
          f"{session.time / wall:.0f}x real time")
    print(f"  navigator per cycle over {ms.size} cycles: median {np.median(ms):.2f} ms, "
          f"p99 {np.percentile(ms, 99):.2f} ms, max {ms.max():.2f} ms")


def nominal_quality(seeds: int) -> None:
    errors, headings, ok, n = [], [], 0, 0
    for seed in range(1, seeds + 1):
        for station in TOUR:
            r = run_leg(Session(None, SCENARIOS / "nominal.toml", seed), station, max_time_s=600)
            n += 1
            ok += r.ok
            if r.ok:
                errors.append(r.final_error_m)
                headings.append(r.final_heading_error_deg)
    print(f"nominal GoTo 1 -> 2..10 over seeds 1..{seeds}: {ok}/{n} reached "
          f"({100.0 * ok / n:.0f} %)")
    if errors:
        print(f"  final error: mean {statistics.mean(errors) * 100:.1f} cm, worst "
              f"{max(errors) * 100:.1f} cm; heading: mean {statistics.mean(headings):.2f} deg, "
              f"worst {max(headings):.2f} deg")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds for the nominal runs")
    ap.add_argument("--quick", action="store_true", help="only the nominal tour timing")
    args = ap.parse_args()
    timed_tour("nominal")
    if not args.quick:
        timed_tour("tour_mix")
        nominal_quality(args.seeds)


if __name__ == "__main__":
    main()
