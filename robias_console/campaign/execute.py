"""One campaign run, as a Dask task: the headless run of ``robias goto`` / ``robias tour``.

A task is a plain dictionary (so that any Dask worker can run it, on this machine or
another): the scenario file's path and text, the seed, the stations and the tour options.
The worker opens a :class:`robias_console.session.Session` on the scenario and drives the legs
with :func:`robias_console.legs.run_leg` inside :func:`robias_console.commands._run.headless_run`,
exactly as the commands do, so ``robias goto/tour --scenario FILE --seed S`` gives the same legs.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

from core.tourguide import NavigationTimeout
from robias_console.campaign.outcome import met
from robias_console.legs import run_leg

LEG_KEYS = ("station", "outcome", "reason", "message", "sim_time_s", "wall_time_s",
            "final_error_m", "final_heading_error_deg", "bumper_contacts", "forward_contacts",
            "path_length_m",
            "planned_length_m", "max_estimate_error_m", "resumes")
"""What a result keeps of each leg (:class:`robias_console.legs.LegResult` without events)."""

TIMEOUT = "TIMEOUT"
"""The outcome of a leg whose navigation did not end within ``max_time`` (exit 1 of goto)."""


def _finite(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _leg(r) -> dict:
    d = r.to_dict()
    out = {k: _finite(d[k]) for k in LEG_KEYS}
    out["localizations"] = d["localizations"]["count"]
    return out


def _scenario_file(task: dict, tmp: Path) -> Path:
    """The task's scenario file: the client's when this worker sees it with the same text,
    else a copy written to ``tmp`` (a worker on another machine)."""
    path = Path(task["scenario_path"])
    try:
        if path.is_file() and path.read_text(encoding="utf-8") == task["scenario_text"]:
            return path
    except (OSError, UnicodeDecodeError):
        pass
    copy = tmp / path.name
    copy.write_text(task["scenario_text"], encoding="utf-8")
    return copy


def drive(task: dict, scenario: Path, record: Path | None = None) -> list[dict]:
    """The legs of one run (dicts of :data:`LEG_KEYS`), recorded to ``record`` when given."""
    from robias_console.commands._run import headless_run
    from robias_console.session import Session

    session = Session(Path(task["map_dir"]) if task.get("map_dir") else None, scenario,
                      task["seed"])
    on_error = task["on_error"] if task["tour"] else "stop"
    legs: list[dict] = []
    with headless_run(session, record):
        for station in task["stations"]:
            try:
                r = run_leg(session, station, max_time_s=task["max_time"], on_error=on_error,
                            resume_after_s=task["resume_after"],
                            max_resumes=task["max_resumes"])
            except NavigationTimeout as exc:
                legs.append({k: None for k in LEG_KEYS} | {
                    "station": station, "outcome": TIMEOUT, "reason": "timeout",
                    "message": str(exc), "localizations": None})
                break
            legs.append(_leg(r))
            if not r.ok and on_error != "skip":
                break
    return legs


def comparable(legs: list[dict]) -> list[dict]:
    """The legs without their wall times: what must be identical between two runs."""
    return [{k: v for k, v in leg.items() if k != "wall_time_s"} for leg in legs]


def run_task(task: dict) -> dict:
    """Run one campaign run; the answer a worker sends back to the client.

    Returns
    -------
    dict
        ``status`` ("done" or "error"), ``legs``, ``wall_time_s`` and ``cpu_time_s`` (the
        worker's CPU time: other work on the machine does not count), ``error`` (a message or
        None) and, when the run missed its expectation and ``task["record_failures"]`` is
        set, ``recording`` (the MCAP bytes of a re-run with recording on) and
        ``recording_matches`` (whether that re-run gave the same legs).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    out: dict = {"status": "done", "legs": [], "error": None, "recording": None,
                 "recording_matches": None}
    try:
        with tempfile.TemporaryDirectory(prefix="robias-campaign-") as tmp:
            scenario = _scenario_file(task, Path(tmp))
            out["legs"] = drive(task, scenario)
            if task.get("record_failures") and not met(out["legs"], task):
                rec = Path(tmp) / "run.mcap"
                again = drive(task, scenario, rec)
                out["recording"] = rec.read_bytes()
                out["recording_matches"] = comparable(again) == comparable(out["legs"])
    except Exception as exc:  # a bad scenario, an unwritable recording, a bug: this run only
        out["status"] = "error"
        out["error"] = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    out["wall_time_s"] = round(time.perf_counter() - t0, 3)
    out["cpu_time_s"] = round(time.process_time() - c0, 3)  # of this worker process
    return out
