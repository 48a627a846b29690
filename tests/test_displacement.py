"""An occupied door point whose way is free is displaced on its door's axis, not cut
(issue 11): :mod:`core.displacement` on synthetic windows, and the navigator on the real map
with the real simulator, one scenario file each in ``tests/data/displacement/``.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core.alternatives import Situation, find_alternative
from core.displacement import (
    axis_positions,
    displaced_point,
    in_sight,
    past_door,
    square_distance,
)
from core.events import Event, Reason
from core.interpoints import Door, Orientation
from core.robot import CLEARANCE_RADIUS
from core.wavefront import intrinsic_cost
from robias_console.legs import LegResult, run_leg
from robias_console.paths import default_map_dir
from robias_console.record import CycleRecord
from robias_console.session import Session
from tests.roomhelpers import DOOR, POINT, RES, room, window

DATA = Path(__file__).parent / "data" / "displacement"
MAP = default_map_dir()


# --------------------------------------------------------------------------- core.displacement
def _displace(occ: np.ndarray, robot=(2.0, 6.5), point=POINT, **kw):
    return displaced_point(window(occ), intrinsic_cost(occ, RES), robot, point, DOOR,
                           clearance=kw.pop("clearance", CLEARANCE_RADIUS), **kw)


def test_a_box_on_a_door_point_moves_the_point_to_the_nearest_free_position_on_the_axis():
    d = _displace(room((1.7, 3.2, 2.3, 3.6)))           # the box's top is 0.1 m above 3.5
    assert (d.x, round(d.y, 2)) == (2.0, 4.05)           # beyond 3.6 + half a cell + 0.35
    assert d.toward_door and math.isclose(d.shift, 0.55)


def test_a_box_nearer_the_door_side_moves_the_point_away_from_the_door():
    d = _displace(room((2.25, 3.6, 2.6, 4.2)))          # beside the axis, door side of 3.5
    assert d is not None and not d.toward_door
    assert d.x == 2.0 and d.y < POINT[1]


def test_no_displacement_when_what_occupies_the_point_stands_on_its_way_to_the_door():
    # a box across the axis between the point and the door: the robot could stand beside it
    # but could not come through the door straight from there
    assert _displace(room((1.6, 3.7, 2.4, 4.3)), robot=(3.5, 2.0)) is None


def test_no_displacement_nearer_the_door_than_door_min():
    occ = room((1.6, 3.0, 2.4, 4.2))                    # free only beyond 4.6, 0.4 m off
    assert _displace(occ) is None
    assert _displace(occ, door_min=0.3) is not None


def test_in_front_of_the_door_a_position_in_sight_may_lie_nearer_than_door_min():
    occ = room((1.6, 3.0, 2.4, 4.1))                    # free only beyond 4.5, 0.45 m off
    assert _displace(occ) is None
    d = _displace(occ, front_min=0.4)                    # seen from beyond the door
    assert d is not None and d.seen and math.isclose(DOOR.y - d.y, 0.45)


def test_a_provisional_position_keeps_door_min_with_front_min():
    # from below the box the positions in front of the door are hidden behind it: the free
    # cells there may be the box's unseen rest
    occ = room((1.6, 3.0, 2.4, 4.1))
    assert _displace(occ, robot=(2.0, 1.5), door_min=0.4, unseen=True) is not None
    assert _displace(occ, robot=(2.0, 1.5), front_min=0.4, unseen=True) is None


def test_no_displacement_farther_than_max_shift():
    occ = room((1.6, 3.0, 2.4, 3.8))                    # free beyond 4.2: 0.75 m off
    assert _displace(occ, max_shift=0.7) is None
    assert math.isclose(_displace(occ, max_shift=0.8).shift, 0.75)


def test_no_displacement_to_a_position_the_robot_cannot_reach():
    occ = room((1.7, 3.2, 2.3, 3.6))
    occ[:, 70] = True                                    # the robot walled in beyond the door
    assert _displace(occ, robot=(2.0, 7.5)) is None


def test_no_displacement_to_a_position_out_of_sight():
    # only the near face of a crate is seen (y = 3.2): the grid is empty behind it, where
    # no beam has been; the robot looks from below, the point is above the crate's face
    occ = room((1.6, 3.2, 2.4, 3.2))
    assert _displace(occ, robot=(2.0, 1.0), point=(2.0, 3.45)) is None


def test_in_sight_is_blocked_by_an_occupied_cell_on_the_line():
    occ = np.zeros((20, 5), dtype=bool)
    occ[10, 2] = True
    win = window(occ)
    seen = in_sight(win, (0.2, 0.2), np.array([[1.5, 0.2], [1.5, 0.4], [1.0, 0.2], [5.0, 0.2]]))
    assert seen.tolist() == [False, True, True, False]   # the last one is outside


@settings(max_examples=60, deadline=None)
@given(st.floats(0.8, 3.2), st.floats(1.8, 4.6), st.floats(0.2, 0.9), st.floats(0.2, 0.9),
       st.floats(0.5, 1.5), st.floats(0.3, 0.9))
def test_a_displaced_point_is_always_on_the_axis_free_and_within_its_bounds(
        bx, by, w, h, max_shift, door_min):
    occ = room((bx - w / 2, by - h / 2, bx + w / 2, by + h / 2))
    d = _displace(occ, max_shift=max_shift, door_min=door_min)
    if d is None:
        return
    assert d.x == DOOR.x and d.y < DOOR.y                # on the axis, on the point's side
    assert d.shift <= max_shift + 1e-9
    assert DOOR.y - d.y >= door_min - 1e-9
    xy = np.array([[d.x, d.y]])
    assert square_distance(occ, window(occ), xy)[0] > CLEARANCE_RADIUS
    cost = intrinsic_cost(occ, RES)
    lane = np.arange(round(d.y / RES), 51)
    assert np.isfinite(cost[20, lane]).all()             # the straight way to the door


def test_axis_positions_lie_on_the_points_side_within_the_bounds():
    xy, t = axis_positions((2.0, 6.2), DOOR, max_shift=1.0, door_min=0.8, step=0.05)
    assert (xy[:, 0] == 2.0).all() and (xy[:, 1] > DOOR.y).all()
    assert t.min() >= 0.8 - 1e-9 and np.abs(xy[:, 1] - 6.2).max() <= 1.0 + 1e-9


# --------------------------------------------------------------------------- the navigator
@cache
def _leg(name: str, station: int) -> tuple[LegResult, float, tuple[Event, ...]]:
    """GoTo(station) in a scenario of tests/data/displacement/; also the largest distance
    (m) between the estimate and the true pose during the leg, and its events with data."""
    session = Session(MAP, DATA / f"{name}.toml")
    worst = [0.0]
    events: list[Event] = []

    def watch(rec: CycleRecord) -> None:
        t, e = rec.truth.pose, rec.output.estimate
        worst[0] = max(worst[0], math.hypot(t.x - e.x, t.y - e.y))
        events.extend(rec.output.events)

    result = run_leg(session, station, max_time_s=300.0, on_cycle=watch)
    return result, worst[0], tuple(events)


def _events(events: tuple[Event, ...], kind: str) -> list[Event]:
    return [e for e in events if e.kind == kind]


def test_a_box_on_point_38_is_passed_on_the_door_axis_and_station_4_reached():
    result, _, events = _leg("box_on_38", 4)
    assert result.ok, result.events[-5:]
    (displaced,) = _events(events, "displaced")
    assert displaced.data["point"] == 38 and displaced.data["toward_door"]
    assert displaced.data["x"] == 1.8 and 7.2 < displaced.data["y"] < 7.8
    assert not _events(events, "alternative")            # rule a would cut 4, 5 and 6 off
    assert result.forward_contacts == 0


def test_localizing_at_a_displaced_point_keeps_the_estimate_true():
    result, worst, events = _leg("box_on_38", 4)
    fixes = [e for e in _events(events, "fix") if e.data["point"] == 38]
    assert fixes and all(e.data["moved_m"] < 0.05 for e in fixes)
    assert worst < 0.1
    assert result.final_error_m <= 0.05


def test_someone_standing_on_a_door_point_in_the_corridor_is_passed_in_front_of_the_door():
    result, _, events = _leg("standing_on_33", 2)
    assert result.ok, result.events[-5:]
    displaced = [e for e in _events(events, "displaced") if e.data["point"] == 33]
    # aimed at last 0.4 .. 0.6 m from the door centre (8.35), in front of it: no position
    # at the reach radius or farther keeps its clearance circle free of them
    assert displaced and 8.75 - 1e-9 <= displaced[-1].data["y"] < 8.95
    assert not _events(events, "alternative") and result.forward_contacts == 0


def test_a_box_at_a_door_point_lets_the_robot_through_its_door_both_ways():
    session = Session(MAP, DATA / "box_at_33_in_and_out.toml")
    legs = [run_leg(session, station, max_time_s=900.0) for station in (2, 3, 4)]
    assert [leg.reason for leg in legs] == ["reached"] * 3, [leg.events[-3:] for leg in legs]
    assert any(e["kind"] == "displaced" for e in legs[2].events)   # out by the door's front


def test_someone_pacing_through_a_door_point_is_passed_in_front_of_the_door():
    result, _, events = _leg("pacing_through_33", 2)
    assert result.ok, result.events[-5:]
    assert result.bumper_contacts == 0
    rules = [e.text for e in _events(events, "alternative")]
    assert not [r for r in rules if "rule a" in r]       # the door is not cut
    last = [e for e in _events(events, "displaced") if e.data["point"] == 33][-1]
    assert last.data["toward_door"] and 8.75 - 1e-9 <= last.data["y"] < 8.95


def test_the_door_wait_looks_again_and_aims_at_a_position_freed_meanwhile():
    # someone in front of the door steps back onto point 33 at 30 s and stays there: the
    # point stays occupied, the door's front is free; one look at the wait's end (60 s)
    # would have kept the robot standing 30 s longer
    result, _, events = _leg("steps_back_on_33", 2)
    assert result.ok, result.events[-5:]
    wait = next(i for i, e in enumerate(events) if e.kind == "passerby" and "door" in e.text)
    freed = [e for e in events[wait:] if e.kind == "displaced"]
    assert freed and "still occupied" in freed[0].text and freed[0].data["waited_s"] < 30.0
    assert 8.75 - 1e-9 <= freed[0].data["y"] < 8.95
    assert not _events(events, "waited") and not _events(events, "alternative")


def test_a_crate_in_front_of_the_door_still_gets_rule_a_after_the_door_wait():
    result, _, events = _leg("door_front_blocked", 2)
    assert result.reason == Reason.WAY_BLOCKED.value
    assert not _events(events, "displaced")
    (wait,) = _events(events, "passerby")
    assert wait.data["wait_s"] == 60.0 and "60 s" in wait.text
    rules = [e.text for e in _events(events, "alternative")]
    assert rules == ["point occupied: rule a: remove all edges of the occupied door point 33"]


def test_someone_standing_in_front_of_the_door_is_waited_for_longer_and_station_2_reached():
    result, _, events = _leg("standing_before_33", 2)
    assert result.ok, result.events[-5:]
    (wait,) = [e for e in _events(events, "passerby") if "door" in e.text]
    assert wait.data["wait_s"] == 60.0
    passed = _events(events, "passed")
    assert passed and passed[0].data["waited_s"] > 20.0   # past a passer-by's wait
    assert not _events(events, "alternative") and result.forward_contacts == 0


def test_an_occupied_point_behind_a_door_the_robot_came_through_is_skipped():
    g = nx.Graph()
    g.add_edge(37, 38, length=2.9, cost=1.0, weight=2.9, door=Door(1.8, 8.35,
                                                                     Orientation.HORIZONTAL))
    g.add_edge(38, 4, length=1.5, cost=1.2, weight=1.8, door=None)
    before = find_alternative(g, Situation.POINT_OCCUPIED, (37, 38, 4), 1)
    after = find_alternative(g, Situation.POINT_OCCUPIED, (37, 38, 4), 1, through_door=True)
    assert before.rule.startswith("a: ") and before.error is Reason.WAY_BLOCKED
    assert after.skip_to == 2 and after.rule.startswith("b.2: ")
    assert after.graph is g                              # nothing is cut


def test_a_robot_is_through_a_door_only_once_its_body_is_past_the_wall():
    door, point = Door(1.8, 8.35, Orientation.HORIZONTAL), (1.8, 6.7)
    assert past_door((1.5, 7.9), point, door, 0.37)
    assert not past_door((1.8, 8.1), point, door, 0.37)  # still in the doorway
    assert not past_door((1.8, 9.6), point, door, 0.37)  # on the corridor side
