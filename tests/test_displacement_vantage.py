"""Displacement in steps (issue 11): when the free positions on an occupied door point's axis
are hidden from the robot -- beyond the very box that covers the point -- the robot goes to
look from a vantage point beside it and judges them once it sees them, on what the laser
sees; a provisional position is never trusted. :mod:`core.displacement` on synthetic windows,
and the navigator on the real map with the real simulator, one scenario file each in
``tests/data/displacement/``.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core.displacement import beams_reach, displaced_point, in_sight, in_view, vantage_point
from core.events import Event, Reason
from core.frames import LASER_ANGLES
from core.geometry import Pose
from core.robot import CLEARANCE_RADIUS
from core.wavefront import intrinsic_cost
from robias_console.legs import LegResult, run_leg
from robias_console.paths import default_map_dir
from robias_console.record import CycleRecord
from robias_console.session import Session
from tests.roomhelpers import DOOR, POINT, RES, room, window

DATA = Path(__file__).parent / "data" / "displacement"
MAP = default_map_dir()
BELOW = (2.0, 1.5)                              # the robot, below the box on the point
NO_RETURN = np.full(LASER_ANGLES.size, np.inf)


# --------------------------------------------------------------------------- core.displacement
# the seen face of a box on the point: the grid is empty behind it, where no beam has been
FACE = (1.6, 3.2, 2.4, 3.2)


def test_a_free_position_hidden_beyond_the_box_is_taken_only_as_provisional():
    occ = room(FACE)
    args = (window(occ), intrinsic_cost(occ, RES), BELOW, POINT, DOOR)
    assert displaced_point(*args, clearance=CLEARANCE_RADIUS) is None
    d = displaced_point(*args, clearance=CLEARANCE_RADIUS, unseen=True)
    assert d is not None and not d.seen
    assert d.x == DOOR.x and d.y > 3.2 + CLEARANCE_RADIUS and d.toward_door


def test_a_position_in_sight_is_taken_before_a_nearer_hidden_one():
    # the robot beside the box, to its left: the axis above the box is in sight from there,
    # the positions below the box are nearer the point but their way to the door is not free
    occ = room((1.7, 3.2, 2.3, 3.6))
    d = displaced_point(window(occ), intrinsic_cost(occ, RES), (0.6, 4.2), POINT, DOOR,
                        clearance=CLEARANCE_RADIUS, unseen=True)
    assert d is not None and d.seen and d.y > 3.6


def test_the_grid_alone_is_no_sight_when_the_scan_ends_short_of_the_position():
    # the grid has forgotten the box's face (the laser turned away), the scan has not
    occ = room()
    win, robot = window(occ), Pose(2.0, 1.5, math.pi / 2)
    short = np.full(LASER_ANGLES.size, 1.7)               # the box's face 1.7 m ahead
    assert in_view(win, (robot.x, robot.y), (2.0, 4.0), DOOR)
    assert in_view(win, (robot.x, robot.y), (2.0, 4.0), DOOR, (NO_RETURN, robot))
    assert not in_view(win, (robot.x, robot.y), (2.0, 4.0), DOOR, (short, robot))
    d = displaced_point(win, intrinsic_cost(occ, RES), (robot.x, robot.y), POINT, DOOR,
                        clearance=CLEARANCE_RADIUS, unseen=True, scan=(short, robot))
    assert d is not None and not d.seen                   # taken, but only to look at


@settings(max_examples=80, deadline=None)
@given(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(-math.pi, math.pi),
       st.floats(0.3, 5.0), st.floats(-math.pi, math.pi))
def test_the_laser_sees_a_position_free_only_in_its_field_of_view(x, y, theta, r, bearing):
    pose = Pose(x, y, theta)
    p = np.array([[x + r * math.cos(theta + bearing), y + r * math.sin(theta + bearing)]])
    ahead = abs(bearing) <= math.pi / 2 - 1e-6
    assert beams_reach(NO_RETURN, pose, p)[0] == ahead or abs(abs(bearing) - math.pi / 2) < 1e-3
    assert not beams_reach(np.full(LASER_ANGLES.size, r - 0.05), pose, p)[0]


def test_the_vantage_point_lies_beside_the_box_in_sight_of_the_robot_and_of_the_axis():
    occ = room(FACE)
    cost = intrinsic_cost(occ, RES)
    v = vantage_point(window(occ), cost, BELOW, (2.0, 4.0), DOOR, clearance=CLEARANCE_RADIUS)
    assert v is not None
    win = window(occ)
    assert in_sight(win, BELOW, np.array([v]))[0]                   # known free: seen now
    assert in_view(win, v, (2.0, 4.0), DOOR)                         # the axis beyond the box
    assert not (1.6 - CLEARANCE_RADIUS < v[0] < 2.4 + CLEARANCE_RADIUS and v[1] > 3.2)
    assert v[1] < DOOR.y                                             # on the point's side


def test_no_vantage_point_when_nothing_in_sight_of_the_robot_sees_the_axis():
    occ = room(FACE)
    occ[:, 25] = True                                     # a wall across the room at y = 2.5
    occ[19:22, 25] = False                                # ... with a slot the robot cannot use
    assert vantage_point(window(occ), intrinsic_cost(occ, RES), BELOW, (2.0, 4.0), DOOR,
                         clearance=CLEARANCE_RADIUS) is None


# --------------------------------------------------------------------------- the navigator
@cache
def _leg(name: str, station: int) -> LegResult:
    """GoTo(station) in a scenario of tests/data/displacement/, its events with data."""
    session = Session(MAP, DATA / f"{name}.toml")
    events: list[Event] = []

    def watch(rec: CycleRecord) -> None:
        events.extend(rec.output.events)

    result = run_leg(session, station, max_time_s=400.0, on_cycle=watch)
    result.events = [e for e in events if e.kind in ("looking", "looked", "displaced",
                                                     "alternative", "bump")]
    return result


def _kinds(result: LegResult, kind: str) -> list[Event]:
    return [e for e in result.events if e.kind == kind]


def test_a_box_hiding_the_axis_beyond_point_43_is_looked_round_and_station_4_reached():
    result = _leg("box_hides_axis_43", 4)
    assert result.ok, result.events
    (looking,) = _kinds(result, "looking")
    assert looking.data["point"] == 43 and looking.data["vantage"] is not None
    assert looking.data["vantage"][0] > 16.45 + 0.27               # beside the box, east
    (displaced,) = _kinds(result, "displaced")
    assert displaced.data["x"] == 16.2 and displaced.data["y"] >= 7.05 + 0.35
    assert displaced.cycle > looking.cycle                # judged on what it saw there
    assert not _kinds(result, "alternative")              # rule a would cut 4, 5 and 6 off
    assert result.forward_contacts == 0


def test_a_box_hiding_the_way_from_point_33_to_its_door_is_looked_round_and_station_2_reached():
    result = _leg("box_beside_33", 2)
    assert result.ok, result.events
    (looking,) = _kinds(result, "looking")
    assert looking.data["point"] == 33 and looking.data["y"] > 9.5
    assert not _kinds(result, "alternative")              # rule a would cut station 2 off
    assert result.forward_contacts == 0


def test_a_hidden_position_that_is_not_there_is_given_up_and_rule_a_applies():
    result = _leg("deep_box_on_43", 4)
    assert result.reason == Reason.WAY_BLOCKED.value
    assert _kinds(result, "looking") and not _kinds(result, "displaced")
    assert [e.text for e in _kinds(result, "alternative")] == [
        "point occupied: rule a: remove all edges of the occupied door point 43"]
    assert result.bumper_contacts == 0                    # never driven into the box
