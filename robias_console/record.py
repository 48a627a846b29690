"""The record of a session: what one cycle consumed and produced, and what the run was made of.

One type for every side of it: the :class:`~robias_console.session.Session` produces a
:class:`CycleRecord` per 100 ms cycle, the recorder writes it, the reader yields the same
type, the console draws it. Beside it live the session's :class:`SessionMeta` (enough to run
the session again) and the typed commands an operator (or the tour guide) sends, with how
each one is applied.

Commands
--------
One small frozen dataclass per kind; ``kind`` is the name the recording stores, ``args`` the
recorded arguments (SI units; ``from_args`` reads them back) and ``source`` who sent it:
``"operator"`` (the console, a script) by default, ``"guide"`` for the tour-guide program.
They are applied at a cycle boundary by :meth:`~Command.apply`: GoTo, Resume and Stop go to
the navigator, waypoint files are loaded into it, doors and obstacles change the simulated world
(and are skipped when there is none: a replay check of the navigator alone, or a real robot).

=========================  ===================  ==========================================
class                      ``kind``             ``args``
=========================  ===================  ==========================================
:class:`GoTo`              ``goto``             ``{station}``
:class:`Resume`            ``resume``           ``{proceed}``
:class:`Stop`              ``stop``             ``{}``
:class:`SetDoor`           ``door``             ``{x, y, open}`` (m)
:class:`AddObstacle`       ``obstacle``         ``{visible_to, name, box | circle}`` (m)
:class:`RemoveObstacle`    ``remove_obstacle``  ``{id}``
:class:`LoadWaypoints`     ``waypoints``        ``{text}`` (an ``interpoints.txt``)
=========================  ===================  ==========================================

Examples
--------
>>> cmd = GoTo(2)
>>> cmd.kind, cmd.args, cmd.source
('goto', {'station': 2}, 'operator')
>>> command_from_message("resume", {"proceed": True}, "guide")
Resume(source='guide', proceed=True)
>>> AddObstacle(box=(1.0, 2.0, 1.5, 2.5), name="crate").args
{'visible_to': ['laser', 'sonar'], 'name': 'crate', 'box': [1.0, 2.0, 1.5, 2.5]}
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

from core.events import NavOutput
from core.frames import SensorFrame
from core.interpoints import Waypoints, parse_interpoints
from core.truth import Truth
from core.world import World

OPERATOR = "operator"
"""``source`` of a command sent from the console or a script."""
GUIDE = "guide"
"""``source`` of a command sent by the tour-guide program."""

SENSORS = ("laser", "sonar")


class Navigation(Protocol):
    """What a command needs of the navigator (:class:`core.navigator.Navigator` has it)."""

    world: World

    def goto(self, station: int) -> None: ...

    def resume(self, proceed: bool) -> None: ...

    def stop(self) -> None: ...

    def set_waypoints(self, waypoints: Waypoints) -> None: ...


class SimulatedWorld(Protocol):
    """What a command needs of the simulated world (:class:`sim.simulator.Simulator` has it)."""

    def set_door(self, at: tuple[float, float], open: bool) -> None: ...

    def add_obstacle(self, *, box: tuple[float, float, float, float] | None = None,
                     circle: tuple[float, float, float] | None = None,
                     visible_to: tuple[str, ...] = SENSORS, name: str = "") -> int: ...

    def remove_obstacle(self, oid: int) -> None: ...


def _int(v: object, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"{what}: expected an integer, got {v!r}")
    return v


def _bool(v: object, what: str) -> bool:
    if not isinstance(v, bool):
        raise ValueError(f"{what}: expected true or false, got {v!r}")
    return v


def _float(v: object, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"{what}: expected a number, got {v!r}")
    return float(v)


def _floats(v: object, what: str) -> tuple[float, ...]:
    if not isinstance(v, list | tuple) or not all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in v):
        raise ValueError(f"{what}: expected a list of numbers, got {v!r}")
    return tuple(float(x) for x in v)


def _text(v: object, what: str) -> str:
    if not isinstance(v, str):
        raise ValueError(f"{what}: expected a string, got {v!r}")
    return v


@dataclass(frozen=True, slots=True)
class Command(ABC):
    """Base of the typed commands: ``source`` says who sent it (``"operator"``, ``"guide"``)."""

    kind: ClassVar[str] = ""
    source: str = field(default=OPERATOR, kw_only=True)

    @property
    @abstractmethod
    def args(self) -> dict:
        """The arguments as recorded (plain JSON data, SI units)."""

    @classmethod
    @abstractmethod
    def from_args(cls, args: dict, source: str) -> Command:
        """The command of recorded ``args``; ``ValueError`` naming the argument otherwise
        (``KeyError`` for a missing one)."""

    @abstractmethod
    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        """Hand the command to whom it is for; ``world=None`` skips changes of the world."""


@dataclass(frozen=True, slots=True)
class GoTo(Command):
    """GoTo(station): drive to a station (2..31) of the waypoint file."""

    kind: ClassVar[str] = "goto"
    station: int

    @property
    def args(self) -> dict:
        return {"station": int(self.station)}

    @classmethod
    def from_args(cls, args: dict, source: str) -> GoTo:
        return cls(_int(args["station"], "goto station"), source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        navigator.goto(int(self.station))


@dataclass(frozen=True, slots=True)
class Resume(Command):
    """Resume(action): after an error, continue (``proceed=True``) or abort."""

    kind: ClassVar[str] = "resume"
    proceed: bool

    @property
    def args(self) -> dict:
        return {"proceed": bool(self.proceed)}

    @classmethod
    def from_args(cls, args: dict, source: str) -> Resume:
        return cls(_bool(args["proceed"], "resume proceed"), source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        navigator.resume(bool(self.proceed))


@dataclass(frozen=True, slots=True)
class Stop(Command):
    """Stop: end the running navigation now (ERROR, stopped by operator), robot halted."""

    kind: ClassVar[str] = "stop"

    @property
    def args(self) -> dict:
        return {}

    @classmethod
    def from_args(cls, args: dict, source: str) -> Stop:
        return cls(source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        navigator.stop()


@dataclass(frozen=True, slots=True)
class SetDoor(Command):
    """Open or close the door whose DOOR centre is ``(x, y)`` (m)."""

    kind: ClassVar[str] = "door"
    x: float
    y: float
    open: bool

    @property
    def args(self) -> dict:
        return {"x": float(self.x), "y": float(self.y), "open": bool(self.open)}

    @classmethod
    def from_args(cls, args: dict, source: str) -> SetDoor:
        return cls(_float(args["x"], "door x"), _float(args["y"], "door y"),
                   _bool(args["open"], "door open"), source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        if world is not None:
            world.set_door((float(self.x), float(self.y)), bool(self.open))


@dataclass(frozen=True, slots=True)
class AddObstacle(Command):
    """Drop an obstacle: exactly one of ``box`` ``(x1, y1, x2, y2)`` or ``circle``
    ``(x, y, r)`` (m), seen by the sensors in ``visible_to``.

    Raises
    ------
    ValueError
        Neither or both of ``box`` and ``circle``, or an unknown sensor.
    """

    kind: ClassVar[str] = "obstacle"
    box: tuple[float, float, float, float] | None = None
    circle: tuple[float, float, float] | None = None
    visible_to: tuple[str, ...] = SENSORS
    name: str = ""

    def __post_init__(self) -> None:
        if (self.box is None) == (self.circle is None):
            raise ValueError("obstacle: give exactly one of box=(x1, y1, x2, y2) or "
                             "circle=(x, y, r), in metres")
        if self.box is not None and len(self.box) != 4:
            raise ValueError(f"obstacle: a box has 4 numbers (x1, y1, x2, y2), got {self.box}")
        if self.circle is not None and len(self.circle) != 3:
            raise ValueError(f"obstacle: a circle has 3 numbers (x, y, r), got {self.circle}")
        if any(v not in SENSORS for v in self.visible_to):
            raise ValueError(f"obstacle: visible_to takes {SENSORS}, got {self.visible_to}")

    @property
    def args(self) -> dict:
        args: dict = {"visible_to": list(self.visible_to), "name": self.name}
        if self.box is not None:
            args["box"] = [float(v) for v in self.box]
        if self.circle is not None:
            args["circle"] = [float(v) for v in self.circle]
        return args

    @classmethod
    def from_args(cls, args: dict, source: str) -> AddObstacle:
        box = _floats(args["box"], "obstacle box") if "box" in args else None
        circle = _floats(args["circle"], "obstacle circle") if "circle" in args else None
        visible = args.get("visible_to", list(SENSORS))
        if not isinstance(visible, list | tuple) or not all(isinstance(v, str) for v in visible):
            raise ValueError(f"obstacle visible_to: expected a list of sensor names, got "
                             f"{visible!r}")
        return cls(box=box, circle=circle, visible_to=tuple(visible),  # type: ignore[arg-type]
                   name=_text(args.get("name", ""), "obstacle name"), source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        if world is not None:
            world.add_obstacle(box=self.box, circle=self.circle,
                               visible_to=tuple(self.visible_to), name=str(self.name))


@dataclass(frozen=True, slots=True)
class RemoveObstacle(Command):
    """Take the obstacle with the simulator's id ``id`` out of the world."""

    kind: ClassVar[str] = "remove_obstacle"
    id: int

    @property
    def args(self) -> dict:
        return {"id": int(self.id)}

    @classmethod
    def from_args(cls, args: dict, source: str) -> RemoveObstacle:
        return cls(_int(args["id"], "remove_obstacle id"), source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        if world is not None:
            world.remove_obstacle(int(self.id))


@dataclass(frozen=True, slots=True)
class LoadWaypoints(Command):
    """Load an edited ``interpoints.txt`` (its text) into the idle navigator."""

    kind: ClassVar[str] = "waypoints"
    text: str

    @property
    def args(self) -> dict:
        return {"text": self.text}

    @classmethod
    def from_args(cls, args: dict, source: str) -> LoadWaypoints:
        return cls(_text(args["text"], "waypoints text"), source=source)

    def apply(self, navigator: Navigation, world: SimulatedWorld | None) -> None:
        navigator.set_waypoints(parse_interpoints(self.text, navigator.world))


COMMAND_KINDS: dict[str, type[Command]] = {c.kind: c for c in (
    GoTo, Resume, Stop, SetDoor, AddObstacle, RemoveObstacle, LoadWaypoints)}
"""Recorded ``kind`` -> its command class (a new kind: one class here, listed here)."""


def command_from_message(kind: str, args: dict, source: str = OPERATOR) -> Command:
    """The typed command of a recorded ``kind`` and ``args`` (recordings written before
    commands had a source read as ``"operator"``).

    Raises
    ------
    ValueError
        An unknown kind, or arguments of the wrong shape (the message says which).
    """
    if not isinstance(args, dict):
        raise ValueError(f"command {kind!r}: args must be an object, got {args!r}")
    if not isinstance(source, str) or not source:
        raise ValueError(f"command {kind!r}: source must be a name such as 'operator', got "
                         f"{source!r}")
    cls = COMMAND_KINDS.get(kind)
    if cls is None:
        raise ValueError(f"unknown command kind {kind!r}; expected one of "
                         f"{', '.join(COMMAND_KINDS)}")
    try:
        return cls.from_args(args, source)
    except KeyError as exc:
        raise ValueError(f"command {kind!r}: missing argument {exc.args[0]!r}") from None


@dataclass(frozen=True, slots=True)
class CycleRecord:
    """Everything one 100 ms cycle consumed and produced.

    Attributes
    ----------
    cycle : int
        Cycle number, 0-based.
    frame : SensorFrame
        What the robot reported.
    commands : tuple[Command, ...]
        The commands applied at the start of this cycle, in the order applied.
    output : NavOutput
        What the navigator answered.
    truth : Truth | None
        What the simulator knows and the navigator does not; ``None`` for a real robot.
    """

    cycle: int
    frame: SensorFrame
    commands: tuple[Command, ...]
    output: NavOutput
    truth: Truth | None


@dataclass(frozen=True, slots=True)
class SessionMeta:
    """What a run was made of: enough to run it again (``Session.from_meta``).

    The texts are the files as read (world, waypoints, scenario; ``""`` for no scenario);
    ``nav_config`` is ``NavConfig.to_dict()``; ``version`` the software that ran it;
    ``map_dir`` where the map was read from (informative only).
    """

    world_text: str
    interpoints_text: str
    scenario_text: str
    scenario_name: str
    seed: int
    nav_config: dict
    version: str
    map_dir: str
