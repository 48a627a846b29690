"""Bumper contacts (issue 11): a contact the robot made with something fixed is marked where the
bumper felt it and counted towards the bump limit; a contact someone made on the robot counts
for nothing; someone at the station is waited for, not "target blocked".

Each navigation case has its own scenario file in ``tests/data/contacts/``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from core.contacts import BUMPER_BEARING, ContactReader, came_near, contact_marks, made_by_robot
from core.frames import BUMPER_COUNT
from core.geometry import Pose
from core.navconfig import NavConfig
from robias_console.legs import run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

DATA = Path(__file__).parent / "data" / "contacts"
MAP = default_map_dir()


def _leg(name: str, station: int, config: NavConfig | None = None):
    session = Session(MAP, DATA / f"{name}.toml", config=config)
    return run_leg(session, station, max_time_s=300.0), session


def _kinds(result) -> list[str]:
    return [e["kind"] for e in result.events]


# --------------------------------------------------------------------------- the robot
def test_a_box_corner_touched_while_creeping_past_it_is_marked_and_passed_round():
    # the forward guard (core/forwardguard.py) keeps the robot off that corner: off here, so
    # that the contact and its mark are what is tested
    result, _ = _leg("box_corner_behind_door", 4, NavConfig(forward_guard=False))
    assert result.ok, result.events[-5:]
    assert _kinds(result).count("bump") == 1     # touched once: the next plan keeps off it
    assert "alternative" not in _kinds(result)   # no rule c from the bump limit


def test_contacts_people_made_on_the_robot_do_not_count_towards_the_bump_limit():
    # without the forward guard and the walker watch: with them the robot stands sooner beside
    # the walker, who then meets it while it waits or not at all: "bumped" untested
    result, session = _leg("laps_across_the_corridor", 4,
                           NavConfig(forward_guard=False, walker_watch=False))
    assert result.ok, result.events[-5:]
    assert result.bumper_contacts >= 1 and result.forward_contacts == 0
    assert "bumped" in _kinds(result)            # "someone bumped into me: moving away"
    assert "bump" not in _kinds(result)          # none was counted
    assert session.navigator.follower.bumps == 0


def test_someone_walking_into_the_robot_at_the_station_is_no_target_blocked():
    result, _ = _leg("walker_behind_station_3", 3)
    assert result.bumper_contacts >= 1
    assert result.ok, result.events[-5:]
    waits = [e["text"] for e in result.events if e["kind"] == "passerby"]
    assert any("someone is at the station: waiting up to 60 s" in w for w in waits)


# --------------------------------------------------------------------------- the functions
_bumpers = st.lists(st.booleans(), min_size=BUMPER_COUNT, max_size=BUMPER_COUNT).map(tuple)


@given(_bumpers)
def test_a_robot_that_stands_never_made_a_contact(bumpers):
    assert not made_by_robot(bumpers, 0.0, 0.0)


@given(_bumpers, st.floats(0.01, 0.8))
def test_a_robot_moving_away_from_every_pressed_bumper_did_not_make_the_contact(bumpers, v):
    ahead = np.cos(BUMPER_BEARING) > 0.0
    pressed = np.asarray(bumpers)
    # backing away from contacts ahead only, or driving away from contacts behind only
    if pressed.any() and not (pressed & ~ahead).any():
        assert not made_by_robot(bumpers, -v, -v)
    if pressed.any() and not (pressed & ahead).any():
        assert not made_by_robot(bumpers, v, v)


def test_a_contact_keeps_who_made_it_while_it_lasts():
    reader, front = ContactReader(), (False, False, True) + (False,) * 7
    reader.sent(0.1)
    assert reader.see(front, 0.1).by_robot
    for _ in range(5):                           # the robot stands against it
        reader.sent(0.0)
        contact = reader.see(front, 0.0)
    assert contact.by_robot and not contact.begun


def test_contact_marks_lie_inside_the_circle_on_the_pressed_side_only():
    pose = Pose(3.0, 4.0, 0.7)
    marks = contact_marks(pose, (True,) + (False,) * 9, 0.27, 0.1)   # front left, +72 deg
    d = np.hypot(marks[:, 0] - pose.x, marks[:, 1] - pose.y)
    assert np.allclose(d, 0.245)
    bearing = np.degrees(np.arctan2(marks[:, 1] - pose.y, marks[:, 0] - pose.x) - pose.theta)
    assert bearing.min() >= 54.0 - 1e-6 and bearing.max() <= 90.0 + 1e-6


def test_cells_something_came_into_count_only_within_the_time_and_radius():
    moved = np.full((60, 60), -np.inf)
    moved[30, 30] = moved[31, 30] = 10.0          # (1.0, 1.0), (1.1, 1.0) with pad 20
    moved[45, 30] = 10.0                          # 1.5 m away
    assert came_near(moved, 20, 0.1, 1.0, 1.0, 0.5, 9.0) == 2
    assert came_near(moved, 20, 0.1, 1.0, 1.0, 0.5, 10.0) == 0
