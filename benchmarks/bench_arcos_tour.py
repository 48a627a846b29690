"""Figures: the IAS tour 2..10 in AMRISim (over the Pioneer protocol) beside our simulator.

    .venv/bin/python benchmarks/bench_arcos_tour.py                 # both, with and without
    .venv/bin/python benchmarks/bench_arcos_tour.py --only ours     # our simulator only
    .venv/bin/python benchmarks/bench_arcos_tour.py --json out.json
    .venv/bin/python benchmarks/bench_arcos_tour.py --only amrisim --odom-error-mode random_init

For each of {AMRISim, our simulator} x {localization on, off}: every leg's outcome, final
error (true pose against the station), bumper contacts (AMRISim: stalls), and the pose
error along the way (|estimate - true pose| over every cycle: mean and max). AMRISim runs
in real time (its SIPs come every 100 ms of wall time), so its tours take minutes; its true
pose comes from its SIMSTAT packet and its odometry error is its own
(``random_each_update``). Needs AMRISim built (``../shared/tools/build-amrisim.sh``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

from core.navigator import NavConfig
from robias_console.arcos import ArcosRobot, amrisim
from robias_console.legs import run_leg
from robias_console.session import Session

STATIONS = list(range(2, 11))


def tour(session: Session, label: str) -> dict:
    errors: list[float] = []

    def along(rec) -> None:
        if rec.truth is not None:
            e, t = rec.output.estimate, rec.truth.pose
            errors.append(math.hypot(e.x - t.x, e.y - t.y))

    session.add_listener(along)
    legs = []
    t0 = time.perf_counter()
    for st in STATIONS:
        r = run_leg(session, st, max_time_s=400.0, on_error="skip")
        legs.append(r)
        print(f"  {label}: GoTo({st}) {r.outcome} {r.reason} err {r.final_error_m:.3f} m "
              f"{r.final_heading_error_deg:.1f} deg, contacts {r.bumper_contacts}, "
              f"{r.sim_time_s:.0f} s", file=sys.stderr, flush=True)
        if r.reason == "lost" and r.message.startswith("robot lost"):
            break
    session.remove_listener(along)
    return {
        "label": label,
        "legs_ok": sum(r.ok for r in legs), "legs": len(STATIONS),
        "final_errors_m": [round(r.final_error_m, 3) for r in legs],
        "final_heading_errors_deg": [round(r.final_heading_error_deg, 1) for r in legs],
        "reasons": [r.reason for r in legs],
        "contacts": sum(r.bumper_contacts for r in legs),
        "mean_final_error_m": round(sum(r.final_error_m for r in legs) / len(legs), 3),
        "max_final_error_m": round(max(r.final_error_m for r in legs), 3),
        "pose_error_mean_m": round(sum(errors) / max(len(errors), 1), 3),
        "pose_error_max_m": round(max(errors, default=0.0), 3),
        "sim_time_s": round(session.time, 1),
        "wall_s": round(time.perf_counter() - t0, 1),
    }


def run_ours(localization: bool) -> dict:
    return tour(Session(config=NavConfig(localization=localization)),
                f"ours, localization {'on' if localization else 'off'}")


def run_amrisim(localization: bool, work: Path, odometry: str | None) -> dict:
    with amrisim.start(work / f"loc{int(localization)}", odometry_error_mode=odometry) as sim:
        session = Session(config=NavConfig(localization=localization),
                          robot=ArcosRobot(sim.address))
        try:
            return tour(session, f"AMRISim ({odometry or 'random_each_update'}), "
                        f"localization {'on' if localization else 'off'}")
        finally:
            session.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("ours", "amrisim"))
    ap.add_argument("--json", type=Path)
    ap.add_argument("--odom-error-mode", default=None,
                    help="AMRISim's odometry error mode (random_init: a systematic error "
                    "drawn at start; default: its random_each_update)")
    ap.add_argument("--localization", choices=("both", "on", "off"), default="both")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        locs = {"both": (True, False), "on": (True,), "off": (False,)}[args.localization]
        for loc in locs:
            if args.only != "amrisim":
                rows.append(run_ours(loc))
            if args.only != "ours":
                why = amrisim.unavailable()
                if why:
                    print(f"AMRISim skipped: {why}", file=sys.stderr)
                else:
                    rows.append(run_amrisim(loc, Path(tmp), args.odom_error_mode))
    cols = ("label", "legs_ok", "mean_final_error_m", "max_final_error_m", "contacts",
            "pose_error_mean_m", "pose_error_max_m", "sim_time_s", "wall_s")
    print(" | ".join(cols))
    for r in rows:
        print(" | ".join(str(r[c]) if c != "legs_ok" else f"{r['legs_ok']}/{r['legs']}"
                         for c in cols))
    for r in rows:
        print(f"{r['label']}: final errors (m) {r['final_errors_m']}, heading (deg) "
              f"{r['final_heading_errors_deg']}, reasons {r['reasons']}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
