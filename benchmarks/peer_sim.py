"""Our simulator beside IR-SIM: the same corridor drive, a 361-beam laser every 0.1 s step.

The drive: a 42 x 6 m floor with a 2 m wide corridor (side walls with a 1 m door gap every
6 m), the robot (radius 0.27 m) starts at (1, 3) heading +x and drives straight at 0.4 m/s
for ``--steps`` steps of 0.1 s, reading a 361-beam, 180 deg, 8 m laser scan every step.
Ours also reads its 16-sonar ring every step and runs its pymunk physics (4 substeps);
IR-SIM has no sonar. Both run headless, rendering off.

IR-SIM (``ir-sim``, pure Python) and its fork ``irsim-x`` (C++ accelerated lidar) are not
dependencies of this project. Each lives in a virtual environment of its own; install them
with::

    python3 -m venv /tmp/venv-irsim  && /tmp/venv-irsim/bin/pip install ir-sim
    python3 -m venv /tmp/venv-irsimx && /tmp/venv-irsimx/bin/pip install irsim-x

and point this script at them with ``--irsim`` / ``--irsimx`` (their ``python``; the paths
above are the defaults). A peer whose interpreter is absent, or that cannot import
``irsim``, is skipped with a note.

Prints steps/s (wall clock) and CPU-seconds per step (``time.process_time``, steadier on a
loaded machine) for each, and the ratio of ours to the faster peer beside its goal
(ours at least 10x). Best of ``--runs`` runs, interleaved.

Run: ``.venv/bin/python benchmarks/peer_sim.py [--steps 900] [--runs 3]``
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

GOAL_RATIO = 10.0

# the walls, metres: outer box, corridor sides y = 2 and y = 4 with 1 m gaps every 6 m
WALLS: list[tuple[float, float, float, float]] = [
    (0.0, 0.0, 42.0, 0.0), (42.0, 0.0, 42.0, 6.0), (42.0, 6.0, 0.0, 6.0), (0.0, 6.0, 0.0, 0.0),
]
for _k in range(7):
    _x0 = 6.0 * _k
    WALLS.append((_x0, 2.0, _x0 + 5.0, 2.0))
    WALLS.append((_x0 + 5.0, 2.0, _x0 + 5.0, 0.0))  # room partitions below
    WALLS.append((_x0, 4.0, _x0 + 5.0, 4.0))
    WALLS.append((_x0 + 5.0, 4.0, _x0 + 5.0, 6.0))  # and above
START = (1.0, 3.0, 0.0)
SPEED = 0.4
DT = 0.1

# The IR-SIM drive, run by the peer's own interpreter; prints one JSON line.
PEER_CODE = r'''
import json, sys, time, tempfile, os
import numpy as np
import irsim
walls, start, speed, steps = json.loads(sys.argv[1])
lines = ["world:", "  height: 6", "  width: 42", "  step_time: 0.1", "  sample_time: 0.1",
         "  offset: [0, 0]", "  collision_mode: 'stop'", "  control_mode: 'auto'",
         "robot:", "  - kinematics: {name: 'diff'}", "    shape: {name: 'circle', radius: 0.27}",
         f"    state: [{start[0]}, {start[1]}, {start[2]}]", "    goal: [41, 3, 0]",
         "    vel_max: [0.8, 1.75]", "    sensors:", "      - type: 'lidar2d'",
         "        range_min: 0", "        range_max: 8", "        angle_range: 3.14159265",
         "        number: 361", "        noise: False", "obstacle:"]
for x1, y1, x2, y2 in walls:
    lines += [f"  - shape: {{name: 'linestring', vertices: [[{x1}, {y1}], [{x2}, {y2}]]}}",
              "    state: [0, 0, 0]", "    unobstructed: True"]
fd, path = tempfile.mkstemp(suffix=".yaml")
with os.fdopen(fd, "w") as f:
    f.write("\n".join(lines) + "\n")
try:
    env = irsim.make(path, display=False, disable_all_plot=True)
except TypeError:
    env = irsim.make(path, display=False)
os.unlink(path)
act = np.array([[speed], [0.0]])
env.step(action=act); env.get_lidar_scan()  # warm up
w0, c0 = time.perf_counter(), time.process_time()
for _ in range(steps):
    env.step(action=act)
    scan = env.get_lidar_scan()
w1, c1 = time.perf_counter(), time.process_time()
st = env.get_robot_state()
ver = getattr(irsim, "__version__", "?")
print(json.dumps({"wall": w1 - w0, "cpu": c1 - c0, "x": float(st[0, 0]), "version": ver,
                  "beams": len(scan["ranges"])}))
'''


def ours(steps: int) -> dict:
    """Our simulator on the same walls; wall and CPU seconds for ``steps`` steps."""
    from core.frames import VelocityCommand
    from core.interpoints import Waypoints
    from core.world import parse_world
    from sim.scenario import parse_scenario
    from sim.simulator import Simulator

    text = "width 42000\nheight 6000\n" + "\n".join(
        " ".join(f"{v * 1000:.0f}" for v in w) for w in WALLS)
    text += f"\nposition {START[0] * 1000:.0f} {START[1] * 1000:.0f} {START[2]:.0f}\n"
    world = parse_world(text)
    wp = Waypoints()
    scenario = parse_scenario('name = "peer"\n[sensors]\nlaser_period = 0.1\n', wp, "peer.toml")
    sim = Simulator(world, wp, scenario, seed=1)
    cmd = VelocityCommand(SPEED, 0.0)
    sim.step(cmd)  # warm up (the segment grid's tables)
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        frame = sim.step(cmd)
        if frame.laser is None:
            raise RuntimeError("no laser scan in a step: laser_period must be 0.1 s")
    w1, c1 = time.perf_counter(), time.process_time()
    return {"wall": w1 - w0, "cpu": c1 - c0, "x": sim.truth().pose.x, "version": "this project",
            "beams": len(frame.laser.ranges)}


def peer(python: str, steps: int) -> dict | str:
    """IR-SIM's drive in the interpreter ``python``; the figures, or why it was skipped."""
    if not Path(python).exists():
        return f"skipped: {python} not found"
    arg = json.dumps([WALLS, START, SPEED, steps])
    with tempfile.TemporaryDirectory() as tmp:  # IR-SIM may write logs in its cwd
        p = subprocess.run([python, "-c", PEER_CODE, arg], capture_output=True, text=True,
                           cwd=tmp, env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"})
    if p.returncode != 0:
        tail = (p.stderr.strip().splitlines() or ["no output"])[-1]
        return f"skipped: it failed ({tail})"
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=900, help="steps per run (0.1 s each)")
    ap.add_argument("--runs", type=int, default=3, help="runs of each, interleaved; best wins")
    ap.add_argument("--irsim", default="/tmp/venv-irsim/bin/python",
                    help="python of the venv holding ir-sim")
    ap.add_argument("--irsimx", default="/tmp/venv-irsimx/bin/python",
                    help="python of the venv holding irsim-x")
    args = ap.parse_args()
    if args.steps < 10 or args.runs < 1:
        ap.error("--steps must be at least 10 and --runs at least 1")
    names = {"ours": None, "ir-sim": args.irsim, "irsim-x": args.irsimx}
    best: dict[str, dict | str] = {}
    for run in range(args.runs):
        for name, py in names.items():
            print(f"run {run + 1}/{args.runs}: {name} ...", file=sys.stderr, flush=True)
            r = ours(args.steps) if py is None else peer(py, args.steps)
            old = best.get(name)
            if isinstance(r, str):
                best.setdefault(name, r)
            elif not isinstance(old, dict) or r["cpu"] < old["cpu"]:
                best[name] = r
    print(f"corridor drive, {args.steps} steps of 0.1 s at {SPEED} m/s, 361-beam laser every "
          f"step, {len(WALLS)} wall segments (best of {args.runs})")
    print("  per step: ours = pymunk physics (4 substeps, contacts, bumpers), odometry with "
          "noise, a noisy 361-beam scan and a noisy 16-sonar reading; IR-SIM = its "
          "kinematics, collision check and a noiseless 361-beam lidar scan")
    rates = {}
    for name, r in best.items():
        if isinstance(r, str):
            print(f"  {name:8s} {r}")
            continue
        rates[name] = (args.steps / r["wall"], args.steps / r["cpu"])
        print(f"  {name:8s} {rates[name][0]:9,.0f} steps/s wall, {rates[name][1]:9,.0f} steps/s "
              f"CPU ({1e3 * r['cpu'] / args.steps:.3f} ms CPU/step; {r['beams']} beams; "
              f"x {r['x']:.2f} m at the end; {r['version']})")
    peers = {k: v for k, v in rates.items() if k != "ours"}
    if "ours" in rates and peers:
        fast = max(peers, key=lambda k: peers[k][1])
        ratio_cpu = rates["ours"][1] / peers[fast][1]
        ratio_wall = rates["ours"][0] / peers[fast][0]
        verdict = "met" if ratio_cpu >= GOAL_RATIO else "NOT met"
        print(f"  ours / {fast} (the faster peer): {ratio_cpu:.1f}x CPU, {ratio_wall:.1f}x wall "
              f"(goal >= {GOAL_RATIO:.0f}x: {verdict})")
    else:
        print("  no peer ran: install ir-sim / irsim-x as the docstring says to compare")


if __name__ == "__main__":
    main()
