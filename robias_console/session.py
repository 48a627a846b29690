"""The session loop: simulator and navigator joined, one 100 ms cycle at a time.

One cycle: the commands (:mod:`robias_console.record`) queued since the last cycle are
applied (and recorded with this cycle's number) -> the simulator advances by the last
velocity command and produces a :class:`core.frames.SensorFrame` -> the navigator answers
with a :class:`core.events.NavOutput` -> every listener (a recorder, the console) gets the
:class:`~robias_console.record.CycleRecord`.

A session built from a recording's :class:`~robias_console.record.SessionMeta`
(:meth:`Session.from_meta`) runs the same loop again: with ``simulate=True`` today's simulator
makes the frames, with ``simulate=False`` there is no simulator and each :meth:`Session.step`
is handed the recorded frame (the replay check of the navigator alone).

Examples
--------
>>> session = Session()
>>> session.goto(2)
>>> rec = session.step()
>>> rec.cycle, [c.kind for c in rec.commands], rec.output.target
(0, ['goto'], 2)
>>> again = Session.from_meta(session.meta, simulate=False)
>>> again.submit(GoTo(2))
>>> again.step(rec.frame).output == rec.output
True
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path

from core.events import Event, NavOutput, NavState, Outcome, Reason, Result
from core.frames import CYCLE_S, STOP, SensorFrame
from core.interpoints import Waypoints, parse_interpoints
from core.navigator import NavConfig, Navigator
from core.truth import Truth
from core.world import World, parse_world
from robias_console import __version__, mapfiles
from robias_console.arcos.errors import RobotLost
from robias_console.mapfiles import MapFiles
from robias_console.paths import default_map_dir
from robias_console.record import (
    OPERATOR,
    AddObstacle,
    Command,
    CycleRecord,
    GoTo,
    LoadWaypoints,
    RemoveObstacle,
    Resume,
    SessionMeta,
    SetDoor,
    Stop,
)
from robias_console.textfile import FileProblem, read_text
from sim.scenario import Scenario, ScenarioError, parse_scenario
from sim.simulator import Simulator, start_pose

__all__ = ["CycleRecord", "Session", "SessionError", "SessionMeta", "load_map"]


class SessionError(Exception):
    """A map or scenario that cannot be loaded; the message says which file and why."""


def load_map(map_dir: Path) -> MapFiles:
    """Read and parse a map folder; raise :class:`SessionError` when it cannot be used."""
    try:
        files = mapfiles.load_map(map_dir)
    except FileProblem as exc:
        raise SessionError(f"cannot read the map: {exc}") from None
    for path, diags in ((files.world_path, files.world.diagnostics),
                        (files.interpoints_path, files.waypoints.diagnostics)):
        errors = [d for d in diags if d.is_error]
        if errors:
            raise SessionError(errors[0].format(str(path)) + f"\n({len(errors)} error(s) in "
                               f"all; run `robias validate {path}`)")
    return files


class Session:
    """A navigator driving the simulated robot.

    Parameters
    ----------
    map_dir : Path, optional
        A folder with ``*.wld`` and ``interpoints.txt``; the embedded IAS floor by default.
    scenario_path : Path, optional
        A scenario TOML file; nothing but the map by default.
    seed : int, optional
        Overrides the scenario's seed.
    config : NavConfig, optional
    robot : optional
        Drive this robot instead of our simulator: an object with the simulator's
        ``step(command) -> SensorFrame`` and ``truth()`` (``None`` when there is no truth),
        and ``begin(start_pose)``, called here with the scenario's start (point 1), e.g.
        :class:`robias_console.arcos.ArcosRobot`. When its ``step`` raises
        :class:`~robias_console.arcos.errors.RobotLost` the navigation ends in ERROR
        ("robot lost", reason ``lost``); world edits (doors, obstacles) are refused.

    Raises
    ------
    SessionError
        A map or scenario that cannot be read or has errors.
    """

    sim: Simulator | None
    """The simulated robot and floor (or the driven robot); ``None`` in a session fed with
    recorded frames."""
    scenario: Scenario | None

    def __init__(self, map_dir: Path | None = None, scenario_path: Path | None = None,
                 seed: int | None = None, config: NavConfig | None = None, robot=None):
        map_dir = Path(map_dir) if map_dir is not None else default_map_dir()
        files = load_map(map_dir)
        scenario_text = ""
        if scenario_path is not None:
            try:
                scenario_text = read_text(Path(scenario_path))
            except FileProblem as exc:
                raise SessionError(f"cannot read the scenario: {exc}") from None
        self._setup(files.world, files.waypoints, files.world_text, files.interpoints_text,
                    scenario_text, None if scenario_path is None else str(scenario_path), seed,
                    config or NavConfig(), map_dir, simulate=True, robot=robot)

    @classmethod
    def from_meta(cls, meta: SessionMeta, *, simulate: bool = True) -> Session:
        """The session ``meta`` describes, ready to run again from cycle 0.

        Built from the texts in ``meta`` (world, waypoints, scenario), its seed and navigator
        configuration; nothing is read from disk. With ``simulate=False`` the session has no
        simulator (and its scenario is not parsed): every :meth:`step` must be handed the
        frame, and commands that change the world are recorded but not applied.

        Raises
        ------
        SessionError
            A text that no longer parses (its first error, with line and column).
        """
        world = parse_world(meta.world_text)
        waypoints = parse_interpoints(meta.interpoints_text, world)
        for name, diags in (("world.wld", world.diagnostics),
                            ("interpoints.txt", waypoints.diagnostics)):
            errors = [d for d in diags if d.is_error]
            if errors:
                raise SessionError(f"the recorded {name} no longer parses: "
                                   + errors[0].format(name))
        session = cls.__new__(cls)
        session._setup(world, waypoints, meta.world_text, meta.interpoints_text,
                       meta.scenario_text,
                       "scenario.toml" if meta.scenario_text.strip() else None, meta.seed,
                       NavConfig.from_dict(meta.nav_config), Path(meta.map_dir or "."),
                       simulate=simulate, scenario_name=meta.scenario_name)
        return session

    def _setup(self, world: World, waypoints: Waypoints, world_text: str, interpoints_text: str,
               scenario_text: str, scenario_source: str | None, seed: int | None,
               config: NavConfig, map_dir: Path, *, simulate: bool,
               scenario_name: str = "", robot=None) -> None:
        """``scenario_source`` names the scenario text (None: no scenario, the map alone)."""
        self.map_dir = map_dir
        self.world, self.waypoints = world, waypoints
        if scenario_source is None:
            self.scenario = Scenario.default()
        elif simulate:
            try:  # parse the text read: the recorded text is the parsed one
                self.scenario = parse_scenario(scenario_text, self.waypoints,
                                               source=scenario_source, world=self.world)
            except ScenarioError as exc:  # it names file, key and what was expected
                raise SessionError(str(exc)) from None
        else:  # only the simulator needs it
            self.scenario = None
        if seed is not None:
            self.seed = int(seed)
        else:
            self.seed = int(self.scenario.seed) if self.scenario is not None else 0
        self.config = config
        self.sim = None
        self.lost: RobotLost | None = None
        if robot is not None:
            try:
                robot.begin(start_pose(self.scenario, self.waypoints, self.world))
            except ScenarioError as exc:
                raise SessionError(str(exc)) from None
            self.sim = robot
            scenario_name = f"robot {getattr(robot, 'address', robot)}"
        elif simulate:
            try:
                self.sim = Simulator(self.world, self.waypoints, self.scenario, self.seed)
            except ScenarioError as exc:
                raise SessionError(str(exc)) from None
        self.navigator = Navigator(self.world, self.waypoints, self.config)
        name = self.scenario.name if self.scenario is not None and robot is None \
            else scenario_name
        self.meta = SessionMeta(
            world_text=world_text, interpoints_text=interpoints_text,
            scenario_text=scenario_text, scenario_name=name, seed=self.seed,
            nav_config=self.config.to_dict(), version=__version__, map_dir=str(map_dir))
        self.cycle = 0
        self.last: CycleRecord | None = None
        self.outcomes: list[Outcome] = []
        self._queue: list[Command] = []
        self._applied: list[Command] = []  # applied between cycles, recorded with the next
        self._listeners: list[Callable[[CycleRecord], None]] = []
        self._command = STOP
        #: What each cycle runs inside (a context manager factory): a signal guard's
        #: ``critical`` makes a signal wait for the cycle's end (see ``headless_run``).
        self.cycle_section: Callable[[], AbstractContextManager[None]] = nullcontext

    # -- commands (queued, applied at the next cycle boundary) ---------------------------
    def submit(self, command: Command) -> None:
        """Queue ``command``: it is applied, and recorded, at the start of the next cycle."""
        self._queue.append(command)

    def goto(self, station: int, *, source: str = OPERATOR) -> None:
        """Queue GoTo(station)."""
        self.submit(GoTo(int(station), source=source))

    def resume(self, proceed: bool, *, source: str = OPERATOR) -> None:
        """Queue Resume(continue) (``proceed=True``) or Resume(abort)."""
        self.submit(Resume(bool(proceed), source=source))

    def stop(self, *, source: str = OPERATOR) -> None:
        """Queue Stop: the running navigation ends (ERROR, stopped by operator)."""
        self.submit(Stop(source=source))

    @property
    def world_sim(self) -> Simulator | None:
        """The simulated world that doors and obstacles change (``None`` for a robot's)."""
        return self.sim if isinstance(self.sim, Simulator) else None

    def set_door(self, at: tuple[float, float], open: bool, *, source: str = OPERATOR) -> None:
        """Queue opening or closing the door whose DOOR centre is ``at`` (m)."""
        if self.sim is not None and self.world_sim is None:
            raise ValueError("doors: the robot's world is real, not simulated")
        self.submit(SetDoor(float(at[0]), float(at[1]), bool(open), source=source))

    def add_obstacle(self, *, box: tuple[float, float, float, float] | None = None,
                     circle: tuple[float, float, float] | None = None,
                     visible_to: tuple[str, ...] = ("laser", "sonar"), name: str = "",
                     source: str = OPERATOR) -> int:
        """Drop an obstacle (m) into the simulated world now; returns its id.

        Applied between two cycles and recorded as an ``obstacle`` command of the next one,
        which is where a re-simulation applies it too.
        """
        if self.world_sim is None:
            raise ValueError("there is no simulated world to drop an obstacle into")
        command = AddObstacle(box=None if box is None else tuple(float(v) for v in box),
                              circle=None if circle is None else tuple(float(v) for v in circle),
                              visible_to=tuple(visible_to), name=name, source=source)
        oid = self.sim.add_obstacle(box=command.box, circle=command.circle,
                                    visible_to=command.visible_to, name=command.name)
        self._applied.append(command)
        return oid

    def remove_obstacle(self, oid: int, *, source: str = OPERATOR) -> None:
        """Take an obstacle (by its simulator id) out of the world now (recorded likewise)."""
        if self.world_sim is None or oid not in self.world_sim.obstacles:
            raise ValueError(f"there is no obstacle {oid}")
        self.sim.remove_obstacle(int(oid))
        self._applied.append(RemoveObstacle(int(oid), source=source))

    def reload_waypoints(self, waypoints: Waypoints, text: str, *,
                         source: str = OPERATOR) -> None:
        """Load edited waypoints (parsed from ``text``) into the idle navigator, now.

        The change is recorded as a ``waypoints`` command of the next cycle, so a replay check
        loads them at the same point. The simulator keeps the doors it started with.

        Raises
        ------
        ValueError
            The file has errors, or the navigator is not idle.
        """
        self.navigator.set_waypoints(waypoints)
        self.waypoints = waypoints
        self._applied.append(LoadWaypoints(text, source=source))

    def add_listener(self, fn: Callable[[CycleRecord], None]) -> None:
        self._listeners.append(fn)

    def remove_listener(self, fn: Callable[[CycleRecord], None]) -> None:
        if fn in self._listeners:
            self._listeners.remove(fn)

    @property
    def time(self) -> float:
        """Simulated time in seconds at the end of the last cycle."""
        return self.cycle * CYCLE_S

    def truth(self) -> Truth | None:
        """The simulator's truth now (``None`` without a simulator)."""
        return self.sim.truth() if self.sim is not None else None

    # -- one cycle -----------------------------------------------------------------------
    def step(self, frame: SensorFrame | None = None) -> CycleRecord:
        """Run one cycle and hand its record to every listener, inside ``cycle_section``.

        ``frame`` is what the robot reported, for a session without a simulator (a replay
        check); a simulated session makes its own and must not be handed one. A driven
        robot whose link dropped raises :class:`RobotLost` (its outcome is in ``outcomes``).
        """
        with self.cycle_section():
            return self._step(frame)

    def _step(self, frame: SensorFrame | None) -> CycleRecord:
        if self.lost is not None:
            raise self.lost
        if (frame is None) == (self.sim is None):
            raise ValueError("a simulated session makes its own frames; one without a "
                             "simulator must be handed each frame" if frame is not None
                             else "this session has no simulator: hand step() the frame")
        commands: tuple[Command, ...] = ()
        if self._queue or self._applied:   # most cycles have no command
            queued = tuple(self._queue)
            commands = tuple(self._applied) + queued
            self._applied.clear()
            self._queue.clear()
            for c in queued:
                c.apply(self.navigator, self.world_sim)
                if isinstance(c, LoadWaypoints):
                    self.waypoints = self.navigator.waypoints
        if self.sim is not None:
            try:
                frame = self.sim.step(self._command)
            except RobotLost as exc:
                self.lost = exc
                self.outcomes.append(self.lost_outcome())
                raise
        output = self.navigator.step(frame)
        self._command = output.command
        record = CycleRecord(self.cycle, frame, commands, output,
                             self.sim.truth() if self.sim is not None else None)
        if output.outcome is not None:
            self.outcomes.append(output.outcome)
        self.cycle += 1
        self.last = record
        for fn in list(self._listeners):
            fn(record)
        return record

    def run_until_outcome(self, max_time_s: float = 900.0,
                          on_cycle: Callable[[CycleRecord], None] | None = None
                          ) -> Outcome | None:
        """Step until the navigator reports an outcome, or ``max_time_s`` simulated seconds pass."""
        end = self.cycle + int(round(max_time_s / CYCLE_S))
        while self.cycle < end:
            try:
                rec = self.step()
            except RobotLost:
                return self.lost_outcome()
            if on_cycle is not None:
                on_cycle(rec)
            if rec.output.outcome is not None:
                return rec.output.outcome
        return None

    def advance(self) -> NavOutput:
        """One cycle, for :mod:`core.tourguide`: the navigator's answer (an ERROR "robot
        lost" when the robot's link dropped: the motors are stopped, nothing more runs)."""
        try:
            return self.step().output
        except RobotLost:
            o = self.lost_outcome()
            return NavOutput(command=STOP, state=NavState.WAIT_RESUME,
                             estimate=self.navigator.estimate, target=o.station,
                             events=(Event(self.cycle, "error", f"ERROR: {o.message}",
                                           {"reason": o.reason.value}),), outcome=o)

    def lost_outcome(self) -> Outcome:
        """The ERROR a dropped robot link ends the navigation with."""
        target = self.navigator.target if self.navigator.target is not None else 0
        return Outcome(Result.ERROR, Reason.LOST, target, str(self.lost or "robot lost"))

    def run_for(self, seconds: float) -> None:
        for _ in range(int(round(seconds / CYCLE_S))):
            try:
                self.step()
            except RobotLost:
                return

    def close(self) -> None:
        """Let the robot go (a driven robot stops its motors and closes its link)."""
        close = getattr(self.sim, "close", None)
        if close is not None:
            close()
