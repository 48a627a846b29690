"""Doors with people in them (issue 11): a closed door is a leaf in the wall's line filling
the gap; someone standing in the gap or before it is waited for, and the door judged again.

The navigator runs have their own scenario files in ``tests/data/doorway/``; the geometry
cases cast the real simulator's rays (:func:`sim.raycast.cast_rays`) at a wall with a gap.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np

from core.doorcheck import door_shut, gap_view, measure_opening
from core.doors import DoorGap
from core.events import Reason
from core.frames import LASER_ANGLES
from core.geometry import Pose
from core.interpoints import Door, Orientation
from core.navigator import NavConfig
from core.robot import ROBOT_RADIUS
from robias_console.legs import LegResult, run_leg
from robias_console.paths import default_map_dir
from robias_console.record import CycleRecord
from robias_console.session import Session
from sim.contents import DOOR_CLEARANCE
from sim.raycast import box_segments, cast_rays

DATA = Path(__file__).parent / "data" / "doorway"
PCLABOR = (16.2, 8.35)


@cache
def leg(name: str) -> tuple[LegResult, tuple]:
    """GoTo(2) from point 1 under ``name``; also (the robot's true y when the PC-Labor 2 door
    shut or None, whether it is shut at the end)."""
    session = Session(default_map_dir(), DATA / f"{name}.toml", None, NavConfig())
    seen: dict[str, object] = {"shut_at_y": None, "shut": False}

    def watch(rec: CycleRecord) -> None:
        shut = not rec.truth.doors[PCLABOR]
        if shut and seen["shut_at_y"] is None:
            seen["shut_at_y"] = rec.truth.pose.y
        seen["shut"] = shut

    result = run_leg(session, 2, max_time_s=300.0, on_cycle=watch)
    return result, (seen["shut_at_y"], seen["shut"])


def events(result: LegResult) -> list[tuple[str, str]]:
    return [(e["kind"], e["text"]) for e in result.events]


def first(evs: list[tuple[str, str]], kind: str) -> int:
    return next(i for i, (k, _) in enumerate(evs) if k == kind)


def test_someone_standing_in_the_open_doorway_is_waited_for_not_a_closed_door():
    result, _ = leg("someone_in_the_open_doorway")
    evs = events(result)
    assert result.ok
    assert not any(k == "doorclosed" for k, _ in evs)
    wait = first(evs, "doorway")
    assert "in the doorway between 33 and 43" in evs[wait][1]
    assert "waiting up to 10 s" in evs[wait][1]
    assert first(evs, "dooropen") > wait       # looked again once they walked on


def test_someone_before_a_closed_door_is_waited_for_then_the_door_is_closed():
    result, _ = leg("someone_before_the_closed_door")
    evs = events(result)
    assert (result.outcome, result.reason) == ("ERROR", Reason.DOOR_CLOSED.value)
    assert not any(k == "dooropen" for k, _ in evs)      # their shadow is no opening
    assert first(evs, "doorway") < first(evs, "doorclosed")
    assert any(k == "alternative" and "rule b" in t for k, t in evs)


def test_something_that_stays_in_the_doorway_is_left_to_the_usual_rules_not_door_closed():
    result, _ = leg("something_stays_in_the_doorway")
    evs = events(result)
    assert (result.outcome, result.reason) == ("ERROR", Reason.WAY_BLOCKED.value)
    assert not any(k == "doorclosed" for k, _ in evs)
    assert any(k == "doorway" and "still taken after 10.0 s" in t for k, t in evs)
    assert any(k == "alternative" and "rule c" in t for k, t in evs)


def test_a_door_told_to_close_with_the_robot_in_it_closes_behind_it():
    result, (shut_at_y, shut_at_end) = leg("door_closes_with_the_robot_in_it")
    assert result.ok and result.bumper_contacts == 0
    assert shut_at_end
    # it shut once the robot's body was DOOR_CLEARANCE clear of the gap box (y 8.3 .. 8.4)
    assert shut_at_y < 8.3 - ROBOT_RADIUS - DOOR_CLEARANCE + 0.01


def test_a_door_that_shuts_just_before_the_robot_is_door_closed_without_a_contact():
    result, (shut_at_y, _) = leg("door_shuts_just_before_the_robot")
    assert (result.outcome, result.reason) == ("ERROR", Reason.DOOR_CLOSED.value)
    assert shut_at_y > 8.4 + ROBOT_RADIUS + DOOR_CLEARANCE    # it shut before the robot
    assert result.bumper_contacts == 0 and result.forward_contacts == 0


# -- what the beams through a gap show: a wall y = 3 m with a gap x 2 .. 3 m, room behind
WALLS = np.array([[0.0, 3.0, 2.0, 3.0], [3.0, 3.0, 6.0, 3.0], [0.0, 6.0, 6.0, 6.0]])
GAP = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)
LEAF = box_segments(2.0, 2.95, 3.0, 3.05)


def scan(pose: Pose, segments: np.ndarray, circles=None) -> np.ndarray:
    ang = LASER_ANGLES + pose.theta
    circ = np.zeros((0, 3)) if circles is None else np.array(circles, dtype=float)
    return cast_rays(pose.x, pose.y, np.cos(ang), np.sin(ang), segments, circ, 8.0)


def test_a_leaf_in_the_gap_is_shut_even_seen_with_a_heading_error():
    true = Pose(2.5, 1.6, math.pi / 2)
    ranges = scan(true, np.vstack([WALLS, LEAF]))
    believed = Pose(2.5, 1.6, math.pi / 2 + math.radians(3.0))
    assert gap_view(ranges, believed, GAP).shut()
    assert door_shut(ranges, believed, GAP) is True


def test_someone_just_behind_the_open_gap_is_no_shut_door():
    pose = Pose(2.5, 0.85, math.pi / 2)  # as people seed 1043: walking past outside the gap
    ranges = scan(pose, WALLS, [(2.5, 3.37, 0.224)])
    view = gap_view(ranges, pose, GAP)
    assert view.blocked_fraction() >= 0.5 and not view.shut()
    assert door_shut(ranges, pose, GAP) is False


def test_someone_standing_in_the_open_gap_is_no_shut_door():
    pose = Pose(2.5, 1.6, math.pi / 2)
    ranges = scan(pose, WALLS, [(2.5, 3.0, 0.3)])
    assert not gap_view(ranges, pose, GAP).shut()
    assert measure_opening(ranges, pose, GAP) is None


def test_the_shadow_of_someone_before_a_closed_door_is_no_opening():
    pose = Pose(3.1, 1.6, math.pi / 2 + 0.3)   # the door seen obliquely, someone before it
    ranges = scan(pose, np.vstack([WALLS, LEAF]), [(2.5, 2.6, 0.25)])
    assert measure_opening(ranges, pose, GAP) is None
    assert not gap_view(ranges, pose, GAP).shut()
