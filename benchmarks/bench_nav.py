"""Navigator speed and quality on the IAS floor.

Prints:
- the navigator's time per 100 ms cycle over the whole tour 2..10 (median, 99th percentile, max),
  as wall time and as CPU time of the thread (less disturbed by other processes),
- the real-time factor of that tour headless, simulator included (by wall time and by the
  process's CPU time, which a machine shared with other work disturbs less), next to its goal,
- success rate, mean and worst final error over nominal GoTo runs (every station, several seeds).

- with ``--digest``: a SHA-256 of every navigator output (and simulator truth) over the tour
  2..10 of several scenarios, closed loop: two versions of the code that print the same digests
  behave bit for bit the same (the golden replays cover three short runs only).
- with ``--replay FILE``: the navigator's CPU time per cycle over a recording's inputs (its
  frames and the navigator's commands), open loop: the same frames whatever the code does,
  so two versions of the code compare on equal terms (run it with each on ``PYTHONPATH``,
  on a recording both can read); best and mean of ``--passes`` passes.

Usage: ``python benchmarks/bench_nav.py [--seeds N] [--quick | --tours] [--digest]
[--replay FILE [--passes K]]``
"""

from __future__ import annotations

import argparse
import hashlib
import statistics
import time
from pathlib import Path

import numpy as np

from robias_console.legs import run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

SCENARIOS = default_map_dir() / "scenarios"
TOUR = list(range(2, 11))
TOUR_GOALS = {"nominal": 300, "tour_mix": 200}
"""Issue 15's goals for the tour's real-time factor, simulator included."""


def timed_tour(scenario: str) -> None:
    session = Session(None, SCENARIOS / f"{scenario}.toml")
    nav = session.navigator
    per_cycle: list[float] = []
    cpu: list[float] = []
    step = nav.step

    def timed(frame):
        t0, c0 = time.perf_counter(), time.thread_time()
        out = step(frame)
        cpu.append(time.thread_time() - c0)
        per_cycle.append(time.perf_counter() - t0)
        return out

    nav.step = timed  # measure the navigator alone, inside the real session loop
    t0, c0 = time.perf_counter(), time.process_time()
    results = [run_leg(session, s, max_time_s=600, on_error="resume") for s in TOUR]
    wall, spent = time.perf_counter() - t0, time.process_time() - c0
    goal = TOUR_GOALS.get(scenario)
    print(f"tour 2..10 ({scenario}): {sum(r.ok for r in results)}/{len(results)} legs OK, "
          f"{session.time:.0f} s simulated in {wall:.1f} s wall, {spent:.2f} s CPU: "
          f"{session.time / wall:.0f}x real time (wall), {session.time / spent:.0f}x (CPU)"
          + (f"; goal >= {goal}x" if goal else ""))
    for what, values in (("wall", per_cycle), ("CPU", cpu)):
        ms = np.array(values) * 1e3
        print(f"  navigator per cycle over {ms.size} cycles ({what}): median "
              f"{np.median(ms):.3f} ms (goal <= 0.25), mean {ms.mean():.3f} ms, p99 "
              f"{np.percentile(ms, 99):.3f} ms (goal <= 2), max {ms.max():.2f} ms")


DIGEST_SCENARIOS = ("nominal", "tour_mix", "people", "obstacles", "corridor_blocked")


def digest(scenario: str) -> str:
    """SHA-256 of the reprs (exact floats) of every cycle's navigator output and truth."""
    session = Session(None, SCENARIOS / f"{scenario}.toml")
    h = hashlib.sha256()
    session.add_listener(lambda rec: h.update(repr((rec.output, rec.truth)).encode()))
    results = [run_leg(session, s, max_time_s=600, on_error="resume") for s in TOUR]
    print(f"digest {scenario}: {h.hexdigest()[:16]} ({session.cycle} cycles, "
          f"{sum(r.ok for r in results)}/{len(results)} legs OK)", flush=True)
    return h.hexdigest()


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


def _navigator_commands(nav, world, command) -> None:
    """Hand a recorded command to the navigator (world changes do not matter open loop)."""
    from core.interpoints import parse_interpoints

    a = command.args
    if command.kind == "goto":
        nav.goto(int(a["station"]))
    elif command.kind == "resume":
        nav.resume(bool(a["proceed"]))
    elif command.kind == "stop":
        nav.stop()
    elif command.kind == "waypoints":
        nav.set_waypoints(parse_interpoints(a["text"], world))


def replayed(path: Path, passes: int) -> None:
    from core.interpoints import parse_interpoints
    from core.navigator import NavConfig, Navigator
    from core.world import parse_world
    from robias_console.recording.reader import read_recording

    rec = read_recording(path)
    world = parse_world(rec.world_text)
    waypoints = parse_interpoints(rec.interpoints_text, world)
    totals = []
    for k in range(passes):
        nav = Navigator(world, waypoints, NavConfig.from_dict(rec.nav_config))
        spent = 0.0
        for c in rec.cycles:
            for command in c.commands:
                _navigator_commands(nav, world, command)
            c0 = time.thread_time()
            nav.step(c.frame)
            spent += time.thread_time() - c0
        totals.append(spent / len(rec.cycles) * 1e3)
        print(f"  pass {k + 1}/{passes}: {totals[-1]:.3f} ms per cycle", flush=True)
    print(f"{path.name}: navigator CPU per cycle over {len(rec.cycles)} recorded cycles: best "
          f"{min(totals):.3f} ms, mean {statistics.mean(totals):.3f} ms ({passes} passes)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds for the nominal runs")
    ap.add_argument("--quick", action="store_true", help="only the nominal tour timing")
    ap.add_argument("--tours", action="store_true",
                    help="only the timings of the nominal and tour_mix tours (no GoTo runs)")
    ap.add_argument("--digest", action="store_true",
                    help="only the bit-identity digests of the closed-loop tours")
    ap.add_argument("--replay", type=Path, metavar="FILE",
                    help="only the navigator's CPU time over this recording's inputs")
    ap.add_argument("--passes", type=int, default=3, help="passes over the recording")
    args = ap.parse_args()
    if args.replay is not None:
        if not args.replay.is_file():
            ap.error(f"{args.replay}: no such recording")
        from robias_console.recording.reader import RecordingError

        try:
            replayed(args.replay, max(args.passes, 1))
        except RecordingError as exc:
            ap.error(str(exc))
        return
    if args.digest:
        for scenario in DIGEST_SCENARIOS:
            digest(scenario)
        return
    timed_tour("nominal")
    if not args.quick:
        timed_tour("tour_mix")
        if not args.tours:
            nominal_quality(args.seeds)


if __name__ == "__main__":
    main()
