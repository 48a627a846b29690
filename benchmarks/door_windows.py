"""When the late-door families' doors must close: the check time and the crossing time.

The campaign families ``door_after_check`` and ``door_after_check_alt``
(``maps/ias/campaigns/nightly.toml``) close a door *after* the door check said open and
*before* the robot is through it. This prints, over nominal runs of their first leg (all doors
open, the same seeds' noise as a campaign run), per family:

- ``check``: when the check said the door is open (the ``dooropen`` event, s);
- ``near``: when the robot's body first came within ``sim.contents.DOOR_CLEARANCE`` of the
  door's gap box (from then on the simulator's door waits until the robot is clear: it would
  close behind the robot, not before it);
- ``through``: when the robot's centre crossed the door's line (s);

their minimum and maximum over the seeds, and the window ``[max check + margin, min near -
margin]`` the family's ``close_at`` should lie in. Re-run it whenever the navigator's timing
changes (a faster follower, a longer check) and copy the window into the spec.

Usage: ``python benchmarks/door_windows.py [--seeds 3001..3020] [--margin 0.4]``
"""

from __future__ import annotations

import argparse
import math
import sys

from core.navigator import NavConfig
from core.robot import ROBOT_RADIUS
from robias_console.legs import run_leg
from robias_console.paths import default_map_dir
from robias_console.record import CycleRecord
from robias_console.session import Session
from sim.contents import DOOR_CLEARANCE

FAMILIES = {  # family: (first station from point 1, DOOR centre (m) of the door it closes)
    "door_after_check": (2, (16.2, 8.35)),
    "door_after_check_alt": (10, (12.6, 8.35)),
}


def seed_range(text: str) -> list[int]:
    """``"3001..3020"`` or ``"3001,3005"`` -> the seeds."""
    if ".." in text:
        a, b = text.split("..")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def times(station: int, door: tuple[float, float], seed: int) -> tuple[float, float, float]:
    """(check, near, through) times (s) of GoTo(station) from point 1, nominal, ``seed``."""
    session = Session(default_map_dir(), default_map_dir() / "scenarios" / "nominal.toml", seed,
                      NavConfig())
    found: dict[str, float] = {}
    box = None

    def watch(rec: CycleRecord) -> None:
        nonlocal box
        t = rec.truth
        if box is None:
            box = next(b for c, b in t.door_boxes.items()
                       if math.isclose(c[0], door[0]) and math.isclose(c[1], door[1]))
        for e in rec.output.events:
            if e.kind == "dooropen" and "check" not in found:
                found["check"] = e.cycle * 0.1
        x1, y1, x2, y2 = box
        dx = max(x1 - t.pose.x, 0.0, t.pose.x - x2)
        dy = max(y1 - t.pose.y, 0.0, t.pose.y - y2)
        if "near" not in found and math.hypot(dx, dy) < ROBOT_RADIUS + DOOR_CLEARANCE:
            found["near"] = t.time
        if "through" not in found and t.pose.y < door[1]:
            found["through"] = t.time

    result = run_leg(session, station, max_time_s=300.0, on_cycle=watch)
    if not result.ok or len(found) < 3:
        raise SystemExit(f"seed {seed}: GoTo({station}) ended {result.outcome} "
                         f"{result.reason}; saw {sorted(found)}")
    return found["check"], found["near"], found["through"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="3001..3020", help="seeds, A..B or A,B,C")
    parser.add_argument("--margin", type=float, default=0.4,
                        help="seconds kept clear of the check and of the near time")
    args = parser.parse_args()
    seeds = seed_range(args.seeds)
    for family, (station, door) in FAMILIES.items():
        rows = []
        for k, seed in enumerate(seeds, 1):
            rows.append(times(station, door, seed))
            print(f"\r{family}: {k}/{len(seeds)} seeds", end="", flush=True, file=sys.stderr)
        print(file=sys.stderr)
        print(f"{family} (GoTo({station}) from point 1, door at [{door[0] * 1000:.0f}, "
              f"{door[1] * 1000:.0f}], {len(seeds)} seeds)")
        check, near, through = zip(*rows, strict=True)
        print(f"  check   {min(check):6.1f} .. {max(check):6.1f} s")
        print(f"  near    {min(near):6.1f} .. {max(near):6.1f} s   (body within "
              f"{DOOR_CLEARANCE:.2f} m of the door box)")
        print(f"  through {min(through):6.1f} .. {max(through):6.1f} s")
        lo, hi = max(check) + args.margin, min(near) - args.margin
        verdict = "" if lo < hi else "   EMPTY: the robot is at the door too soon"
        print(f"  close_at window [{lo:.1f}, {hi:.1f}] s{verdict}")


if __name__ == "__main__":
    main()
