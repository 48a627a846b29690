"""The session loop: simulator and navigator joined, one 100 ms cycle at a time.

One cycle: operator commands queued since the last cycle are applied (and recorded with this
cycle's number) -> the simulator advances by the last velocity command and produces a
:class:`core.frames.SensorFrame` -> the navigator answers with a :class:`core.events.NavOutput`
-> every listener (a recorder, the console) gets the :class:`CycleRecord`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from core.events import Event, NavOutput, NavState, Outcome, Reason, Result
from core.frames import CYCLE_S, STOP, SensorFrame
from core.interpoints import Waypoints, parse_interpoints
from core.navigator import NavConfig, Navigator
from robias_console import __version__, mapfiles
from robias_console.arcos.errors import RobotLost
from robias_console.mapfiles import MapFiles
from robias_console.paths import default_map_dir
from robias_console.textfile import FileProblem, read_text
from sim.scenario import Scenario, ScenarioError, parse_scenario
from sim.simulator import Simulator, Truth, start_pose


class SessionError(Exception):
    """A map or scenario that cannot be loaded; the message says which file and why."""


@dataclass(frozen=True, slots=True)
class OperatorCommand:
    """An operator's command, applied at the start of cycle ``cycle``.

    Kinds: ``goto`` {station}, ``resume`` {proceed}, ``door`` {x, y, open} (m),
    ``obstacle`` {box: [x1, y1, x2, y2]} or {circle: [x, y, r]} (m, optional ``visible_to``,
    ``name``), ``remove_obstacle`` {id}, ``waypoints`` {text} (an ``interpoints.txt`` loaded
    into the idle navigator).
    """

    cycle: int
    kind: str
    args: dict = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class CycleRecord:
    """Everything one cycle consumed and produced."""

    cycle: int
    frame: SensorFrame
    commands: tuple[OperatorCommand, ...]
    output: NavOutput
    truth: Truth


@dataclass(frozen=True, slots=True)
class SessionMeta:
    """What a run was made of: enough to run it again."""

    world_text: str
    interpoints_text: str
    scenario_text: str
    scenario_name: str
    seed: int
    nav_config: dict
    version: str
    map_dir: str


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
    """

    def __init__(self, map_dir: Path | None = None, scenario_path: Path | None = None,
                 seed: int | None = None, config: NavConfig | None = None, robot=None):
        self.map_dir = Path(map_dir) if map_dir is not None else default_map_dir()
        files = load_map(self.map_dir)
        self.world, self.waypoints = files.world, files.waypoints
        world_text, ipt_text = files.world_text, files.interpoints_text
        if scenario_path is not None:
            try:
                scenario_text = read_text(Path(scenario_path))
            except FileProblem as exc:
                raise SessionError(f"cannot read the scenario: {exc}") from None
            try:  # parse the text read above: the recorded text is the parsed one
                self.scenario = parse_scenario(scenario_text, self.waypoints,
                                               source=str(scenario_path))
            except ScenarioError as exc:  # it names file, key and what was expected
                raise SessionError(str(exc)) from None
        else:
            scenario_text = ""
            self.scenario = Scenario.default()
        self.seed = int(seed) if seed is not None else int(self.scenario.seed)
        self.config = config or NavConfig()
        if robot is None:
            self.sim = Simulator(self.world, self.waypoints, self.scenario, self.seed)
        else:
            try:
                robot.begin(start_pose(self.scenario, self.waypoints, self.world))
            except ScenarioError as exc:
                raise SessionError(str(exc)) from None
            self.sim = robot
        self.lost: RobotLost | None = None
        self.navigator = Navigator(self.world, self.waypoints, self.config)
        self.meta = SessionMeta(
            world_text=world_text, interpoints_text=ipt_text, scenario_text=scenario_text,
            scenario_name=self.scenario.name if robot is None else
            f"robot {getattr(robot, 'address', robot)}", seed=self.seed,
            nav_config=self.config.to_dict(), version=__version__, map_dir=str(self.map_dir))
        self.cycle = 0
        self.last: CycleRecord | None = None
        self.outcomes: list[Outcome] = []
        self._queue: list[tuple[str, dict]] = []
        self._applied: list[tuple[str, dict]] = []  # applied between cycles, recorded with the next
        self._listeners: list[Callable[[CycleRecord], None]] = []
        self._command = STOP

    # -- operator commands (queued, applied at the next cycle boundary) ----------------
    def goto(self, station: int) -> None:
        self._queue.append(("goto", {"station": int(station)}))

    def resume(self, proceed: bool) -> None:
        self._queue.append(("resume", {"proceed": bool(proceed)}))

    def _simulated_world(self, what: str) -> None:
        if not isinstance(self.sim, Simulator):
            raise ValueError(f"{what}: the robot's world is real, not simulated")

    def set_door(self, at: tuple[float, float], open: bool) -> None:
        self._simulated_world("doors")
        self._queue.append(("door", {"x": float(at[0]), "y": float(at[1]), "open": bool(open)}))

    def add_obstacle(self, *, box: tuple[float, float, float, float] | None = None,
                     circle: tuple[float, float, float] | None = None,
                     visible_to: tuple[str, ...] = ("laser", "sonar"), name: str = "") -> int:
        """Drop an obstacle (m) into the simulated world now; returns its id.

        Applied between two cycles and recorded as an ``obstacle`` command of the next one,
        which is where a re-simulation applies it too.
        """
        self._simulated_world("obstacles")
        args: dict = {"visible_to": list(visible_to), "name": name}
        if box is not None:
            args["box"] = [float(v) for v in box]
        if circle is not None:
            args["circle"] = [float(v) for v in circle]
        command = OperatorCommand(self.cycle, "obstacle", args)
        apply_command(command, self.navigator, self.sim)
        self._applied.append(("obstacle", args))
        return max(self.sim.obstacles)

    def remove_obstacle(self, oid: int) -> None:
        """Take an obstacle (by its simulator id) out of the world now (recorded likewise)."""
        self._simulated_world("obstacles")
        if oid not in self.sim.obstacles:
            raise ValueError(f"there is no obstacle {oid}")
        self.sim.remove_obstacle(int(oid))
        self._applied.append(("remove_obstacle", {"id": int(oid)}))

    def reload_waypoints(self, waypoints: Waypoints, text: str) -> None:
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
        self._applied.append(("waypoints", {"text": text}))

    def add_listener(self, fn: Callable[[CycleRecord], None]) -> None:
        self._listeners.append(fn)

    def remove_listener(self, fn: Callable[[CycleRecord], None]) -> None:
        if fn in self._listeners:
            self._listeners.remove(fn)

    @property
    def time(self) -> float:
        """Simulated time in seconds at the end of the last cycle."""
        return self.cycle * CYCLE_S

    # -- one cycle -----------------------------------------------------------------------
    def step(self) -> CycleRecord:
        """One cycle; :class:`RobotLost` (after its outcome is in ``outcomes``) when the
        robot's link dropped."""
        if self.lost is not None:
            raise self.lost
        cycle = self.cycle
        applied = tuple(OperatorCommand(cycle, kind, args) for kind, args in self._applied)
        queued = tuple(OperatorCommand(cycle, kind, args) for kind, args in self._queue)
        self._applied.clear()
        self._queue.clear()
        for c in queued:
            apply_command(c, self.navigator, self.sim)
        commands = applied + queued
        try:
            frame = self.sim.step(self._command)
        except RobotLost as exc:
            self.lost = exc
            self.outcomes.append(self.lost_outcome())
            raise
        output = self.navigator.step(frame)
        self._command = output.command
        record = CycleRecord(cycle, frame, commands, output, self.sim.truth())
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


def apply_command(command: OperatorCommand, navigator: Navigator, sim: Simulator | None) -> None:
    """Hand an operator command to whom it is for (navigator or simulator).

    With ``sim=None`` (a replay check of the navigator alone) world changes are skipped.
    """
    a = command.args
    if command.kind == "goto":
        navigator.goto(int(a["station"]))
    elif command.kind == "resume":
        navigator.resume(bool(a["proceed"]))
    elif command.kind == "waypoints":
        navigator.set_waypoints(parse_interpoints(a["text"], navigator.world))
    elif sim is None or not isinstance(sim, Simulator):
        return
    elif command.kind == "door":
        sim.set_door((float(a["x"]), float(a["y"])), bool(a["open"]))
    elif command.kind == "obstacle":
        shape = {"box": tuple(a["box"])} if "box" in a else {"circle": tuple(a["circle"])}
        sim.add_obstacle(**shape, visible_to=tuple(a.get("visible_to", ("laser", "sonar"))),
                         name=str(a.get("name", "")))
    elif command.kind == "remove_obstacle":
        sim.remove_obstacle(int(a["id"]))
