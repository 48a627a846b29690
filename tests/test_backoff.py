"""Backing off after a bumper contact: never blind into what the grid holds on the other side.

people_rude seed 1027 of the nightly campaign: someone walked into the robot's back beside the
east door of Prozesslabor 2; the back-off drove the robot forward into the door jamb (a contact
driven into). The robot's pose there, on the real IAS map, is the case below.
"""

from __future__ import annotations

import math

from core.following import backoff_clear
from core.geometry import Pose
from core.localgrid import LocalGrid
from core.navconfig import NavConfig
from core.robot import ROBOT_RADIUS
from core.world import parse_world
from tests.navhelpers import MAP

WORLD = parse_world((MAP / "Ias.wld").read_text())
CFG = NavConfig()
BACKOFF = CFG.backoff_speed * CFG.backoff_s
AT_THE_JAMB = Pose(12.32, 8.56, math.radians(-129.6))   # facing the jamb at x = 12.1 m


def _window(pose: Pose):
    return LocalGrid(WORLD).window((pose.x, pose.y), 0.0)


def test_a_back_off_forward_into_a_door_jamb_is_refused():
    assert not backoff_clear(_window(AT_THE_JAMB), AT_THE_JAMB, CFG.backoff_speed, BACKOFF,
                             ROBOT_RADIUS)


def test_a_back_off_away_from_the_jamb_is_allowed():
    assert backoff_clear(_window(AT_THE_JAMB), AT_THE_JAMB, -CFG.backoff_speed, BACKOFF,
                         ROBOT_RADIUS)


def test_a_back_off_along_the_free_corridor_is_allowed():
    pose = Pose(9.0, 9.6, 0.0)                           # point 35, the corridor's middle
    assert backoff_clear(_window(pose), pose, CFG.backoff_speed, BACKOFF, ROBOT_RADIUS)
    assert backoff_clear(_window(pose), pose, -CFG.backoff_speed, BACKOFF, ROBOT_RADIUS)
