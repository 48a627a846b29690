"""OK means at the station (issue 11, item 6, and the final-error bar): within 0.05 m and
3 degrees of it, verified by a fix; otherwise ERROR "not at the station".

Each case has its own scenario file in ``tests/data/final_approach/``; the tours run every
station of the floor.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

from core.events import Reason
from core.navigator import NavConfig
from robias_console.legs import LegResult, run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

DATA = Path(__file__).parent / "data" / "final_approach"
STATIONS = tuple(range(2, 11))
BAR_M, BAR_DEG = 0.05, 3.0
DEFAULT = NavConfig()


@cache
def tour(name: str, config: NavConfig = DEFAULT, stations=STATIONS) -> list[LegResult]:
    session = Session(default_map_dir(), DATA / f"{name}.toml", None, config)
    return [run_leg(session, s, max_time_s=600.0, on_error="skip") for s in stations]


def off_the_bar(legs: list[LegResult]) -> list[tuple[int, float, float]]:
    return [(r.station, round(r.final_error_m, 3), round(r.final_heading_error_deg, 1))
            for r in legs if r.ok and (r.final_error_m > BAR_M or
                                       r.final_heading_error_deg > BAR_DEG)]


def test_every_nominal_leg_ends_within_5_cm_and_3_degrees_of_its_station():
    legs = tour("nominal_tour")
    assert all(r.ok for r in legs), [(r.station, r.reason) for r in legs if not r.ok]
    assert off_the_bar(legs) == []


def test_with_5_percent_odometry_no_leg_is_ok_off_its_station():
    legs = tour("odometry_5_percent")
    assert off_the_bar(legs) == []
    assert {r.reason for r in legs} <= {Reason.REACHED.value, Reason.NOT_AT_STATION.value}


def test_a_station_still_off_after_the_last_pass_is_error_not_at_the_station():
    # one pass only: the turn at station 6 leaves the heading 7 degrees off (5 % odometry)
    (leg,) = tour("odometry_5_percent", NavConfig(final_passes=1), (6,))
    assert (leg.outcome, leg.reason) == ("ERROR", Reason.NOT_AT_STATION.value)
    said = [e["text"] for e in leg.events if e["kind"] == "unverified"]
    assert len(said) == 1 and said[0].startswith("not at the station 6: ")
    assert " m / " in said[0] and "deg off" in said[0]
    assert not math.isnan(leg.final_error_m)
