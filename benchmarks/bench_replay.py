"""Replay-check speed on the golden recordings and bytes per minute of recording.

    python benchmarks/bench_replay.py [--minutes M] [--profile N]

Prints, for every ``recordings/*.mcap``: cycles, read time (as ``robias replay --check``
reads: outputs kept as bytes), check time (best of 3), the check speed in multiples of real
time (wall clock and CPU time; goal: at least 500x, judged on CPU time, the steadier figure on
a loaded machine) and read + check on CPU; then where the check's CPU goes per cycle: the
replayed session's step (the navigator, fed the recorded frame), the comparison, the session's
setup (parsing its files, the navigator's maps) once, and the navigator's share of the check;
and what the check would reach with the navigator at the cycle cost issue 15 aims for (median
0.25 ms, :data:`NAV_GOAL_MS`): every cycle at 0.25 ms, and every cycle faster in the same
proportion so that the median is 0.25 ms (the mean stays above the median); and the mean
cost per cycle the navigator must reach for the check to make the goal. Then the bytes
per minute of the goldens and of a longer scripted session (GoTo 2, 3, 10, 7, ... for M
simulated minutes, default 5; 0 skips it) with the compressed share of each channel.
``--profile N`` prints the N top entries (own time) of a cProfile of read + check of each
golden recording.
"""

from __future__ import annotations

import argparse
import collections
import statistics
import sys
import tempfile
import time
from pathlib import Path

import zstandard
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader

from core.frames import CYCLE_S
from robias_console.recording.check import _compare_outputs, check, replay_session
from robias_console.recording.reader import read_recording
from robias_console.recording.writer import Recorder
from robias_console.session import Session

GOAL_X = 500.0
"""Replay check speed goal, multiples of real time."""

NAV_GOAL_MS = 0.25
"""The navigator's cycle cost issue 15 aims for (median, ms): the projection's assumption."""

ROOT = Path(__file__).resolve().parent.parent / "recordings"


def split(rec) -> tuple[float, float]:
    """CPU seconds spent in the session's step (the navigator) and in the comparison, over
    one check, each timed as a batch (the CPU clock costs microseconds a reading): the steps
    of a fresh session first, then the comparisons of the outputs they gave."""
    session = replay_session(rec, simulate=False)
    outs = []
    c0 = time.process_time()
    for c in rec.inputs:
        for cmd in c.commands:
            session.submit(cmd)
        outs.append(session.step(c.frame).output)
    c1 = time.process_time()
    for c, stored, out in zip(rec.inputs, rec.stored, outs, strict=True):
        _compare_outputs(c.cycle, stored, out)
    return c1 - c0, time.process_time() - c1


def step_times(rec) -> list[float]:
    """CPU seconds of each session step (the navigator) over the recording, each cycle
    timed on its own (a reading of the CPU clock costs about 2 us, under 1 % of a step)."""
    session = replay_session(rec, simulate=False)
    times = []
    for c in rec.inputs:
        for cmd in c.commands:
            session.submit(cmd)
        t0 = time.process_time()
        session.step(c.frame)
        times.append(time.process_time() - t0)
    return times


def _read_cpu(path: Path) -> float:
    c0 = time.process_time()
    read_recording(path, lazy=True)
    return time.process_time() - c0


def bench_check(path: Path) -> None:
    t0, c0 = time.perf_counter(), time.process_time()
    rec = read_recording(path, lazy=True)  # as robias replay --check reads
    t_read, c_first = time.perf_counter() - t0, time.process_time() - c0
    c_read = min(_read_cpu(path) for _ in range(3))
    times, cpu, parts, setups, steps = [], [], [], [], []
    for _ in range(3):  # each figure in every round: a load on the machine touches them alike
        t0, c0 = time.perf_counter(), time.process_time()
        result = check(rec)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        if not result.ok:
            print(f"  {path.name:30s} STALE (regenerate with benchmarks/make_golden.py): "
                  f"{result.difference.describe()}")
            return
        parts.append(split(rec))
        setups.append(_setup_cpu(rec))
        steps.append(step_times(rec))
    t_check, c_check = min(times), min(cpu)
    t_nav, t_cmp = min(parts)
    c_setup = min(setups)
    median = min(statistics.median(s) for s in steps)
    ratio = min(statistics.fmean(s) / statistics.median(s) for s in steps)
    n = len(rec.inputs)
    sim_s = n * CYCLE_S
    verdict = "met" if sim_s / c_check >= GOAL_X else "NOT met"
    print(f"  {path.name:30s} {n:5d} cycles {sim_s:6.1f} s  read {t_read:5.3f} s  "
          f"check {t_check:5.2f} s = {sim_s / t_check:5.0f}x real time "
          f"(CPU {sim_s / c_check:4.0f}x, goal {GOAL_X:.0f}x: {verdict}; read+check "
          f"CPU {sim_s / (c_read + c_check):4.0f}x)")
    rest = c_setup + t_cmp  # all of the check but the navigator
    print(f"  {'':30s} CPU: navigator (session step) {1e3 * t_nav / n:.3f} ms a cycle "
          f"(median {1e3 * median:.3f} ms), comparison {1e6 * t_cmp / n:.0f} us a cycle, "
          f"session setup {1e3 * c_setup:.0f} ms once: the navigator is "
          f"{100 * t_nav / (t_nav + rest):.0f} % of the check; reading the file "
          f"{1e6 * c_read / n:.0f} us a cycle ({1e6 * c_first / n:.0f} us the first time)")
    flat = rest + n * NAV_GOAL_MS / 1e3
    scaled = rest + n * NAV_GOAL_MS / 1e3 * ratio
    print(f"  {'':30s} with the navigator at {NAV_GOAL_MS} ms every cycle: check "
          f"{sim_s / flat:4.0f}x (CPU), read+check {sim_s / (flat + c_read):4.0f}x; at median "
          f"{NAV_GOAL_MS} ms (mean/median {ratio:.2f} as now): check {sim_s / scaled:4.0f}x; "
          f"without any navigator: check {sim_s / rest:5.0f}x; {GOAL_X:.0f}x needs the "
          f"navigator at {1e3 * (sim_s / GOAL_X - rest) / n:.3f} ms a cycle (mean)")


