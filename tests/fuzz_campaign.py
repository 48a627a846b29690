"""The hardening campaign: many mutated map files, scenarios and damaged recordings through
the real commands, counting how each ended.

Run it (it is not collected by pytest)::

    python tests/fuzz_campaign.py --maps 20000 --scenarios 500 --recordings 500 \\
        --out /tmp/robias-campaign

Each input goes through the ``robias`` command line in this process (Typer's runner):

* map files (world and waypoint files, alternately): ``robias validate FILE``; every 10th
  also ``robias plan 1 2 --map DIR`` and every 200th ``robias goto 2 --map DIR --max-time 5``;
* scenarios: ``robias goto 2 --scenario FILE --max-time 5`` (exit 1, an ERROR or the time
  running out, counts as accepted: the scenario ran);
* damaged recordings: ``robias info FILE`` and ``robias replay FILE --check``.

An input is *accepted* (exit 0), a *clean error* (a documented exit code, 1 or 2, with a
``robias: error:`` or diagnostic message and no traceback), *undetected* (a damaged
recording both commands accepted without reporting damage), a *traceback* (any other
exception, or an undocumented exit code), a *warning* (a Python warning, e.g. numpy's
RuntimeWarning, was emitted) or a *hang* (it ran longer than ``--limit`` seconds; stopped by
SIGALRM). Inputs that gave a traceback or hung are kept in ``--out`` with the command and
the error, so each can be replayed. The run is seeded: the same seed gives the same inputs.
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import signal
import sys
import time
import traceback
import warnings
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from typer.testing import CliRunner  # noqa: E402

from robias_console.cli import app  # noqa: E402
from tests.fuzzhelpers import damage_recording, mutate_scenario, mutate_text  # noqa: E402

MAP = ROOT / "maps" / "ias"
DOCUMENTED = {"validate": (0, 1, 2), "plan": (0, 1, 2), "goto": (0, 1, 2), "info": (0, 2),
              "replay": (0, 1, 2)}


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


class Tally:
    """Counts per input kind, and the inputs that failed."""

    def __init__(self, out: Path):
        self.counts: dict[str, Counter] = {}
        self.out = out
        self.started: dict[str, float] = {}
        self.seconds: Counter = Counter()

    def record(self, kind: str, outcome: str, args: list[str], blob: Path | None,
               detail: str = "") -> None:
        self.counts.setdefault(kind, Counter())[outcome] += 1
        if outcome in ("traceback", "hang", "warning"):
            n = sum(self.counts[kind][o] for o in ("traceback", "hang", "warning"))
            if n <= 50:
                keep = self.out / "failures" / f"{kind}-{outcome}-{n}"
                keep.mkdir(parents=True, exist_ok=True)
                if blob is not None and blob.exists():
                    if blob.is_dir():
                        shutil.copytree(blob, keep / blob.name, dirs_exist_ok=True)
                    else:
                        shutil.copy(blob, keep / blob.name)
                (keep / "command.txt").write_text(" ".join(args) + "\n\n" + detail)


def run_one(args: list[str], limit: float, accept: tuple[int, ...] = (0,)) -> tuple[str, str]:
    """Run ``robias ARGS`` in-process; the outcome and a detail (error text). Exit codes in
    ``accept`` count as accepted."""
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = CliRunner().invoke(app, args)
    except Hang:
        return "hang", f"longer than {limit} s"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    exc = result.exception
    if isinstance(exc, Hang):
        return "hang", f"longer than {limit} s"
    if exc is not None and not isinstance(exc, SystemExit):
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        return "traceback", tb
    if "Traceback" in result.output:
        return "traceback", result.output[-4000:]
    if result.exit_code not in DOCUMENTED[args[0]]:
        return "traceback", f"undocumented exit code {result.exit_code}\n{result.output[-2000:]}"
    if caught:
        return "warning", "\n".join(f"{w.category.__name__}: {w.message}" for w in caught[:5])
    if result.exit_code in accept:
        return "accepted", ""
    text = result.output
    if "error" not in text and "Invalid value" not in text and "DIFFERENT" not in text:
        return "traceback", f"exit {result.exit_code} without a message\n{text[-2000:]}"
    return "clean error", ""


def campaign_maps(n: int, rng: random.Random, work: Path, tally: Tally, limit: float,
                  progress) -> None:
    world, points = (MAP / "Ias.wld").read_text(), (MAP / "interpoints.txt").read_text()
    folder = work / "map"
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(n):
        (folder / "Ias.wld").write_text(world)
        (folder / "interpoints.txt").write_text(points)
        target = folder / ("Ias.wld" if i % 2 == 0 else "interpoints.txt")
        base = world if i % 2 == 0 else points
        target.write_bytes(mutate_text(base, rng).encode("utf-8", "surrogatepass"))
        runs = [["validate", str(target)]]
        if i % 10 == 0:
            runs.append(["plan", "1", "2", "--map", str(folder)])
        if i % 200 == 0:
            runs.append(["goto", "2", "--map", str(folder), "--max-time", "5"])
        worst = "accepted"
        for args in runs:
            outcome, detail = run_one(args, limit)
            if outcome in ("traceback", "hang", "warning"):
                tally.record("map file", outcome, args, folder, detail)
                worst = outcome
                break
            worst = outcome if worst == "accepted" else worst
        else:
            tally.record("map file", worst, runs[0], None)
        progress("map file", i + 1, n)


def campaign_scenarios(n: int, rng: random.Random, work: Path, tally: Tally, limit: float,
                       progress) -> None:
    bases = sorted((MAP / "scenarios").glob("*.toml"))
    path = work / "scenario.toml"
    for i in range(n):
        base = bases[i % len(bases)].read_text()
        path.write_bytes(mutate_scenario(base, rng).encode("utf-8", "surrogatepass"))
        args = ["goto", "2", "--scenario", str(path), "--max-time", "5"]
        # exit 1: the scenario was accepted, the leg ended in ERROR or ran out of time
        outcome, detail = run_one(args, limit, accept=(0, 1))
        tally.record("scenario", outcome, args, path, detail)
        progress("scenario", i + 1, n)


def small_recordings(work: Path) -> list[bytes]:
    """Two short recordings to damage (a GoTo of 3 s, and one with an obstacle command)."""
    from robias_console.recording.writer import Recorder
    from robias_console.session import Session

    out = []
    for k in range(2):
        p = work / f"base{k}.mcap"
        if p.exists():
            p.unlink()
        s = Session()
        r = Recorder(p, s.meta, world=s.world, waypoints=s.waypoints)
        s.add_listener(r.write)
        s.goto(2 if k == 0 else 5)
        if k:
            s.add_obstacle(box=(19.0, 9.0, 19.3, 9.3))
        s.run_for(3.0)
        r.close(s.outcomes)
        out.append(p.read_bytes())
    return out


def campaign_recordings(n: int, rng: random.Random, work: Path, tally: Tally, limit: float,
                        progress) -> None:
    bases = small_recordings(work)
    path = work / "damaged.mcap"
    for i in range(n):
        data = damage_recording(bases[i % 2], rng, other=bases[(i + 1) % 2])
        path.write_bytes(data)
        worst = None
        for args in (["info", str(path)], ["replay", str(path), "--check"]):
            outcome, detail = run_one(args, limit)
            if outcome in ("traceback", "hang", "warning"):
                tally.record("recording", outcome, args, path, detail)
                worst = outcome
                break
            if worst is None or outcome == "clean error":
                worst = outcome
        else:
            if worst == "accepted":
                worst = _accepted_how(path, data, bases)
            tally.record("recording", worst, ["info/replay", str(path)], None)
        progress("recording", i + 1, n)


def _accepted_how(path: Path, data: bytes, bases: list[bytes]) -> str:
    """For a damaged recording that ``info`` and ``replay --check`` accepted: ``accepted``
    when its damage was reported (after the data section), ``unchanged`` when the damage
    left the bytes as they were, ``undetected`` otherwise (a damage nobody noticed)."""
    from robias_console.recording.reader import read_recording

    if data in bases:
        return "unchanged"
    rec = read_recording(path)
    return "accepted" if rec.damage or not rec.complete else "undetected"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--maps", type=int, default=20_000)
    ap.add_argument("--scenarios", type=int, default=500)
    ap.add_argument("--recordings", type=int, default=500)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--limit", type=float, default=30.0,
                    help="seconds after which one command counts as a hang")
    ap.add_argument("--out", type=Path, default=Path("/tmp/robias-campaign"),
                    help="work folder, and where failing inputs are kept")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    signal.signal(signal.SIGALRM, _alarm)
    tally = Tally(args.out)
    t_start = time.perf_counter()
    last = [0.0]

    def progress(kind: str, i: int, n: int) -> None:
        now = time.perf_counter()
        if now - last[0] > 10 or i == n:
            last[0] = now
            c = tally.counts.get(kind, Counter())
            print(f"[{now - t_start:7.0f} s] {kind}: {i}/{n}  " +
                  ", ".join(f"{k} {v}" for k, v in sorted(c.items())), file=sys.stderr,
                  flush=True)

    rows = []
    for kind, n, fn in (("map file", args.maps, campaign_maps),
                        ("scenario", args.scenarios, campaign_scenarios),
                        ("recording", args.recordings, campaign_recordings)):
        t0 = time.perf_counter()
        fn(n, random.Random(f"{args.seed}-{kind}"), args.out / "work", tally, args.limit,
           progress)
        c = tally.counts.get(kind, Counter())
        rows.append({"kind": kind, "tried": n, "accepted": c["accepted"] + c["unchanged"],
                     "undetected": c["undetected"],
                     "clean errors": c["clean error"], "tracebacks": c["traceback"],
                     "warnings": c["warning"], "hangs": c["hang"],
                     "seconds": round(time.perf_counter() - t0, 1)})
    total = time.perf_counter() - t_start
    head = ["kind", "tried", "accepted", "undetected", "clean errors", "tracebacks", "warnings",
            "hangs", "seconds"]
    print(" | ".join(f"{h:>12}" for h in head))
    for r in rows:
        print(" | ".join(f"{r[h]!s:>12}" for h in head))
    print(f"total {total:.0f} s (seed {args.seed}); failing inputs kept in "
          f"{args.out / 'failures'}")
    (args.out / "counts.json").write_text(json.dumps({"rows": rows, "seconds": round(total, 1),
                                                      "seed": args.seed}, indent=2))
    bad = sum(r["tracebacks"] + r["hangs"] + r["warnings"] + r["undetected"] for r in rows)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
