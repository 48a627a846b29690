"""What the navigator says: its states, the outcome of a GoTo/Resume, and its events."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from core.frames import VelocityCommand
from core.geometry import Pose


class NavState(StrEnum):
    """The states of the thesis' Fig. 10, one for every phase the robot rests in.

    Two are *instant*: ``PLANNING`` and ``ALTERNATIVE`` are decisions taken within one cycle
    (the robot never rests there); they are reported by the ``state`` events of the cycle
    they are passed in, every other state also by ``NavOutput.state``. ``READY`` and ``DONE``
    are *idle*: a GoTo may start, the waypoint file may be replaced.

    >>> sorted(s.value for s in NavState if s.instant)
    ['alternative', 'planning']
    >>> NavState.DONE.idle, NavState.WAIT_RESUME.idle
    (True, False)
    """

    READY = "ready"                      # wait for a new target
    PLANNING = "planning"                # sequence of intermediate points planning (instant)
    LOCALIZING = "localizing"            # robot localization: stand until a scan gives the fix
    FOLLOWING = "following"              # obstacle-free path calculating: drive the sequence
    BACKING_OFF = "backing_off"          # back away from a bumper contact, then follow again
    WAITING = "waiting"                  # someone passing is in the way: stand until gone
    FACING_DOOR = "facing_door"          # turn on the spot towards the door ahead
    CHECKING_DOOR = "checking_door"      # stand until a scan says whether the door is open
    CORRECTING = "correcting"            # position correction: drive to the exact station point
    TURNING = "turning"                  # turn to the station's final heading
    VERIFYING = "verifying"              # localize at the station again: correct once more?
    ALTERNATIVE = "alternative"          # alternative intermediate point finding (instant)
    WAIT_RESUME = "wait_resume"          # wait for resume signal
    DONE = "done"                        # the station is reached: wait for a new target

    @property
    def instant(self) -> bool:
        """Passed within one cycle, never the state a cycle ends in."""
        return self in (NavState.PLANNING, NavState.ALTERNATIVE)

    @property
    def idle(self) -> bool:
        """No navigation is running: GoTo and a new waypoint file are taken."""
        return self in (NavState.READY, NavState.DONE)


class Result(StrEnum):
    OK = "OK"
    ERROR = "ERROR"


class Reason(StrEnum):
    REACHED = "reached"
    DOOR_CLOSED = "door closed"
    WAY_BLOCKED = "way blocked"
    TARGET_BLOCKED = "target blocked"
    NOT_AT_STATION = "not at the station"
    LOST = "lost"
    SENSOR_MISSING = "sensor missing"
    INVALID_TARGET = "invalid target"
    ABORTED = "aborted"
    STOPPED = "stopped by operator"


VISITOR_MESSAGES: dict[Reason, str] = {
    Reason.REACHED: "Here we are.",
    Reason.DOOR_CLOSED: "Door closed, please open it",
    Reason.WAY_BLOCKED: "Way blocked, I can't go on",
    Reason.TARGET_BLOCKED: "Someone is standing where I must go, please make room",
    Reason.NOT_AT_STATION: "I could not find my exact place, please call the operator",
    Reason.LOST: "I am lost, please call the operator",
    Reason.SENSOR_MISSING: "One of my sensors is not working, please call the operator",
    Reason.INVALID_TARGET: "I don't know that station",
    Reason.ABORTED: "Tour stopped",
    Reason.STOPPED: "The operator has stopped me, please wait",
}


@dataclass(frozen=True, slots=True)
class Outcome:
    """The answer to GoTo(station) or Resume(action): OK or ERROR, why, what to tell visitors."""

    result: Result
    reason: Reason
    station: int
    message: str

    @classmethod
    def of(cls, reason: Reason, station: int) -> Outcome:
        result = Result.OK if reason is Reason.REACHED else Result.ERROR
        return cls(result, reason, station, VISITOR_MESSAGES[reason])

    @property
    def ok(self) -> bool:
        return self.result is Result.OK


@dataclass(frozen=True, slots=True)
class Event:
    """Something the navigator reports in a cycle: ``kind`` a stable word, ``text`` for people."""

    cycle: int
    kind: str
    text: str
    data: dict = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class LocalizationFix:
    """A position correction: the estimate before and after, and the feature that gave it."""

    cycle: int
    point: int
    method: str    # "corner" | "corridor" | "wall" | "door" | "corridor+door" | "wall+door"
    before: Pose
    after: Pose

    @property
    def correction_m(self) -> float:
        return self.before.distance_to(self.after)


@dataclass(frozen=True, slots=True)
class NavOutput:
    """What the navigator answers to one sensor frame."""

    command: VelocityCommand
    state: NavState
    estimate: Pose
    target: int | None = None
    waypoint: int | None = None
    sequence: tuple[int, ...] = ()
    events: tuple[Event, ...] = ()
    fix: LocalizationFix | None = None
    outcome: Outcome | None = None
