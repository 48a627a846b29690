"""Cost of one gradient-method cycle on the IAS map: grid fill, intrinsic cost, navigation
function, command, and the whole planner step as the navigator calls it.

The robot drives a route of the IAS waypoints through a door with the planner's own commands
(unicycle kinematics, no simulator); a small ray cast gives it a noisy laser scan every 200 ms
and the 16 sonar cones every cycle. Each stage is timed on the same inputs every cycle.

    .venv/bin/python benchmarks/bench_gradient.py [--cycles 1500] [--size 10] [--resolution 0.1]

Prints median and p99 in milliseconds (wall clock, perf_counter; the planner step also in
thread CPU time, which a loaded machine disturbs less).
"""

from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import numpy as np

from core.frames import LASER_ANGLES, SONAR_ANGLES_DEG, VelocityCommand
from core.geometry import Pose, wrap_angle
from core.gradient import GradientConfig, GradientPlanner
from core.interpoints import parse_interpoints
from core.localgrid import GridConfig, LocalGrid
from core.robot import REACH_RADIUS
from core.steering import heading_command, pull_string
from core.wavefront import cost_from_distance, descent_path, navigation_function, obstacle_distance
from core.world import parse_world

IAS = Path(__file__).resolve().parents[1] / "maps" / "ias"
ROUTE = (1, 32, 33, 43, 2, 43, 45, 3, 45, 43, 33, 34, 42, 41, 40, 39, 7)
"""Corridor, PC-Labor 2 through its door and back, Prozesslabor 2 through its east door."""


def cast(x: float, y: float, ang: np.ndarray, segs: np.ndarray, max_range: float) -> np.ndarray:
    """Distance along each ray from (x, y) to the nearest segment (inf beyond max_range)."""
    dx, dy = np.cos(ang)[:, None], np.sin(ang)[:, None]
    px, py = segs[None, :, 0] - x, segs[None, :, 1] - y
    ex, ey = (segs[:, 2] - segs[:, 0])[None, :], (segs[:, 3] - segs[:, 1])[None, :]
    den = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (px * ey - py * ex) / den
        u = (px * dy - py * dx) / den
    ok = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
    r = np.where(ok, t, np.inf).min(axis=1)
    return np.where(r < max_range, r, np.inf)


