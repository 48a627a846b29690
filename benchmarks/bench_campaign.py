"""Campaign throughput on a local Dask cluster, and what 500 nominal tours take.

Runs one family of a campaign spec (by default the nightly spec's ``nominal`` family: the
whole tour 2..10 on the bare map) for a few seeds, once per worker count, each time into a
fresh output folder, and prints:

* the cluster's start (wall time until ``robias campaign`` reports it up) and the CPU time a
  worker process spends importing what a run needs (measured in a fresh interpreter);
* runs per minute (wall time from the cluster being up to the last result, as
  ``robias campaign`` reports it) and the mean CPU time of a run in its worker;
* the overhead of a run outside its tour: in the worker (the run's wall time minus its legs'
  wall times: temporary folder, scenario, session, teardown) and around it (client, Dask,
  result writing: the workers' wall time not spent in runs, per run);
* the extrapolation to 500 tours with today's tour speed, next to the goal (issue 15: under
  10 minutes on this machine's 2 cores): from CPU time (the machine's cores free for the
  campaign) and from the wall time measured now (with whatever else the machine runs).

On a machine shared with other work the wall figures move with the load: quote the CPU ones.

Usage: ``python benchmarks/bench_campaign.py [--spec FILE] [--family NAME|all] [--seeds A..B]
[--workers 1 2]``
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from robias_console.campaign.plan import plan_runs
from robias_console.campaign.runner import run_campaign
from robias_console.campaign.spec import load_spec, parse_seeds
from robias_console.mapfiles import load_map
from robias_console.paths import default_map_dir

GOAL_RUNS = 500
GOAL_MINUTES = 10.0

WORKER_IMPORTS = ("import time; t = time.process_time(); "
                  "import robias_console.campaign.execute, robias_console.session, "
                  "robias_console.commands._run, robias_console.legs; "
                  "print(time.process_time() - t)")
"""What a worker imports for its first run (the task's modules, the navigator, the simulator
and its compiled kernels), timed in CPU seconds."""


def worker_import_cpu() -> float:
    out = subprocess.run([sys.executable, "-c", WORKER_IMPORTS], capture_output=True,
                         text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, default=default_map_dir() / "campaigns" / "nightly.toml")
    ap.add_argument("--family", default="nominal", help="the family to run, or all")
    ap.add_argument("--seeds", default="1..6")
    ap.add_argument("--workers", type=int, nargs="+", default=[2])
    args = ap.parse_args()
    md = default_map_dir()
    files = load_map(md)
    campaign = load_spec(args.spec, files, md).with_seeds(parse_seeds(args.seeds, "--seeds"))
    if args.family != "all":
        fams = tuple(f for f in campaign.families if f.name == args.family)
        if not fams:
            sys.exit(f"no family {args.family!r} in {args.spec}")
        campaign = dataclasses.replace(campaign, families=fams)
    imports = worker_import_cpu()
    print(f"worker process: imports for its first run {imports:.2f} s CPU (once per worker)")
    rates: dict[int, float] = {}
    for n in args.workers:
        with tempfile.TemporaryDirectory(prefix="bench-campaign-") as tmp:
            out = Path(tmp)
            runs = plan_runs(campaign, files, out, str(out))
            t0 = [0.0, time.perf_counter()]

            def started(_p, t0=t0) -> None:
                t0[0] = time.perf_counter()

            results = run_campaign(campaign.name, runs, out, workers=n, on_start=started)
            wall = time.perf_counter() - t0[0]
            cluster_s = t0[0] - t0[1]
        rates[n] = 60.0 * len(results) / wall
        legs = sum(len(r["legs"]) for r in results)
        cpu = [r["cpu_time_s"] for r in results if r.get("cpu_time_s") is not None]
        run_wall = [r["wall_time_s"] for r in results if r.get("wall_time_s") is not None]
        in_worker = [r["wall_time_s"] - sum(leg["wall_time_s"] or 0.0 for leg in r["legs"])
                     for r in results if r.get("wall_time_s") is not None]
        around = (wall * n - sum(run_wall)) / max(len(results), 1)
        print(f"{n} worker(s): {len(results)} runs ({legs} legs) in {wall:.1f} s = "
              f"{rates[n]:.2f} runs per minute (cluster up in {cluster_s:.1f} s)", flush=True)
        if not cpu:
            continue
        mean_cpu = statistics.mean(cpu)
        print(f"  a run: {mean_cpu:.2f} s CPU in its worker (median {statistics.median(cpu):.2f},"
              f" max {max(cpu):.2f}); {statistics.mean(run_wall):.2f} s wall")
        print(f"  overhead outside the tour, per run: {statistics.mean(in_worker) * 1000:.0f} ms"
              f" in the worker (setup, teardown), {around * 1000:.0f} ms around it (client, "
              f"Dask, results, each worker's imports for its first run: wall time of the "
              f"workers not in runs)")
        cores = min(n, 2)
        est_cpu = (cluster_s + imports + GOAL_RUNS * mean_cpu / cores) / 60.0
        est_wall = (cluster_s + GOAL_RUNS * wall / len(results)) / 60.0
        print(f"  {GOAL_RUNS} such runs on {n} worker(s): {est_cpu:.1f} min from CPU time "
              f"({cores} free cores), {est_wall:.1f} min at today's measured rate "
              f"(goal {GOAL_MINUTES:g} min)")
    base = rates.get(1)
    if base:
        for n, r in rates.items():
            if n != 1:
                print(f"speed-up of {n} workers over 1: {r / base:.2f}x")


if __name__ == "__main__":
    main()
