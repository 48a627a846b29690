"""The robot's size and the navigator's two circles around a waypoint, defined once (m).

Everyone who needs them imports them from here: the gradient method and the waypoint checks
(the robot's radius), the navigator's configuration (the reach and clearance radii), the
simulator (the contact circle) and the console's map (the circles it draws).

>>> ROBOT_RADIUS < CLEARANCE_RADIUS < REACH_RADIUS
True
"""

from __future__ import annotations

ROBOT_RADIUS = 0.27
"""Radius (m) of the circle around the robot centre that encloses the PeopleBot's base
(about 0.47 x 0.38 m): the simulator's contact circle, the gradient method's forbidden
distance, and the least clearance of a waypoint."""

REACH_RADIUS = 0.6
"""Cyan circle (m): an intermediate point counts as reached within it."""

CLEARANCE_RADIUS = 0.35
"""Magenta circle (m): the next point is occupied when something is seen within it."""
