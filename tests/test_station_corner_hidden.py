"""A station whose own corner a chair hides is still verified to its tolerance (issue 11, the
chairs family's seed 1003: "not at the station" at station 5).

``maps/ias/scenarios/chair_hides_corner.toml``: a chair 1.4 m before station 5 hides the
room corners it is localized with; the corners left in view are 4 m off with arms 0.4 m
long, and a fix from them is good to 5 cm only. The verification takes the scan matched to
every wall in view (:func:`core.stationfix.refine_by_map`).
"""

from __future__ import annotations

import math
from functools import cache

from core.events import NavState
from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, scenario

AT_STATION = {NavState.CORRECTING, NavState.TURNING, NavState.VERIFYING}


@cache
def leg_to_5():
    """GoTo(5) from station 4, and the estimate's error (m) in every cycle at the station
    from its first verification on."""
    session = Session(MAP, scenario("chair_hides_corner"))
    errors: list[float] = []
    verified = []

    def watch(rec):
        if rec.output.state is NavState.VERIFYING:
            verified.append(True)
        if verified and rec.output.state in AT_STATION:
            t, e = rec.truth.pose, rec.output.estimate
            errors.append(math.hypot(t.x - e.x, t.y - e.y))

    return run_leg(session, 5, max_time_s=300.0, on_cycle=watch), errors


def test_a_station_whose_corner_a_chair_hides_is_reached_within_its_tolerance():
    leg, _ = leg_to_5()
    assert leg.ok, leg.message
    assert leg.final_error_m <= 0.05 and leg.final_heading_error_deg <= 3.0


def test_a_station_whose_corner_a_chair_hides_is_verified_by_the_walls_in_view():
    leg, _ = leg_to_5()
    said = [e["text"] for e in leg.events if e["kind"] == "fix"]
    assert any(t.startswith("localized at 5 by map match") for t in said), said


def test_with_the_corner_hidden_the_estimate_holds_within_2_cm_at_the_station():
    _, errors = leg_to_5()
    assert errors and max(errors) <= 0.02, max(errors)