def _setup_cpu(rec) -> float:
    """CPU seconds of making the replayed session (parsing its files, the navigator's maps)."""
    c0 = time.process_time()
    replay_session(rec, simulate=False)
    return time.process_time() - c0


def channel_shares(path: Path) -> list[tuple[str, int]]:
    """Bytes of each channel's messages compressed on their own with zstd (an estimate of
    its share of the file)."""
    topics, data = {}, collections.defaultdict(list)
    with open(path, "rb") as f:
        for r in StreamReader(f).records:
            if isinstance(r, Channel):
                topics[r.id] = r.topic
            elif isinstance(r, Message):
                data[topics[r.channel_id]].append(r.data)
    sizes = [(t, len(zstandard.compress(b"".join(d)))) for t, d in data.items()]
    return sorted(sizes, key=lambda x: -x[1])


def long_session(minutes: float, folder: Path) -> Path:
    path = folder / "long.mcap"
    s = Session()
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    stations = [2, 3, 10, 7, 8, 9, 4, 5, 6]
    end = int(round(minutes * 60 / CYCLE_S))
    i = 0
    s.goto(stations[0])
    while s.cycle < end:
        rec = s.step()
        if rec.output.outcome is not None:
            if not rec.output.outcome.ok:
                s.resume(False)
            i += 1
            s.goto(stations[i % len(stations)])
    r.close(s.outcomes)
    return path


def profile(path: Path, top: int) -> None:
    """The ``top`` entries by own time of a cProfile of reading ``path`` and checking it."""
    import cProfile
    import io
    import pstats

    read_recording(path, lazy=True)  # imports and first calls out of the way
    prof = cProfile.Profile()
    prof.enable()
    check(read_recording(path, lazy=True))
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    print(f"profile of read + check, {path.name} (own time, top {top}):")
    lines = out.getvalue().splitlines()
    start = next(i for i, line in enumerate(lines) if line.lstrip().startswith("ncalls"))
    for line in lines[start:start + top + 1]:
        print("  " + line.replace(str(ROOT.parent) + "/", ""))


def per_minute(path: Path) -> float:
    rec = read_recording(path, lazy=True)
    return rec.file_size / (len(rec.inputs) * CYCLE_S / 60.0)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=5.0,
                    help="simulated minutes of the scripted session (0: none)")
    ap.add_argument("--profile", type=int, default=0, metavar="N",
                    help="print the N top entries of a profile of read + check per recording")
    args = ap.parse_args(argv)
    files = sorted(ROOT.glob("*.mcap"))
    print(f"replay check speed (best of 3; goal >= {GOAL_X:.0f}x real time, CPU)")
    for p in files:
        bench_check(p)
    if args.profile:
        for p in files:
            profile(p, args.profile)
    print("bytes per minute of recording")
    for p in files:
        print(f"  {p.name:30s} {p.stat().st_size / 1e3:7.1f} kB  {per_minute(p) / 1e3:6.0f} kB/min")
    if args.minutes <= 0:
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        path = long_session(args.minutes, Path(tmp))
        wall = time.perf_counter() - t0
        bpm = per_minute(path)
        print(f"  {args.minutes:.0f}-minute scripted session: {path.stat().st_size / 1e6:.2f} MB, "
              f"{bpm / 1e3:.0f} kB/min -> {10 * bpm / 1e6:.1f} MB per 10 minutes "
              f"(recorded in {wall:.1f} s wall)")
        shares = channel_shares(path)
        total = sum(n for _, n in shares)
        print("  channel shares (each channel compressed alone):")
        for topic, n in shares:
            if n / total >= 0.005:
                print(f"    {topic:18s} {100 * n / total:5.1f} %  {n / 1e3:8.1f} kB")
        bench_check(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
