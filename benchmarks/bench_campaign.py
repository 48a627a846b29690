"""Campaign throughput on a local Dask cluster: runs per minute with 1 and with N workers.

Runs the same subset of a campaign spec (by default the nightly one, seeds 1..2: 14 tours)
once per worker count, each time into a fresh output folder, and prints the runs per minute
of each and the speed-up over 1 worker. Wall time from the cluster being up to the last
result, as ``robias campaign`` reports it. On a machine shared with other work the figures
move with the load: say so when you quote them.

Usage: ``python benchmarks/bench_campaign.py [--spec FILE] [--seeds A..B] [--workers 1 2]``
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from robias_console.campaign.plan import plan_runs
from robias_console.campaign.runner import run_campaign
from robias_console.campaign.spec import load_spec, parse_seeds
from robias_console.mapfiles import load_map
from robias_console.paths import default_map_dir


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, default=default_map_dir() / "campaigns" / "nightly.toml")
    ap.add_argument("--seeds", default="1..2")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    md = default_map_dir()
    files = load_map(md)
    campaign = load_spec(args.spec, files, md).with_seeds(parse_seeds(args.seeds, "--seeds"))
    rates: dict[int, float] = {}
    for n in args.workers:
        with tempfile.TemporaryDirectory(prefix="bench-campaign-") as tmp:
            out = Path(tmp)
            runs = plan_runs(campaign, files, out, str(out))
            t0 = [0.0]

            def started(_p, t0=t0) -> None:
                t0[0] = time.perf_counter()

            results = run_campaign(campaign.name, runs, out, workers=n, on_start=started)
            wall = time.perf_counter() - t0[0]
        rates[n] = 60.0 * len(results) / wall
        legs = sum(len(r["legs"]) for r in results)
        print(f"{n} worker(s): {len(results)} runs ({legs} legs) in {wall:.1f} s = "
              f"{rates[n]:.2f} runs per minute", flush=True)
    base = rates.get(1)
    if base:
        for n, r in rates.items():
            if n != 1:
                print(f"speed-up of {n} workers over 1: {r / base:.2f}x")


if __name__ == "__main__":
    main()
