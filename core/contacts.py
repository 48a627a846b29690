"""Bumper contacts: which ones the robot made, which ones were made on it, and what it touched.

A bumper says only that something touches the robot on one side. Two questions decide what to
do about it:

- *Who made the contact?* The robot made it when its own motion carried a pressed bumper
  towards that bumper's side (:func:`made_by_robot`): it drove or backed into something.
  Someone walking into a robot that stands, turns on the spot or moves away from the contact
  made it on the robot. Only contacts the robot made say that its way is blocked (the bump
  limit, rule c); a contact made on the robot says nothing about the way.
- *What does it touch?* A person is seen by the laser where a moment before there was nothing:
  mover cells (:mod:`core.movers`) beside the robot. A box, a chair or a wall stays where the
  grid has it and brings no mover cells, or a stray one where a beam grazed it
  (:func:`someone_near`). The robot waits for a person; what is fixed is marked in the grid where
  the bumper felt it (:func:`contact_marks`) and the robot backs off and plans around it.

A contact is one from the cycle its bumpers are first pressed (:meth:`ContactReader.read`):
a bumper still pressed while the robot stands against something is the same contact.

Everything in metres, radians, seconds, robot frame bearings (0 ahead, counter-clockwise).

Examples
--------
>>> front_left = (True,) + (False,) * 9            # bumper 0, +72 deg
>>> made_by_robot(front_left, 0.06, 0.06)          # creeping forward into a box corner
True
>>> rear = (False,) * 7 + (True,) + (False,) * 2   # bumper 7, behind
>>> made_by_robot(rear, 0.0, 0.0), made_by_robot(rear, 0.2, 0.2), made_by_robot(rear, -0.15, 0.0)
(False, False, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.frames import BUMPER_COUNT
from core.geometry import Pose

BUMPER_BEARING = np.radians(np.array([72.0, 36.0, 0.0, -36.0, -72.0,
                                      -108.0, -144.0, 180.0, 144.0, 108.0]))
"""Bearing (rad, robot frame) of the middle of each bumper: 0..4 the front from left to right,
5..9 the rear from right to left (the simulator's layout)."""
BUMPER_HALF_WIDTH = math.radians(18.0)
"""Half the angle (rad) one bumper spans: ten bumpers round the robot."""
TOWARD_SPEED = 0.005
"""Speed (m/s) of a pressed bumper towards its side above which the robot made the contact:
the robot's creep (0.05 m/s) towards a bumper at 72 deg is 0.015 m/s, odometry noise of a robot
that stands is well under 0.005 m/s."""


def toward_speed(bumpers: tuple[bool, ...], v: float) -> float:
    """The largest speed (m/s) at which forward speed ``v`` (m/s; negative: backing) carries a
    pressed bumper towards its own side; ``-inf`` with no bumper pressed.

    >>> toward_speed((False, False, True) + (False,) * 7, 0.3)     # straight ahead
    0.3
    >>> round(toward_speed((False,) * 4 + (True,) + (False,) * 5, 0.1), 4)   # at -72 deg
    0.0309
    """
    pressed = np.flatnonzero(np.asarray(bumpers, dtype=bool)[:BUMPER_COUNT])
    if pressed.size == 0:
        return -math.inf
    return float(np.max(v * np.cos(BUMPER_BEARING[pressed])))


def made_by_robot(bumpers: tuple[bool, ...], commanded_v: float, measured_v: float,
                  min_speed: float = TOWARD_SPEED) -> bool:
    """Whether the robot made the contact on ``bumpers``: the command in force or the measured
    forward speed (m/s) carried a pressed bumper towards its side faster than ``min_speed``
    (m/s). A robot that stands, turns on the spot (its contact circle does not grow) or moves
    away from the contact had it made on it."""
    return max(toward_speed(bumpers, commanded_v), toward_speed(bumpers, measured_v)) > min_speed


def contact_points(pose: Pose, bumpers: tuple[bool, ...], radius: float,
                   step: float = math.radians(9.0)) -> np.ndarray:
    """World points ``(K, 2)`` (m) on the arc of each pressed bumper, ``radius`` (m) from the
    robot centre at ``pose``: where the bumper can have felt what it touches (every ``step``
    rad across the bumper's width).

    >>> p = contact_points(Pose(1.0, 2.0, 0.0), (False, False, True) + (False,) * 7, 0.25)
    >>> p.shape, bool(np.allclose(p[2], (1.25, 2.0)))
    ((5, 2), True)
    """
    pressed = np.flatnonzero(np.asarray(bumpers, dtype=bool)[:BUMPER_COUNT])
    if pressed.size == 0:
        return np.zeros((0, 2))
    offsets = np.arange(-BUMPER_HALF_WIDTH, BUMPER_HALF_WIDTH + 1e-9, step)
    ang = (pose.theta + BUMPER_BEARING[pressed][:, None] + offsets[None, :]).ravel()
    return np.column_stack((pose.x + radius * np.cos(ang), pose.y + radius * np.sin(ang)))


def contact_marks(pose: Pose, bumpers: tuple[bool, ...], robot_radius: float,
                  resolution: float) -> np.ndarray:
    """Where to mark what a contact the robot made touched: the pressed bumpers' arcs a quarter
    of a cell inside the robot's circle (``robot_radius``, m; ``resolution``: the grid's cell,
    m).

    The planner keeps the robot's centre ``robot_radius`` from the centres of occupied cells,
    and a surface anywhere in a cell can be half a cell nearer. A mark on the circle (or beyond
    it, 0.33 m out, where the grid marked contacts before) falls into the cell the laser
    already holds: the next plan takes the same line past the corner and touches it again
    (obstacles seed 7050: four contacts on the circle). Half a cell inside, the mark closes a
    0.66 m gap between a box corner and a cabinet for its 30 s
    (tests/data/contacts/box_corner_behind_door.toml, seed 45: "no progress"). A quarter of a
    cell keeps the robot off the place it touched and the gap open. The arc spans the bumpers'
    sector only: none of it lies on the far side, where the robot backs off to.

    >>> m = contact_marks(Pose(0.0, 0.0, 0.0), (False, False, True) + (False,) * 7, 0.27, 0.1)
    >>> round(float(np.hypot(*m[2])), 3)
    0.245
    """
    return contact_points(pose, bumpers, robot_radius - 0.25 * resolution)


def someone_near(movers: np.ndarray, x: float, y: float, radius: float, cells: int) -> bool:
    """Whether at least ``cells`` mover cells (``movers``: ``(K, 2)`` world points, m) lie
    within ``radius`` (m) of the robot at ``(x, y)``: someone who came is beside it. A box's
    edge brings a stray mover cell where a beam grazed it (and keeps it until a beam sees
    through it, which never happens); a person the arc of cells the laser sees of them, and
    the cells they walked through on the way.

    >>> person = np.array([[0.45, -0.1], [0.45, 0.0], [0.45, 0.1]])
    >>> someone_near(person, 0.0, 0.0, 0.87, 3), someone_near(person[:1], 0.0, 0.0, 0.87, 3)
    (True, False)
    """
    if movers.shape[0] < cells:
        return False
    d2 = (movers[:, 0] - x) ** 2 + (movers[:, 1] - y) ** 2
    return int(np.count_nonzero(d2 <= radius * radius)) >= cells


def came_near(moved_at: np.ndarray, pad: int, resolution: float, x: float, y: float,
              radius: float, since: float) -> int:
    """How many cells of the motion map's lattice (``moved_at``: when something last came into
    each cell, s; cell ``(i, j)`` centred at ``((i - pad) * resolution, (j - pad) *
    resolution)``, :class:`core.movers.MotionMap`) within ``radius`` (m) of ``(x, y)``
    something came into after ``since`` (s), seen through again since or not: who walked up to
    the robot a moment ago, also when the cells they stand in now were never seen free (a
    crowd, a fix that made the map forget what it saw free).

    >>> moved = np.full((40, 40), -np.inf); moved[12:15, 10] = 5.0      # around (1.0, 1.1)
    >>> came_near(moved, 0, 0.1, 1.0, 1.0, 0.5, 4.0), came_near(moved, 0, 0.1, 1.0, 1.0, 0.5, 6.0)
    (3, 0)
    """
    n = int(math.ceil(radius / resolution)) + 1
    ci, cj = int(round(x / resolution)) + pad, int(round(y / resolution)) + pad
    i0, i1 = max(ci - n, 0), min(ci + n + 1, moved_at.shape[0])
    j0, j1 = max(cj - n, 0), min(cj + n + 1, moved_at.shape[1])
    if i0 >= i1 or j0 >= j1:
        return 0
    block = moved_at[i0:i1, j0:j1]
    ii, jj = np.nonzero(block > since)
    dx = (ii + i0 - pad) * resolution - x
    dy = (jj + j0 - pad) * resolution - y
    return int(np.count_nonzero(dx * dx + dy * dy <= radius * radius))


@dataclass(frozen=True, slots=True)
class Contact:
    """A bumper contact, as read on the cycle it began.

    Attributes
    ----------
    begun : bool
        A bumper is pressed this cycle and none was the cycle before (False: a contact that
        lasts, also when more bumpers join it).
    by_robot : bool
        When it began, the robot's motion carried a pressed bumper towards its side
        (:func:`made_by_robot`): the robot made it; else someone made it on the robot.
    """

    begun: bool
    by_robot: bool


class ContactReader:
    """Reads the bumpers cycle by cycle: a contact from the cycle its bumpers are first pressed
    until none is, and who made it, decided when it began (a robot that then stands against a
    box made that contact still). :meth:`see` at the start of every cycle, :meth:`sent` with
    the forward speed sent at its end.

    >>> r, front = ContactReader(), (False, False, True) + (False,) * 7
    >>> r.sent(0.05)                                  # creeping forward ...
    >>> r.see(front, 0.05)                            # ... into something
    Contact(begun=True, by_robot=True)
    >>> r.sent(0.0); r.see(front, 0.0)                # standing against it: the same contact
    Contact(begun=False, by_robot=True)
    >>> r.see((False,) * 10, 0.0) is None, r.see(front, 0.0)   # walked into while standing
    (True, Contact(begun=True, by_robot=False))
    """

    def __init__(self) -> None:
        self._pressed: tuple[bool, ...] = (False,) * BUMPER_COUNT
        self._v = 0.0
        self.contact: Contact | None = None

    def see(self, bumpers: tuple[bool, ...], measured_v: float) -> Contact | None:
        """This cycle's ``bumpers`` and measured forward speed (m/s): the contact now
        (:attr:`contact`; ``None`` when no bumper is pressed)."""
        bumpers = tuple(bumpers)
        if not any(bumpers):
            self.contact = None
        else:
            if not any(self._pressed) or self.contact is None:
                self.contact = Contact(True, made_by_robot(bumpers, self._v, measured_v))
            else:
                self.contact = Contact(False, self.contact.by_robot)
        self._pressed = bumpers
        return self.contact

    def sent(self, commanded_v: float) -> None:
        """The forward speed (m/s) sent at the end of this cycle: in force during the next."""
        self._v = commanded_v
