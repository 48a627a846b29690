"""A door that closes after the door check said open (issue 11, item 5): "door closed", rule b.

Each case has its own scenario file in ``tests/data/late_doors/``; the door closes about a
second after the check, while the robot drives towards it.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from core.doorcheck import door_shut
from core.doors import DoorGap
from core.events import Reason
from core.frames import LASER_ANGLES
from core.geometry import Pose
from core.interpoints import Door, Orientation
from core.navigator import NavConfig
from robias_console.legs import LegResult, run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

DATA = Path(__file__).parent / "data" / "late_doors"


@cache
def leg(name: str, station: int) -> LegResult:
    session = Session(default_map_dir(), DATA / f"{name}.toml", None, NavConfig())
    return run_leg(session, station, max_time_s=600.0)


def kinds_and_texts(result: LegResult) -> list[tuple[str, str]]:
    return [(e["kind"], e["text"]) for e in result.events]


def test_a_door_that_closes_after_the_check_said_open_is_door_closed():
    result = leg("pclabor_door_closes_after_check", 2)
    assert (result.outcome, result.reason) == ("ERROR", Reason.DOOR_CLOSED.value)
    assert result.message == "Door closed, please open it"
    events = kinds_and_texts(result)
    opened = next(i for i, (k, _) in enumerate(events) if k == "dooropen")
    closed = next(i for i, (k, _) in enumerate(events) if k == "doorclosed")
    assert opened < closed  # the check said open; the door was found shut afterwards
    assert any(k == "alternative" and "rule b" in t for k, t in events)


def test_a_door_that_closes_after_the_check_is_passed_by_through_the_other_door():
    result = leg("east_door_closes_after_check", 10)
    assert result.ok
    events = kinds_and_texts(result)
    assert any(k == "alternative" and "rule b: remove the door edge 34-42" in t
               for k, t in events)
    assert any(k == "dooropen" and "between 37 and 38" in t for k, t in events)


GAP = DoorGap(Door(2.5, 3.0, Orientation.HORIZONTAL), 2.0, 3.0)


def ranges_to_line(pose: Pose, y: float, shorter: float = 0.0) -> np.ndarray:
    """Ranges from ``pose`` to the line at ``y`` (inf where a beam never reaches it)."""
    s = np.sin(LASER_ANGLES + pose.theta)
    with np.errstate(divide="ignore"):
        t = (y - pose.y) / s
    return np.where(t > 0, t - shorter, np.inf)


def test_a_leaf_in_the_gap_is_a_shut_door():
    pose = Pose(2.4, 1.8, np.pi / 2)
    assert door_shut(ranges_to_line(pose, 3.0), pose, GAP) is True


def test_an_open_door_is_not_shut():
    pose = Pose(2.4, 1.8, np.pi / 2)
    assert door_shut(ranges_to_line(pose, 5.0), pose, GAP) is False  # the room behind


def test_someone_standing_in_the_doorway_is_not_a_shut_door():
    pose = Pose(2.4, 1.8, np.pi / 2)
    assert door_shut(ranges_to_line(pose, 3.0, shorter=0.4), pose, GAP) is False


def test_a_robot_in_the_doorway_does_not_judge_the_door():
    pose = Pose(2.5, 2.9, 0.0)  # the jambs beside it lie on the door line
    assert door_shut(ranges_to_line(pose, 3.0), pose, GAP) is None
