"""A way round obstacles that first leads away from the point is progress too (issue 11, the
obstacles family's seed 1027: "no progress towards 7" while the robot drove round two boxes).

``maps/ias/scenarios/detour_leads_away.toml``: a row of boxes across Prozesslabor 2 between
station 8 and station 7; the way goes west round its end and back east, and for longer than
``progress_window_s`` the straight distance to 7 grows. The way left to it (the navigation
function at the robot) shrinks all along.
"""

from __future__ import annotations

from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, scenario


def test_a_way_round_a_row_of_boxes_that_first_leads_away_is_driven_to_the_end():
    leg = run_leg(Session(MAP, scenario("detour_leads_away")), 7, max_time_s=300.0)
    assert leg.ok, [e["text"] for e in leg.events if e["kind"] in ("blocked", "alternative")]
    assert leg.final_error_m <= 0.05 and leg.final_heading_error_deg <= 3.0
