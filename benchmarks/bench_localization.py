"""Speed of line extraction and localization on 361-beam scans of the IAS map, and a survey of
which localization points of the map actually give a fix.

The navigator's cycle budget is 5 ms at the 99th percentile; localization runs only when a scan
is taken at a point with localization info, and should cost about 1 ms.

Run: ``.venv/bin/python benchmarks/bench_localization.py [--repeat N] [--seeds N]``
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from core.frames import LASER_ANGLES, LASER_MAX_RANGE
from core.geometry import Pose, wrap_angle
from core.interpoints import parse_interpoints
from core.lines import extract_lines
from core.localization import localize, localize_any
from core.world import parse_world
from sim.raycast import cast_rays

MAPS = Path(__file__).resolve().parent.parent / "maps" / "ias"


def scan(world, pose: Pose, rng: np.random.Generator) -> np.ndarray:
    """A scan with the simulator's default noise (5 mm range, 0.04 deg angle)."""
    a = pose.theta + LASER_ANGLES + rng.normal(0.0, math.radians(0.04), LASER_ANGLES.shape)
    segs = world.segments[world.laser_visible]
    r = cast_rays(pose.x, pose.y, np.cos(a), np.sin(a), segs, None, LASER_MAX_RANGE)
    return r + rng.normal(0.0, 0.005, r.shape)


def timed(fn, repeat: int) -> tuple[np.ndarray, np.ndarray]:
    """Wall-clock and thread CPU time (ms) of ``repeat`` calls; CPU time is immune to other
    processes taking the core, wall-clock is what a cycle sees."""
    fn()
    wall, cpu = np.empty(repeat), np.empty(repeat)
    for i in range(repeat):
        c0, t0 = time.thread_time(), time.perf_counter()
        fn()
        wall[i], cpu[i] = time.perf_counter() - t0, time.thread_time() - c0
    return wall * 1e3, cpu * 1e3


def headings(waypoints, number: int) -> list[tuple[str, float]]:
    """The final angle of a station, and the direction of arrival along each edge."""
    p = waypoints.points[number]
    out = [("final", p.final_angle)] if p.is_station or p.is_start else []
    for e in waypoints.edges:
        if number in (e.a, e.b):
            q = waypoints.points[e.b if e.a == number else e.a]
            out.append((f"from {q.number}", math.atan2(p.y - q.y, p.x - q.x)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2000)
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    world = parse_world((MAPS / "Ias.wld").read_text())
    wp = parse_interpoints((MAPS / "interpoints.txt").read_text(), world)
    rng = np.random.default_rng(0)

    print(f"timing, {args.repeat} calls each, ms per call: wall mean / p50 / p99 / max,"
          " CPU p50 / p99")
    for number, heading in ((5, 90.0), (35, 180.0), (33, 0.0), (42, -90.0)):
        p = wp.points[number]
        truth = Pose(p.x, p.y, math.radians(heading))
        r = scan(world, truth, rng)
        est = truth.compose(0.12, -0.1, math.radians(3.0))
        kind = p.localization.kind.value
        for label, fn in (
            ("extract_lines", lambda r=r: extract_lines(r)),
            (f"localize {kind}", lambda r=r, e=est, p=p: localize(r, e, p, wp.corners)),
            ("localize_any", lambda r=r, e=est: localize_any(r, e, wp.corners, world)),
        ):
            t, c = timed(fn, args.repeat if label != "localize_any" else
                         max(args.repeat // 10, 10))
            print(f"  point {number:2d} {label:18s} {t.mean():6.3f} {np.median(t):6.3f} "
                  f"{np.percentile(t, 99):6.3f} {t.max():6.3f}   "
                  f"{np.median(c):6.3f} {np.percentile(c, 99):6.3f}")

    print(f"\nsurvey: every point with localization info, estimate off by up to 0.2 m / 4 deg,"
          f" {args.seeds} seeds")
    print("  point kind      heading        fixes  max err (m, deg)  references")
    never = []
    for number in sorted(wp.points):
        p = wp.points[number]
        if p.localization is None:
            continue
        for label, h in headings(wp, number):
            truth = Pose(p.x, p.y, h)
            ok, pos, ang, refs = 0, 0.0, 0.0, set()
            for seed in range(args.seeds):
                g = np.random.default_rng(1000 * number + seed)
                est = Pose(truth.x + g.uniform(-0.2, 0.2), truth.y + g.uniform(-0.2, 0.2),
                           wrap_angle(truth.theta + math.radians(g.uniform(-4.0, 4.0))))
                fix = localize(scan(world, truth, g), est, p, wp.corners)
                if fix is None or fix.rejected:
                    continue
                ok += 1
                ex = fix.pose.x - truth.x if "x" in fix.fixed else 0.0
                ey = fix.pose.y - truth.y if "y" in fix.fixed else 0.0
                pos = max(pos, math.hypot(ex, ey))
                ang = max(ang, abs(math.degrees(wrap_angle(fix.pose.theta - truth.theta))))
                if fix.reference is not None:
                    refs.add(f"{fix.reference.x * 1000:.0f} {fix.reference.y * 1000:.0f}")
            if ok == 0:
                never.append(f"{number} ({label})")
            print(f"  {number:5d} {p.localization.kind.value:8s} {label:8s} "
                  f"{math.degrees(h):5.0f}  {ok:3d}/{args.seeds}  {pos:7.3f} {ang:6.2f}    "
                  f"{', '.join(sorted(refs))}")
    print(f"\nno fix at all: {', '.join(never) if never else 'none'}")


if __name__ == "__main__":
    main()
