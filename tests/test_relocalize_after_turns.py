"""A turn on the spot errs like a drive: after ``relocalize_every_deg`` of turning the estimate
localizes again on the way (issue 11, the obstacles family's seed 1027: at station 8 the
robot turned to and fro between two ways round two boxes, its heading drifted 4 degrees, every
laser return was placed rotated, and the passage beside a box looked narrower than it is).

``maps/ias/scenarios/boxes_before_point_7.toml``: the two boxes, the robot at station 8.
"""

from __future__ import annotations

import math
from functools import cache

from core.geometry import wrap_angle
from robias_console.legs import run_leg
from robias_console.session import Session
from tests.navhelpers import MAP, scenario


@cache
def leg_to_7():
    """GoTo(7) from station 8; the largest heading error (deg) of the estimate on the way."""
    session = Session(MAP, scenario("boxes_before_point_7"))
    worst = [0.0]

    def watch(rec):
        d = abs(math.degrees(wrap_angle(rec.truth.pose.theta - rec.output.estimate.theta)))
        worst[0] = max(worst[0], d)

    return run_leg(session, 7, max_time_s=300.0, on_cycle=watch), worst[0]


def test_turning_on_the_spot_beside_the_boxes_the_heading_stays_within_2_5_degrees():
    leg, worst = leg_to_7()
    assert leg.ok, leg.message
    assert worst <= 2.5

