"""Issue 11, items 3 and 4, in the simulator: a flat obstacle in front of the declared wall is
not taken for the wall, and a start pose off along the corridor is found at the first door."""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import pytest

from core.navigator import NavConfig
from robias_console.legs import LegResult, run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, Trace

DATA = Path(__file__).parent / "data" / "localization"


@cache
def _tour(name: str, stations: tuple[int, ...]) -> tuple[list[LegResult], list, Trace]:
    """The legs of a tour of the scenario ``name`` (tests/data/localization), every fix taken
    as (estimate error before it (m), after it (m), method), and the trace."""
    session = Session(MAP, DATA / f"{name}.toml", None, NavConfig())
    trace, fixes = Trace(), []

    def on_cycle(rec) -> None:
        trace(rec)
        if rec.output.fix is not None:
            t, f = rec.truth.pose, rec.output.fix
            fixes.append((math.hypot(f.before.x - t.x, f.before.y - t.y),
                          math.hypot(rec.output.estimate.x - t.x,
                                     rec.output.estimate.y - t.y), f.method))

    results = []
    for station in stations:
        results.append(run_leg(session, station, max_time_s=400.0, on_cycle=on_cycle))
        if not results[-1].ok:
            break
    return results, fixes, trace


def test_a_cabinet_in_front_of_the_wall_is_rejected_as_a_wrong_match():
    (result,), _, _ = _tour("cabinet_at_33", (2,))
    bad = [e["text"] for e in result.events if e["kind"] == "badfix"]
    assert any(t.startswith("localization at 33 by wall rejected as a wrong match")
               for t in bad), bad


def test_a_cabinet_in_front_of_the_wall_does_not_mislocalize_the_robot_or_end_the_leg():
    (result,), _, trace = _tour("cabinet_at_33", (2,))
    assert result.ok, result.message
    assert max(trace.estimate_errors) < 0.1     # the cabinet would have put it 0.35 m off


@pytest.mark.parametrize("name", ["start_off_east", "start_off_west"])
def test_a_start_off_along_the_corridor_is_corrected_at_the_first_door(name):
    (first, *_), fixes, _ = _tour(name, (2, 3))
    found = next(i for i, (_, after, _) in enumerate(fixes) if after < 0.05)
    before, _, method = fixes[found]
    assert before > 0.25 and method.endswith("door"), fixes[:found + 1]
    assert all(b < 0.1 for b, _, _ in fixes[found + 1:])   # found once, it stays found


@pytest.mark.parametrize("name", ["start_off_east", "start_off_west"])
def test_a_start_off_along_the_corridor_does_not_fail_the_tour(name):
    results, _, _ = _tour(name, (2, 3))
    assert [r.ok for r in results] == [True, True], [r.message for r in results]