def stats(ms: list[float]) -> str:
    a = np.asarray(ms)
    return f"median {np.median(a):7.3f}   p99 {np.percentile(a, 99):7.3f}   max {a.max():7.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=1500)
    ap.add_argument("--size", type=float, default=10.0, help="window side (m)")
    ap.add_argument("--resolution", type=float, default=0.1, help="cell side (m)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    world = parse_world((IAS / "Ias.wld").read_text(encoding="utf-8"))
    waypoints = parse_interpoints((IAS / "interpoints.txt").read_text(encoding="utf-8"), world)
    route = [(waypoints.points[n].x, waypoints.points[n].y) for n in ROUTE]
    laser_segs = world.segments[world.laser_visible]
    sonar_segs = world.segments[world.sonar_visible]
    sonar_ax = np.radians(np.asarray(SONAR_ANGLES_DEG, dtype=float))
    cone = np.radians(np.linspace(-15.0, 15.0, 5))
    rng = np.random.default_rng(args.seed)

    gcfg = GridConfig(size_m=args.size, resolution=args.resolution)
    t0 = time.perf_counter()
    grid = LocalGrid(world, gcfg)
    build_ms = (time.perf_counter() - t0) * 1e3
    cfg = GradientConfig()
    planner = GradientPlanner(cfg)
    pose = Pose(route[0][0], route[0][1], math.pi)
    target = 1
    cmd = VelocityCommand()
    times: dict[str, list[float]] = {k: [] for k in (
        "fill", "fill_cpu", "intrinsic", "navfn", "navfn_bounded", "command", "step", "step_cpu",
        "step_fresh")}
    reused = 0
    cycles = 0
    reached = 0
    for k in range(args.cycles):
        now = 0.1 * k
        # --- the robot moves, then its sensors read (not timed)
        th2 = pose.theta + cmd.w * 0.1
        mid = pose.theta + cmd.w * 0.05
        pose = Pose(pose.x + cmd.v * 0.1 * math.cos(mid), pose.y + cmd.v * 0.1 * math.sin(mid),
                    wrap_angle(th2))
        laser = None
        if k % 2 == 0:
            laser = cast(pose.x, pose.y, pose.theta + LASER_ANGLES, laser_segs, 8.0)
            laser = laser + 0.005 * rng.standard_normal(laser.size)
        ox = pose.x + 0.2 * np.cos(pose.theta + sonar_ax)
        oy = pose.y + 0.2 * np.sin(pose.theta + sonar_ax)
        sonar = np.array([cast(ox[i], oy[i], pose.theta + sonar_ax[i] + cone, sonar_segs,
                               5.0).min() for i in range(16)])
        sonar = np.maximum(sonar + (0.02 + 0.01 * np.nan_to_num(sonar, posinf=0.0))
                           * rng.standard_normal(16), 0.15)
        gx, gy = route[target]
        if math.hypot(gx - pose.x, gy - pose.y) < REACH_RADIUS:
            reached += 1
            target += 1
            if target == len(route):
                break
            gx, gy = route[target]
        cycles += 1
        # --- grid fill: the readings in, the window out
        a, ac = time.perf_counter(), time.thread_time()
        if laser is not None:
            grid.add_laser(laser, pose, now)
        grid.add_sonar(sonar, pose, now)
        grid.time = now
        win = grid.window((pose.x, pose.y), now)
        b, bc = time.perf_counter(), time.thread_time()
        times["fill"].append((b - a) * 1e3)
        times["fill_cpu"].append((bc - ac) * 1e3)
        # --- the stages on their own, fresh every cycle
        a = time.perf_counter()
        cost = cost_from_distance(obstacle_distance(win.occ, win.resolution), cfg)
        b = time.perf_counter()
        times["intrinsic"].append((b - a) * 1e3)
        u, v = win.to_cell(gx, gy)
        n = win.shape[0]
        margin = cfg.goal_margin / win.resolution
        goal_cell = (int(np.clip(round(u), margin, n - 1 - margin)),
                     int(np.clip(round(v), margin, n - 1 - margin)))
        a = time.perf_counter()
        field, pred = navigation_function(cost, goal_cell, win.resolution,
                                          return_predecessors=True)
        b = time.perf_counter()
        times["navfn"].append((b - a) * 1e3)
        ru, rv = win.to_cell(pose.x, pose.y)
        ri, rj = round(ru), round(rv)
        if np.isfinite(field[ri, rj]):
            a = time.perf_counter()
            navigation_function(cost, goal_cell, win.resolution, 1.25 * field[ri, rj] + 1.0
                                + 2 * math.sqrt(2) * win.resolution * (1 + cfg.cost_scale), True)
            b = time.perf_counter()
            times["navfn_bounded"].append((b - a) * 1e3)
            a = time.perf_counter()
            path = descent_path(pred, (ri, rj), 4 * n)
            ahead = path[:int(math.ceil(cfg.lookahead / win.resolution)) + 1]
            j = pull_string(cost, (ru, rv), ahead)
            tu, tv = ahead[max(j, 1) if len(ahead) > 1 else 0]
            heading_command(math.atan2(tv - rv, tu - ru), pose.theta, 0.4, cfg)
            b = time.perf_counter()
            times["command"].append((b - a) * 1e3)
        # --- the whole step as the navigator calls it (reuse and bounded wavefront inside)
        a, ac = time.perf_counter(), time.thread_time()
        res = planner.update(win, pose, (gx, gy))
        b, bc = time.perf_counter(), time.thread_time()
        times["step"].append((b - a) * 1e3)
        times["step_cpu"].append((bc - ac) * 1e3)
        if res.reused:
            reused += 1
        else:
            times["step_fresh"].append((b - a) * 1e3)
        cmd = res.command

    n = gcfg.cells
    print(f"IAS map, window {args.size:g} m at {args.resolution:g} m = {n}x{n} cells, "
          f"{cycles} cycles, route {'-'.join(map(str, ROUTE))}, "
          f"reached {reached}/{len(ROUTE) - 1} points")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; "
          f"map raster built once in {build_ms:.1f} ms")
    labels = {
        "fill": "grid fill (laser+sonar in, window out)",
        "fill_cpu": "grid fill, thread CPU",
        "intrinsic": "intrinsic cost (EDT + cost)",
        "navfn": "navigation function, whole window",
        "navfn_bounded": "navigation function, bounded",
        "command": "command (descent path, string pull, heading)",
        "step": "planner.update, wall",
        "step_cpu": "planner.update, thread CPU",
        "step_fresh": "planner.update, not reused, wall",
    }
    for key, label in labels.items():
        if times[key]:
            print(f"  {label:46s} {stats(times[key])}  ms")
    print(f"  field reused in {reused}/{cycles} cycles ({100.0 * reused / max(cycles, 1):.0f} %)")
    for key in ("", "_cpu"):
        total = np.asarray(times["fill" + key]) + np.asarray(times["step" + key])
        label = "fill + planner.update, " + ("thread CPU" if key else "wall")
        print(f"  {label:46s} {stats(list(total))}  ms")


if __name__ == "__main__":
    main()
