"""Shared runs for the navigation acceptance tests: each scenario leg runs once per session."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from core.events import NavState
from core.navigator import NavConfig
from core.tourguide import NavigationTimeout
from robias_console.legs import LegResult, run_leg
from robias_console.paths import default_map_dir
from robias_console.record import CycleRecord
from robias_console.session import Session

MAP = default_map_dir()
SCENARIOS = MAP / "scenarios"


def scenario(name: str | None) -> Path | None:
    return None if name is None else SCENARIOS / f"{name}.toml"


@dataclass
class Trace:
    """What a test may want to look at after a run, cycle by cycle (kept small)."""

    estimate_errors: list[float] = field(default_factory=list)
    states: list[NavState] = field(default_factory=list)
    commands_after_bump: list[float] = field(default_factory=list)
    true_xy: list[tuple[float, float]] = field(default_factory=list)
    timeout: str | None = None
    """The message of the leg that did not end within its time (the tour stopped there)."""
    _bumped_before: bool = False

    def __call__(self, rec: CycleRecord) -> None:
        t, e = rec.truth.pose, rec.output.estimate
        self.estimate_errors.append(math.hypot(t.x - e.x, t.y - e.y))
        self.states.append(rec.output.state)
        self.true_xy.append((t.x, t.y))
        bumped = any(rec.frame.bumpers)
        if bumped and not self._bumped_before:
            self.commands_after_bump.append(rec.output.command.v)
        self._bumped_before = bumped


@cache
def leg(station: int, scenario_name: str | None = None, seed: int | None = None,
        localization: bool = True) -> tuple[LegResult, Trace]:
    """GoTo(station) from the start of a scenario (cached: tests share one run)."""
    session = Session(MAP, scenario(scenario_name), seed, NavConfig(localization=localization))
    trace = Trace()
    result = run_leg(session, station, max_time_s=600.0, on_cycle=trace)
    return result, trace


@cache
def tour(stations: tuple[int, ...], scenario_name: str | None = None, seed: int | None = None,
         localization: bool = True, on_error: str = "stop") -> tuple[list[LegResult], Trace]:
    """The legs of a tour of ``stations`` from the start of a scenario, as `robias tour`
    drives them (cached: tests share one run). A leg that times out ends the tour: its
    message is ``trace.timeout`` and it and the stations after it have no result."""
    session = Session(MAP, scenario(scenario_name), seed, NavConfig(localization=localization))
    trace = Trace()
    results = []
    for s in stations:
        try:
            r = run_leg(session, s, max_time_s=600.0, on_error=on_error, on_cycle=trace)
        except NavigationTimeout as exc:  # as `robias tour`: the tour ends there
            trace.timeout = str(exc)
            break
        results.append(r)
        if not r.ok and on_error == "stop":
            break
    return results, trace


def event_kinds(result: LegResult) -> list[str]:
    return [e["kind"] for e in result.events]


def sequences(result: LegResult) -> list[list[int]]:
    """Every planned sequence of a leg, in order (from the 'plan' events' text)."""
    out = []
    for e in result.events:
        if e["kind"] == "plan" and e["text"].startswith("sequence "):
            out.append([int(x) for x in e["text"].split()[1:]])
    return out
