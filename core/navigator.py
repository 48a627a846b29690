"""Navigation control: the state machine of the thesis' Fig. 10, joining the six components.

The navigator knows the robot only through a :class:`core.frames.SensorFrame` each 100 ms
cycle and answers with a :class:`core.events.NavOutput` (a velocity command, its state, the pose
estimate, events, localization fixes and, when a GoTo or Resume ends, its outcome).

Each state of :class:`core.events.NavState` has one handler (the table :data:`HANDLERS`) that
gives the cycle's command and makes the transitions; each transition is an event of kind
``state`` (``data``: ``from``, ``to``)::

    Ready/Done --GoTo--> Planning --> Localizing (the start) --> Following
    Following --> Localizing? --> Facing door --> Checking door --> Following   (a DOOR edge)
    Following <--> Backing off                                                  (a bump)
    Following --> Waiting --> Following | Alternative          (someone passing is in the way)
    Following --> Localizing? --> Correcting --> Turning --> Verifying? --> Correcting | Done
    Following | Checking door --> Alternative --> Following | Localizing | Wait for resume
    Wait for resume --Resume(true)--> Planning;  --Resume(false) or Stop--> Ready

Planning and Alternative are decisions within one cycle. The components: :mod:`core.estimate`,
:mod:`core.following`, :mod:`core.doorcheck`, :mod:`core.approach`, :mod:`core.alternatives`,
:mod:`core.gradient`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import networkx as nx
import numpy as np

from core.alternatives import Situation, find_alternative
from core.approach import FinalApproach
from core.contacts import ContactReader, came_near, someone_near
from core.displacement import Aim, displaced_point, in_view, past_door, vantage_point
from core.doorcheck import DoorCheck, DoorVerdict, blocked_ends, door_shut
from core.doors import DoorGap, door_gaps
from core.estimate import Estimate
from core.events import Event, NavOutput, NavState, Outcome, Reason
from core.following import Follower, Leg, backoff_clear, point_at
from core.forwardguard import ForwardGuard
from core.frames import CYCLE_S, STOP, LaserScan, SensorFrame, VelocityCommand
from core.geometry import Pose, wrap_angle
from core.gradient import GradientPlanner
from core.interpoints import Door, Orientation, Point, Waypoints
from core.localgrid import LocalGrid
from core.localization import localize_any
from core.movers import (
    MotionMap,
    crossing_ahead,
    mover_motion,
    passerby_speed,
    standing_speed,
    walker_speed,
)
from core.navconfig import NavConfig
from core.oncoming import OncomingWatch, oncoming_speed
from core.planner import PlanError, build_graph
from core.planner import plan as plan_route
from core.robot import ROBOT_RADIUS
from core.stationfix import MAP_METHOD, completing_fix, left_open, open_axis, refine_by_map
from core.world import World

__all__ = ["HANDLERS", "NavConfig", "Navigator"]

_WAITING = (NavState.READY, NavState.DONE, NavState.WAIT_RESUME)
_THROUGH = ROBOT_RADIUS + 0.1
"""The robot is through a door when its centre is this far (m) beyond the door's centre line:
its body past the wall (100 mm thick) with 5 cm to spare."""


class Navigator:
    """The RobIAS navigation software, one cycle at a time: ``goto``, ``resume`` and ``stop``
    are taken at the next :meth:`step`; the step that ends the navigation carries ``outcome``.

    Parameters
    ----------
    world : World
        The known map (walls, cupboards, tables).
    waypoints : Waypoints
        A loaded ``interpoints.txt`` without errors.
    config : NavConfig, optional
    """

    def __init__(self, world: World, waypoints: Waypoints, config: NavConfig | None = None):
        if not waypoints.ok:
            raise ValueError("the waypoint file has errors and cannot be loaded")
        self.world = world
        self.config = cfg = config or NavConfig()
        self.grid = LocalGrid(world)
        self.movers = MotionMap(world)
        self.oncoming = OncomingWatch(self.movers.walls, ROBOT_RADIUS, cfg.passerby_lane,
                                      cfg.oncoming_reach)
        self.gradient = GradientPlanner()
        self.forward = ForwardGuard(ROBOT_RADIUS, cfg.guard_margin, cfg.passerby_decel,
                                    cfg.guard_latency_s, self.gradient.config.w_max)
        self.est = Estimate(world, cfg, self.grid, self._event)
        self.follower = Follower(cfg)
        self.contacts = ContactReader()
        self.approach = FinalApproach(cfg.target_tolerance, math.radians(cfg.heading_tolerance_deg),
                                      cfg.approach_speed, cfg.turn_speed, cfg.approach_max_s)
        self._load(waypoints)
        self.state = NavState.READY
        self._since = 0.0                  # when the state was entered (s)
        self._then = NavState.FOLLOWING    # what LOCALIZING leads to
        self._door: DoorCheck | None = None
        self._doorway: tuple[float, float] | None = None  # waiting at a door: since, last scan
        self._misses = 0                   # verification scans at the station without a fix
        self._looks: list[Pose] = []       # estimates after big verification fixes, standing
        self._backoff_v = 0.0
        self._wait_for: tuple[Situation | None, float] = (None, math.inf)  # None: in the way
        self._waited = 0.0                 # seconds waited for passers-by on this leg
        self._door_waited = False          # ... and whether for a blocked doorway (once a leg)
        self._in_way = 0.0                 # seconds stood for someone in the way on this leg
        self._clear_since: float | None = None
        self._wait_limit = 0.0             # the running wait's bound (s)
        self._displaced: Aim | None = None  # an occupied door point aimed past, and where
        self._scan: LaserScan | None = None  # the last laser scan (a displacement looks at it)
        self._displacements = 0            # displacements on this leg
        self._axis_wait = False            # waiting for a door point with no free position
        self._pending: list[tuple[str, object]] = []
        self._events: list[Event] = []
        self._outcome: Outcome | None = None
        self._cycle = 0
        self._time = 0.0
        self.target: int | None = None

    def _load(self, waypoints: Waypoints) -> None:
        self.waypoints = waypoints
        self.graph: nx.Graph = build_graph(waypoints)
        self._work: nx.Graph = self.graph  # the graph as the alternatives edited it
        self.gaps: dict[tuple[int, int], DoorGap] = door_gaps(self.world, waypoints.edges)
        self.est.load(waypoints, self.gaps)

    def set_waypoints(self, waypoints: Waypoints) -> None:
        """Load another waypoint file while idle (Ready or Done); the pose estimate stays.

        Raises
        ------
        ValueError
            The file has errors, or a GoTo is running or waiting for Resume.
        """
        if not waypoints.ok:
            raise ValueError("the waypoint file has errors and cannot be loaded")
        if not self.state.idle:
            raise ValueError(f"the navigator is busy ({self.state.value})")
        self._load(waypoints)
        self.follower.keep_last_point(waypoints.points, self.estimate if self.est.started else None)

    # ------------------------------------------------------------------ tour-guide interface
    def goto(self, station: int) -> None:
        """GoTo(station): applied at the next :meth:`step`; its outcome ends the navigation."""
        self._pending.append(("goto", int(station)))

    def resume(self, proceed: bool) -> None:
        """Resume(action) after an ERROR: continue to the same target, or end without it."""
        self._pending.append(("resume", bool(proceed)))

    def stop(self) -> None:
        """Stop: applied at the next :meth:`step`, which ends the running navigation in
        whatever state it is (also while waiting for Resume) with the robot halted and the
        outcome ERROR, reason ``stopped by operator``. With nothing running it is refused (an
        event, no outcome)."""
        self._pending.append(("stop", None))

    @property
    def estimate(self) -> Pose:
        """The pose estimate (m, rad, map frame)."""
        return self.est.pose

    # ------------------------------------------------------------------ cycle
    def step(self, frame: SensorFrame) -> NavOutput:
        """Consume one sensor frame and answer with a command and what happened."""
        self._cycle, self._time = frame.cycle, frame.time
        self._events = []
        self._outcome = None
        if self.est.begin(frame):
            # the driver starts odometry in the map frame, at the start pose it was given (as
            # Saphira does with the world's `position`); the point there is the first reached
            self.follower.last_point = point_at(self.waypoints.points, frame.odometry, 0.5)
        for kind, arg in self._pending:
            self._command(kind, arg, frame)
        self._pending.clear()
        self.grid.update(frame, self.est.at)
        self.contacts.see(frame.bumpers, frame.velocity[0])
        if frame.laser is not None and frame.laser_ok:
            laser_pose = self.est.at(frame.laser.pose)
            self.movers.update(frame.laser.ranges, laser_pose, frame.laser.stamp)
            self.oncoming.update(frame.laser.ranges, laser_pose, frame.laser.stamp)
            self.forward.see(frame.laser.ranges, frame.laser.pose)
            self._scan = frame.laser
        command = STOP
        if self.state in _WAITING:
            pass
        elif frame.missing:
            self._event("sensor", f"the {frame.missing} is not answering: stopped")
            self._fail(Reason.SENSOR_MISSING)
        else:
            if self.est.pending is not None:
                self.est.take(frame)
            command = HANDLERS[self.state](self, frame)
        self.contacts.sent(command.v)
        fix = self.est.fix
        if fix is not None and fix.correction_m > 0.03:
            self.movers.shifted()  # what was seen was placed with the old estimate
            self.oncoming.shifted()
        f = self.follower
        return NavOutput(command=command, state=self.state, estimate=self.estimate,
                         target=self.target, waypoint=f.next_point if f.sequence else None,
                         sequence=f.sequence, events=tuple(self._events), fix=self.est.fix,
                         outcome=self._outcome)

    def _set(self, state: NavState, then: NavState = NavState.FOLLOWING) -> None:
        """Enter ``state`` now (LOCALIZING goes on to ``then`` once the fix is taken)."""
        a, b = self.state.value, state.value
        if a != b:
            self._events.append(Event(self._cycle, "state", f"{a} -> {b}", {"from": a, "to": b}))
        self.state = state
        self._since = self._time
        self._then = then

    def _after_fix(self, state: NavState) -> None:
        """Enter ``state``, through LOCALIZING while a localization is pending."""
        self._set(NavState.LOCALIZING if self.est.pending is not None else state, then=state)

    def _event(self, kind: str, text: str, **data) -> None:
        self._events.append(Event(self._cycle, kind, text, data))

    # ------------------------------------------------------------------ commands
    def _command(self, kind: str, arg, frame: SensorFrame) -> None:
        if kind == "goto":
            station = int(arg)
            point = self.waypoints.points.get(station)
            if not self.state.idle:
                self._event("refused", f"GoTo({station}) refused: navigation is running")
                return
            if point is None or not point.is_station:
                self._event("invalid", f"GoTo({station}): no such station in the waypoint file")
                self._outcome = Outcome.of(Reason.INVALID_TARGET, station)
                return
            self.target = station
            self._work = self.graph
            self.follower.bumps = 0
            self._new_leg_waits()
            self._event("goto", f"GoTo({station})", station=station)
            if frame.missing:
                self._event("sensor", f"the {frame.missing} is missing: cannot start")
                self._fail(Reason.SENSOR_MISSING)
                return
            self._plan(first=True)
        elif kind == "resume":
            if self.state is not NavState.WAIT_RESUME:
                self._event("refused", "Resume refused: not waiting for resume")
                return
            if arg:
                self._event("resume", "Resume(true): continuing")
                self._work = self.graph
                self.follower.bumps = 0
                self._new_leg_waits()
                self._plan()
            else:
                self._event("resume", "Resume(false): the tour ends here")
                self._finish(Reason.ABORTED)
        elif kind == "stop":
            if self.state.idle:
                self._event("refused", "Stop refused: no navigation is running")
                return
            self._event("stop", f"Stop: the operator stopped the navigation in {self.state.value}")
            self.est.pending = None  # a localization asked for is not taken any more
            self._finish(Reason.STOPPED)

    # ------------------------------------------------------------------ instant states
    def _plan(self, first: bool = False) -> None:
        """PLANNING: the sequence of points from the last point reached to the target."""
        self._set(NavState.PLANNING)
        start = self.follower.start_point(self.waypoints.points, self.estimate)
        try:
            route = plan_route(self._work, start, self.target)
        except PlanError as exc:
            self._event("plan", f"no sequence of points to {self.target}: {exc}")
            self._fail(Reason.WAY_BLOCKED)
            return
        self._start_sequence(tuple(route.points), first)

    def _alternative(self, situation: Situation, distance_to_target: float = math.inf,
                     through_door: bool = False) -> VelocityCommand:
        """ALTERNATIVE: edit the graph and go on (thesis rules a..d), or end with an error."""
        self._set(NavState.ALTERNATIVE)
        f = self.follower
        decision = find_alternative(self._work, situation, f.sequence, f.index,
                                    distance_to_target=distance_to_target,
                                    through_door=through_door)
        self._event("alternative", f"{situation.value}: rule {decision.rule}")
        self._work = decision.graph
        if decision.reached:
            self._finish(Reason.REACHED)
        elif decision.error is not None:
            self._fail(decision.error)
        elif decision.skip_to is not None:
            f.skip_to(decision.skip_to, self._time)
            self._set(NavState.FOLLOWING)
        else:
            self._in_way = 0.0  # another way: its own patience with people in it
            self._start_sequence(decision.sequence)
        return STOP

    def _start_sequence(self, sequence: tuple[int, ...], first: bool = False) -> None:
        f = self.follower
        f.start(sequence, self._time)
        self._displaced, self._displacements = None, 0
        self._event("plan", "sequence " + " ".join(map(str, sequence)), sequence=list(sequence))
        start = self.waypoints.points[sequence[0]]
        if len(sequence) == 1:
            self._enter_correcting()
        elif self._is_door_edge(sequence[0], sequence[1]):
            self._enter_door_check()
        elif first and not self.est.localized_once and self.config.localization and \
                start.localization is not None:
            self.est.request(start)  # the start pose is only believed after a fix
            self._set(NavState.LOCALIZING, then=NavState.FOLLOWING)
        else:
            self._set(NavState.FOLLOWING)

    def _fail(self, reason: Reason) -> VelocityCommand:
        """End with ERROR ``reason``: wait for resume, standing (the command returned)."""
        self._outcome = Outcome.of(reason, self.target if self.target is not None else 0)
        self._event("error", f"ERROR: {reason.value} -- \"{self._outcome.message}\"",
                    reason=reason.value)
        self._set(NavState.WAIT_RESUME)
        return STOP

    def _finish(self, reason: Reason) -> VelocityCommand:
        """End the navigation with ``reason`` (OK when reached): done or ready, standing."""
        self._outcome = Outcome.of(reason, self.target if self.target is not None else 0)
        if reason is Reason.REACHED:
            self._event("reached", f"OK: station {self.target} reached", station=self.target)
            self.follower.last_point = self.target
        self._set(NavState.DONE if reason is Reason.REACHED else NavState.READY)
        self.follower.clear()
        return STOP

    # ------------------------------------------------------------------ handlers
    def _stand(self, frame: SensorFrame) -> VelocityCommand:
        """READY, DONE, WAIT_RESUME: the robot stands."""
        return STOP

    def _localizing(self, frame: SensorFrame) -> VelocityCommand:
        """LOCALIZING: stand until the estimate has taken its pending fix, then go on."""
        if self.est.pending is not None:
            return STOP
        then, start = self._then, self._then is NavState.FOLLOWING  # FOLLOWING: at the start
        if start and not self.est.localized_once and self.config.start_fix_required:
            self._event("lost", "no localization at the start: the start pose is unknown")
            return self._fail(Reason.LOST)
        self._set(then)
        return STOP if start else HANDLERS[then](self, frame)

    def _following(self, frame: SensorFrame) -> VelocityCommand:
        """FOLLOWING: the gradient method towards the next point, and the leg's checkers."""
        self.est.on_the_way(frame, self.follower.last_point)
        return self._follow(frame)

    def _backing_off(self, frame: SensorFrame) -> VelocityCommand:
        """BACKING_OFF: away from a bumper contact for ``backoff_s``, then follow again."""
        self.est.on_the_way(frame, self.follower.last_point)
        if self._time - self._since < self.config.backoff_s:
            return self._backoff_command()
        self._set(NavState.FOLLOWING)
        return self._follow(frame)

    def _backoff_command(self) -> VelocityCommand:
        """Back off at ``_backoff_v`` -- or stand when the grid holds something on that side
        within what is left of the back-off (:func:`core.following.backoff_clear`): someone
        who walked into the robot's back is no reason to drive into the door jamb ahead."""
        cfg, est = self.config, self.estimate
        left = abs(self._backoff_v) * max(cfg.backoff_s - (self._time - self._since), 0.0)
        window = self.grid.window((est.x, est.y), self._time)
        if not backoff_clear(window, est, self._backoff_v, left, ROBOT_RADIUS):
            return STOP
        # away from a contact at the back is forward: with anyone or anything standing or
        # coming ahead (the passer-by guard would slow down) the robot stands instead, and
        # it keeps off what the laser sees ahead (the grid's cells are a cell coarse)
        command = VelocityCommand(self._backoff_v, 0.0)
        if self._passerby_guard(command).v < command.v:
            return STOP
        return self._forward_guard(command)

    def _contact(self, frame: SensorFrame) -> VelocityCommand:
        """A bumper contact while following (:mod:`core.contacts`). Someone beside the robot
        (``mover_cells`` mover cells within ``passerby_near``): wait for them while there is
        wait left on this leg (each wait ``passerby_wait_s`` at most, then follow on), else
        back off -- uncounted either way. Nobody there and the robot made the contact: what it
        touched is fixed; mark it where the bumper felt it, count it towards ``bump_limit``
        (rule c), back off. Nobody seen and the contact made on the robot (someone at its
        back, out of the laser's view): move away from it, uncounted and unmarked -- it says
        nothing about the way."""
        est, f = self.estimate, self.follower
        contact = self.contacts.contact
        bumpers = frame.bumpers
        pressed = [i for i, b in enumerate(bumpers) if b]
        if self._someone_beside():
            if self._wait_left() > 0.0:
                why = "I touched someone" if contact.by_robot else "someone is pressing on me"
                return self._enter_waiting(None, why)
            _, self._backoff_v = f.bumped(bumpers, self._time, count=False)
            if contact.begun:
                self._event("bumped", "someone is pressing on me: moving away", bumpers=pressed)
        elif contact.by_robot:
            if contact.begun:
                self.grid.mark_contact(est, bumpers, ROBOT_RADIUS, self._time)
            blocked, self._backoff_v = f.bumped(bumpers, self._time, count=contact.begun)
            self._event("bump", f"bumper contact ({f.bumps}): backing off", bumpers=pressed)
            if blocked and contact.begun:
                return self._alternative(Situation.WAY_BLOCKED)
        else:
            _, self._backoff_v = f.bumped(bumpers, self._time, count=False)
            if contact.begun:
                self._event("bumped", "someone bumped into me: moving away", bumpers=pressed)
        self._set(NavState.BACKING_OFF)
        return self._backoff_command()

    def _someone_beside(self) -> bool:
        """Whether ``mover_cells`` mover cells lie within ``passerby_near`` of the robot's
        circle (:func:`core.contacts.someone_near`), or as many cells something came into
        within ``contact_recent_s`` (:func:`core.contacts.came_near`)."""
        cfg, est = self.config, self.estimate
        radius = ROBOT_RADIUS + cfg.passerby_near
        return someone_near(self.movers.movers(self._time), est.x, est.y, radius,
                            cfg.mover_cells) or came_near(
            *self.movers.lattice, est.x, est.y, radius,
            self._time - cfg.contact_recent_s) >= cfg.mover_cells

    def _follow(self, frame: SensorFrame) -> VelocityCommand:
        f = self.follower
        if self._door_seen_shut(frame):
            return self._door_closed_late()
        if frame.bumped:
            return self._contact(frame)
        looked = self._looked(frame)
        if looked:
            return self._door_point_occupied(waited_out=True, looked=looked)
        goal = self._goal()
        verdict = f.step(self.estimate, goal, self.grid, self.gradient, self._time)
        if verdict.leg is Leg.APPROACH:
            self._enter_correcting()
            return STOP
        if verdict.leg is Leg.REACHED:
            aim = self._displaced
            if aim is not None and aim.vantage is not None and aim.point == goal.number:
                self._displaced = replace(aim, vantage=None)  # looked from there: go on to it
                f.reset_leg(self._time)
                return STOP
            return self._reached_intermediate(goal)
        if verdict.situation is not None:
            aim = self._displaced
            if verdict.situation is Situation.POINT_OCCUPIED and aim is not None and \
                    aim.vantage is not None and aim.point == goal.number:
                self._displaced = replace(aim, vantage=None)  # no room to look from there
                f.reset_leg(self._time)
                return STOP
            if verdict.situation is Situation.POINT_OCCUPIED and self._goal_door() is not None:
                return self._door_point_occupied(waited_out=False)
            if verdict.situation is Situation.POINT_OCCUPIED and self.follower.final and \
                    self._someone_at_target(goal):
                return self._enter_waiting(verdict.situation, f"station {goal.number} is occupied "
                                           "by someone who came", verdict.distance_to_target,
                                           limit=self.config.target_wait_s)
            if self._passerby_in(verdict.situation, goal):
                return self._enter_waiting(verdict.situation, verdict.event[1],
                                           verdict.distance_to_target)
            if verdict.leg is Leg.NO_PATH and self._door_way_blocked():
                self._door_waited = True
                return self._enter_waiting(verdict.situation, f"{verdict.event[1]} through the "
                                           f"door between {f.last_point} and {goal.number}",
                                           verdict.distance_to_target,
                                           limit=self.config.door_wait_s)
            self._event(*verdict.event)
            return self._alternative(verdict.situation, verdict.distance_to_target)
        command = self._passerby_guard(verdict.command)
        if command.v == 0.0 and verdict.command.v > 0.0:
            if self._in_way >= self.config.passerby_patience_s:
                self._event("blocked", f"people keep crossing my way: stood {self._in_way:.0f} s "
                            f"for them on the way to {goal.number}",
                            waited_s=round(self._in_way, 1))
                return self._alternative(Situation.WAY_BLOCKED)
            return self._enter_waiting(None, "someone is crossing my way")
        return self._forward_guard(command)

    def _forward_guard(self, command: VelocityCommand) -> VelocityCommand:
        """Keep the robot's circle, swept along the commanded arc, off the laser's returns
        (:class:`core.forwardguard.ForwardGuard`): slower, sliding along, or turning on the
        spot where the planned way hugs a corner closer than the robot fits."""
        if command.v <= 0.0 or not self.config.forward_guard:
            return command
        v, w = self.forward.command(command.v, command.w, self.est.odometry)
        return command if (v, w) == (command.v, command.w) else VelocityCommand(v, w)

    # ------------------------------------------------------------------ passers-by
    def _wait_left(self, limit: float | None = None) -> float:
        """The wait before the rules left on this leg (s) of ``limit`` (default
        ``passerby_wait_s``); less than ``passerby_clear_s`` is none."""
        left = (self.config.passerby_wait_s if limit is None else limit) - self._waited
        return left if left > self.config.passerby_clear_s else 0.0

    def _passerby_near_robot(self, radius: float) -> bool:
        est = self.estimate
        return self._wait_left() > 0.0 and self.movers.near(est.x, est.y, radius, self._time)

    def _passerby_in(self, situation: Situation, goal: Point) -> bool:
        """Whether to wait (there is wait left on this leg) before the rules: for an occupied
        point whose rule edits the graph or ends the GoTo (a, d: a door point, the target) --
        someone standing still looks like a chair to the laser, only time tells them apart --
        and for no path or no progress when someone who came (a mover) is near the robot."""
        if self._wait_left() <= 0.0:
            return False
        if situation is Situation.POINT_OCCUPIED:
            f = self.follower
            seq, i = f.sequence, f.index
            return f.final or self._is_door_edge(seq[i - 1], seq[i]) or (
                i + 1 < len(seq) and self._is_door_edge(seq[i], seq[i + 1]))
        return self._passerby_near_robot(ROBOT_RADIUS + self.config.passerby_slow_gap)

    def _passerby_guard(self, command: VelocityCommand) -> VelocityCommand:
        """Slow down for what moved close ahead (:func:`core.movers.passerby_speed`) and for
        what comes at the robot in its lane (:func:`core.oncoming.oncoming_speed`)."""
        if command.v <= 0.0:
            return command
        cfg = self.config
        v = passerby_speed(self.movers.movers(self._time, cfg.passerby_recent_s), self.estimate,
                           ROBOT_RADIUS, cfg.passerby_stop_gap, cfg.passerby_slow_gap,
                           cfg.passerby_lane, command.v)
        if v > 0.0 and self._crosser_ahead():
            v = 0.0
        if v > 0.0:
            on = self.oncoming
            v = min(v, oncoming_speed(on.gap, on.closing, cfg.passerby_decel,
                                      cfg.oncoming_latency_s, cfg.oncoming_margin, v))
        if v > 0.0:
            est = self.estimate
            v = standing_speed(self.movers.standing(est.x, est.y, ROBOT_RADIUS + cfg.passerby_near,
                                                    self._time, 0.3), est, ROBOT_RADIUS,
                               cfg.passerby_decel, cfg.passerby_walk_speed,
                               cfg.passerby_latency_s, cfg.passerby_creep, v)
        if v > 0.0 and cfg.walker_watch:
            v = self._walker_speed(v)
        return command if v >= command.v else VelocityCommand(v, command.w)

    def _walker_speed(self, v: float) -> float:
        """``v`` (m/s) or less: all but stopped by the time someone walking near the robot
        (:attr:`core.oncoming.OncomingWatch.arrived`) could walk into it
        (:func:`core.movers.walker_speed`)."""
        cfg = self.config
        return walker_speed(self.oncoming.arrived, self.estimate, ROBOT_RADIUS,
                            cfg.passerby_decel, cfg.walker_speed, cfg.walker_latency_s,
                            cfg.walker_harmless, v)

    def _crosser_ahead(self) -> bool:
        """Whether the movers near the robot walk so as to cross its way ahead within
        ``passerby_horizon_s`` (:func:`core.movers.mover_motion`,
        :func:`core.movers.crossing_ahead`): give way before their line, not on it."""
        cfg, est = self.config, self.estimate
        xy, at = self.movers.timed(self._time, cfg.passerby_motion_s)
        if xy.shape[0] < 2:  # no motion to tell (mover_motion needs two cells): no crosser
            return False
        near = np.hypot(xy[:, 0] - est.x, xy[:, 1] - est.y) < ROBOT_RADIUS + cfg.passerby_slow_gap
        motion = mover_motion(xy[near], at[near], self._time)
        return motion is not None and crossing_ahead(
            motion[0], motion[1], est, ROBOT_RADIUS, cfg.passerby_lane, cfg.passerby_slow_gap,
            cfg.passerby_horizon_s)

    def _enter_waiting(self, situation: Situation | None, why: str,
                       distance_to_target: float = math.inf, limit: float | None = None,
                       ) -> VelocityCommand:
        """WAITING: stand for someone passing. ``situation`` is the trouble whose rules wait
        (``passerby_wait_s`` per leg at most, shared by its waits, or ``limit`` in all);
        ``None``: someone is in the way ahead (each such wait ``passerby_wait_s`` at most,
        then follow on: the leg's checkers, whose clocks run on, decide)."""
        self._wait_for = (situation, distance_to_target)
        self._clear_since = None
        self._axis_wait = False
        limit = self.config.passerby_wait_s if situation is None else self._wait_left(limit)
        self._wait_limit = limit
        self._event("passerby", f"{why}: waiting up to {limit:.0f} s for them to pass",
                    situation=situation.value if situation else "in the way",
                    wait_s=round(limit, 1))
        self._set(NavState.WAITING)
        return STOP

    def _waiting(self, frame: SensorFrame) -> VelocityCommand:
        """WAITING: stand until the way has been clear for ``passerby_clear_s`` (then follow
        on, the graph as it was), or the wait is used up (then the rules a..d for what
        stays, or -- someone in the way -- follow on)."""
        cfg, f = self.config, self.follower
        situation, distance = self._wait_for
        waited = self._time - self._since
        goal = self._goal()
        if situation is Situation.POINT_OCCUPIED:
            clear = not self.grid.occupied_near(goal.x, goal.y, cfg.clearance_radius, "sensor")
        else:
            est = self.estimate
            clear = not frame.bumped and passerby_speed(
                self.movers.movers(self._time, cfg.passerby_recent_s), est, ROBOT_RADIUS,
                cfg.passerby_stop_gap, cfg.passerby_slow_gap, cfg.passerby_lane, 1.0) > 0.0 \
                and not self._crosser_ahead() and (situation is None or
                     self.gradient.update(self.grid, est, (goal.x, goal.y)).path_exists)
        if not clear:
            self._clear_since = None
        elif self._clear_since is None:
            self._clear_since = self._time
        if clear and self._time - self._clear_since >= cfg.passerby_clear_s - 1e-9:
            self._event("passed", f"the way is clear after {waited:.1f} s: going on",
                        waited_s=round(waited, 1))
            if situation is not None:
                self._waited += waited
                f.reset_leg(self._time)
            else:
                self._in_way += waited
            self._set(NavState.FOLLOWING)
            return STOP
        if self._axis_wait and self._axis_freed(waited):
            return STOP
        if situation is Situation.POINT_OCCUPIED and f.final and self._wait_limit < \
                self._wait_left(cfg.target_wait_s) - 1e-9 and self._someone_at_target(goal):
            self._wait_limit = self._wait_left(cfg.target_wait_s)
            self._event("passerby", f"someone who came is at station {goal.number}: waiting up "
                        f"to {self._wait_limit:.0f} s in all", situation=situation.value,
                        wait_s=round(self._wait_limit, 1))
        if waited < self._wait_limit - 1e-9:
            return STOP
        self._event("waited", f"still in the way after {waited:.1f} s: it stays",
                    waited_s=round(waited, 1))
        if situation is None:
            self._in_way += waited
            self._set(NavState.FOLLOWING)
            return STOP
        self._waited += waited
        if situation is Situation.POINT_OCCUPIED and self._goal_door() is not None:
            return self._door_point_occupied(waited_out=True)
        if situation is Situation.POINT_OCCUPIED:
            est = self.estimate
            distance = math.hypot(goal.x - est.x, goal.y - est.y)
            self._event("occupied", f"point {goal.number} is occupied")
        else:
            self._event("blocked", f"no free way towards {goal.number}")
        return self._alternative(situation, distance)

    # -- an occupied door point is aimed past on its door's axis (core/displacement.py)
    def _goal_door(self) -> Door | None:
        """The door of the next point when it is a door point (on one DOOR edge of the
        sequence) and not the target, else None."""
        f = self.follower
        seq, i = f.sequence, f.index
        if f.final or i == 0:
            return None
        doors = [self._work.edges[a, b]["door"] for a, b in ((seq[i - 1], seq[i]),
                                                             (seq[i], seq[i + 1]))
                 if self._is_door_edge(a, b)]
        return doors[0] if len(doors) == 1 else None

    def _door_point_occupied(self, waited_out: bool, looked: str = "") -> VelocityCommand:
        """The next point, a door point, is occupied: aim at the nearest position on its
        door's axis that keeps its purpose (:func:`core.displacement.displaced_point`) -- at
        once when nothing near the point came moving (it has stood there since it was first
        seen), after the wait for passers-by otherwise (``waited_out``: that wait is over).
        Without such a position the way to the door is blocked: wait ``door_wait_s`` in all
        on this leg (someone in front of a door steps aside), then rule a -- unless the robot
        has come through the door to the point already: then it is skipped (rule b.2).
        When the only positions lie out of sight (beyond the box on the point) the robot goes
        to look: to a vantage point beside it, then towards the nearest of them
        (``looking`` event); once it and its way to the door are in view (``looked`` "view")
        it is judged again, on what the laser sees; not in view within ``displace_look_s``
        (``looked`` "late"), there is none."""
        cfg, est, f = self.config, self.estimate, self.follower
        point = self.waypoints.points[f.next_point]
        door = self._goal_door()
        found = None
        if looked != "late" and (self._displacements < cfg.displace_tries or looked):
            found, win, cost, scan = self._look_on_axis(point, door, unseen=True)
            if found is not None and not found.seen and \
                    self._displacements >= cfg.displace_tries:
                found = None    # judged in view beyond the tries: no new look
        xy = self.movers.movers(self._time)   # a beam grazing a box marks a cell or two
        came = np.count_nonzero(np.hypot(xy[:, 0] - point.x, xy[:, 1] - point.y) <=
                                cfg.clearance_radius + cfg.passerby_near) >= cfg.mover_cells
        goal = self._goal()
        distance = math.hypot(goal.x - est.x, goal.y - est.y)
        if found is not None and (waited_out or not came or self._wait_left() <= 0.0):
            vantage = None if found.seen else vantage_point(
                win, cost, (est.x, est.y), (found.x, found.y), door,
                clearance=cfg.clearance_radius, scan=scan)
            self._displaced = Aim(point.number, found.x, found.y, found.seen, vantage,
                                  self._time)
            self._displacements += 1
            what = "something that stays" if waited_out else \
                "something standing there since it was first seen"
            where = "nearer the door" if found.toward_door else "farther from the door"
            data = dict(point=point.number, x=round(found.x, 3), y=round(found.y, 3),
                        shift_m=round(found.shift, 3), toward_door=found.toward_door)
            if not found.seen:      # beyond what hides it: go and look (core/displacement.py)
                frm = "" if vantage is None else \
                    f"from ({vantage[0]:.2f}, {vantage[1]:.2f}) "
                self._event("looking", f"point {point.number} is occupied by {what} and its "
                            f"door's axis beyond it is out of sight: going to look {frm}at "
                            f"({found.x:.2f}, {found.y:.2f}), {found.shift:.2f} m {where}, "
                            "where the map is free", **data,
                            vantage=None if vantage is None else [round(v, 3) for v in vantage])
            else:
                self._event("displaced", f"point {point.number} is occupied by {what}: aiming "
                            f"{found.shift:.2f} m {where} on its axis, at ({found.x:.2f}, "
                            f"{found.y:.2f}){', now in sight' if looked else ''}", **data)
            f.reset_leg(self._time)
            self._set(NavState.FOLLOWING)
            return STOP
        seq, i = f.sequence, f.index
        if found is None:
            self._displaced = None  # what was aimed at is taken too: wait for the point itself
        if looked and found is None:
            self._event("looked", f"the axis of point {point.number}'s door is in view: no "
                        "free position on it" if looked == "view" else "I could not see the "
                        f"axis of point {point.number}'s door within {cfg.displace_look_s:.0f} "
                        "s: no free position known on it", point=point.number)
        if found is None and self._is_door_edge(seq[i - 1], seq[i]) and \
                past_door((est.x, est.y), (point.x, point.y), door, _THROUGH):
            self._event("occupied", f"point {point.number} is occupied (I am through its door)")
            return self._alternative(Situation.POINT_OCCUPIED, distance, through_door=True)
        if found is None and self._wait_left(cfg.door_wait_s) > 0.0:
            command = self._enter_waiting(Situation.POINT_OCCUPIED, f"point {point.number} is "
                                          "occupied and so is the way to its door", distance,
                                          limit=cfg.door_wait_s)
            self._axis_wait = True  # looked at again during the wait (_axis_freed)
            return command
        if found is not None and not waited_out:
            return self._enter_waiting(Situation.POINT_OCCUPIED,
                                       f"point {point.number} is occupied", distance)
        self._event("occupied", f"point {point.number} is occupied")
        return self._alternative(Situation.POINT_OCCUPIED, distance)

    def _look_on_axis(self, point: Point, door: Door, unseen: bool):
        """The nearest free position on ``door``'s axis for the occupied ``point``
        (:func:`core.displacement.displaced_point`; ``unseen``: a provisional one out of sight
        too), with the grid window, its cost and the last scan it was judged on."""
        cfg, est = self.config, self.estimate
        win = self.grid.window((est.x, est.y), self._time)
        cost, scan = self.gradient.cost(win), self._scan_in_map()
        found = displaced_point(win, cost, (est.x, est.y), (point.x, point.y), door,
                                clearance=cfg.clearance_radius,  # to cell squares
                                max_shift=cfg.displace_max_m, door_min=cfg.displace_door_min_m,
                                front_min=cfg.displace_door_front_m, unseen=unseen, scan=scan)
        return found, win, cost, scan

    def _axis_freed(self, waited: float) -> bool:
        """Waiting for a door point with no free position on its door's axis (the door wait):
        every ``axis_look_s`` look again for one in sight (:func:`core.displacement.
        displaced_point`, no provisional one) and, found, aim at it and follow on. Someone
        pacing through the point frees the axis now and then -- and stands at the end of
        their way while the robot waits near them: one look at the end of the wait would
        find them there each time (issue 11, people 9317 / 9321)."""
        cfg, f = self.config, self.follower
        if waited < cfg.axis_look_s - 1e-9 or \
                round(waited / CYCLE_S) % max(1, round(cfg.axis_look_s / CYCLE_S)):
            return False
        point, door = self.waypoints.points[f.next_point], self._goal_door()
        if door is None:
            return False
        found = self._look_on_axis(point, door, unseen=False)[0]
        if found is None or found.shift < 0.5 * self.grid.config.resolution:
            return False            # the point itself is free: the wait's own rule (passed)
        self._waited += waited
        self._displaced = Aim(point.number, found.x, found.y, True, None, self._time)
        self._displacements += 1
        where = "nearer the door" if found.toward_door else "farther from the door"
        self._event("displaced", f"point {point.number} is still occupied after {waited:.1f} s, "
                    f"a position on its door's axis is free now: aiming {found.shift:.2f} m "
                    f"{where}, at ({found.x:.2f}, {found.y:.2f})", point=point.number,
                    x=round(found.x, 3), y=round(found.y, 3), shift_m=round(found.shift, 3),
                    toward_door=found.toward_door, waited_s=round(waited, 1))
        f.reset_leg(self._time)
        self._set(NavState.FOLLOWING)
        return True

    def _door_way_blocked(self) -> bool:
        """Whether to wait, no free path being left on a door's own leg (between its two
        points): once a leg, with wait left of ``door_wait_s`` on it. What stands in a doorway
        or just before it is most often someone, who steps aside (as for an occupied door
        point without a displaced position), and rule c would cut the door."""
        f = self.follower
        seq, i = f.sequence, f.index
        return not self._door_waited and 0 < i < len(seq) and \
            self._is_door_edge(seq[i - 1], seq[i]) and \
            self._wait_left(self.config.door_wait_s) > 0.0

    def _looked(self, frame: SensorFrame) -> str:
        """While a provisional displaced position (out of sight when it was chosen) is aimed
        at: "view" when it and its way along the axis to the door are in view now (in sight
        in the grid and seen free by this cycle's scan, :func:`core.displacement.in_view`;
        not in the cycle a fix emptied the grid of what was seen), "late" when that has not
        happened within ``displace_look_s``; else ""."""
        aim, fix = self._displaced, self.est.fix
        if aim is None or aim.seen or aim.point != self.follower.next_point or \
                self._goal_door() is None:
            return ""
        if self._time - aim.since > self.config.displace_look_s:
            return "late"
        if frame.laser is None or not frame.laser_ok or \
                (fix is not None and fix.cycle == self._cycle and fix.correction_m > 0.03):
            return ""
        ranges, pose = self._scan_in_map()
        seen = in_view(self.grid.window((pose.x, pose.y), self._time), (pose.x, pose.y),
                       (aim.x, aim.y), self._goal_door(), (ranges, pose))
        return "view" if seen else ""

    def _scan_in_map(self) -> tuple[np.ndarray, Pose] | None:
        """The last laser scan's ranges and the pose it was taken at, in the map frame."""
        scan = self._scan
        return None if scan is None else (scan.ranges, self.est.at(scan.pose))

    def _new_leg_waits(self) -> None:
        """A new leg (a GoTo, a Resume, a point reached): its own waits and patience."""
        self._waited, self._door_waited, self._in_way = 0.0, False, 0.0

    def _reached_intermediate(self, goal: Point) -> VelocityCommand:
        f = self.follower
        self._new_leg_waits()
        self._displaced, self._displacements = None, 0
        goal = self.waypoints.points[goal.number]  # a displaced point localizes as declared
        self._event("waypoint", f"point {goal.number} reached", point=goal.number)
        f.advance(self._time)
        if self._is_door_edge(goal.number, f.next_point):
            self._enter_door_check()
            return STOP
        self.est.request(goal)  # taken from the next scan, on the way
        nxt = self._goal()
        result = self.gradient.update(self.grid, self.estimate, (nxt.x, nxt.y))
        return result.command if result.path_exists else STOP

    def _enter_door_check(self) -> None:
        a, b = self.follower.last_point, self.follower.next_point
        self._door = DoorCheck(a, b, self.gaps.get((a, b)))
        self._doorway = None
        self.est.request(self.waypoints.points[a])
        self._event("door", f"door ahead between {a} and {b}: checking it")
        self._after_fix(NavState.FACING_DOOR)

    # -- a door that closes after the check said open (DESIGN 6.5: still "door closed")
    def _door_leg(self) -> DoorGap | None:
        """The gap of the door the leg being driven passes (its check said open), or None."""
        f = self.follower
        a, b = f.last_point, f.next_point
        if a is None or b is None or not self._is_door_edge(a, b):
            return None
        return self.gaps.get((a, b))

    def _door_seen_shut(self, frame: SensorFrame) -> bool | None:
        """On a door leg, not through the door yet: whether this frame's scan sees the leaf
        shut in the gap (None: no door leg, no scan, through, or the door not in view)."""
        gap = self._door_leg()
        scan = frame.laser
        if gap is None or scan is None:
            return None
        at, start = self.est.at(scan.pose), self.waypoints.points[self.follower.last_point]
        if gap.door.orientation is Orientation.HORIZONTAL:
            through = (at.y - gap.door.y) * (start.y - gap.door.y) <= 0.0
        else:
            through = (at.x - gap.door.x) * (start.x - gap.door.x) <= 0.0
        return None if through else door_shut(scan.ranges, at, gap)

    def _door_closed_late(self) -> VelocityCommand:
        f = self.follower
        gap = self._door_leg()
        self._event("doorclosed", f"the door between {f.last_point} and {f.next_point} is "
                    "closed (it closed after the check)", door=[gap.door.x, gap.door.y])
        return self._alternative(Situation.DOOR_CLOSED)

    def _facing_door(self, frame: SensorFrame) -> VelocityCommand:
        """FACING_DOOR: turn on the spot towards the door's centre."""
        if self._door.gap is None:  # no gap in the world at that DOOR: nothing to check
            self._set(NavState.FOLLOWING)
            return STOP
        command = self._door.face(self.estimate, self.config.turn_speed)
        if command is None:
            self._set(NavState.CHECKING_DOOR)
        return command or STOP

    def _checking_door(self, frame: SensorFrame) -> VelocityCommand:
        """CHECKING_DOOR: a scan after the turn decides: open (a fix along the wall), closed."""
        cfg, door, scan = self.config, self._door, frame.laser
        since = self._since if self._doorway is None else self._doorway[1]
        verdict, opening, at_scan = door.look(scan, since, self._time, self.est.at,
                                              cfg.scan_wait_s, cfg.door_blocked_fraction)
        if verdict is DoorVerdict.WAITING:
            return STOP
        if verdict is DoorVerdict.OCCUPIED:
            return self._in_doorway(scan.stamp, blocked_ends(scan.ranges, at_scan, door.gap))
        kind, text, data = door.event(verdict, opening)
        self._event(kind, text, **data)
        if verdict is DoorVerdict.CLOSED:
            return self._alternative(Situation.DOOR_CLOSED)
        if verdict is DoorVerdict.OPEN and cfg.localization:   # as far as the uncertainty allows
            self.est.door_fix(at_scan, scan.pose, door.gap, opening.offset,
                              self.waypoints.points[door.a])
        self._set(NavState.FOLLOWING)
        return STOP

    def _in_doorway(self, stamp: float, ends: np.ndarray) -> VelocityCommand:
        """CHECKING_DOOR, something in the doorway or before it that is no leaf (someone,
        mostly; ``ends``: where the beams it stops end, m): stand and look again at each scan,
        ``doorway_wait_s`` at most; then go on, and the leg's usual checkers decide about what
        stays (rules a, c). A leaf seen meanwhile is a closed door (rule b), an opening an
        open one. It is "someone" when mover cells (:mod:`core.movers`) lie where the beams
        end."""
        door = self._door
        if self._doorway is None:
            cells = self.movers.movers(self._time)
            someone = bool(len(cells) and len(ends)) and bool(
                (np.hypot(ends[:, None, 0] - cells[None, :, 0],
                          ends[:, None, 1] - cells[None, :, 1]) < 0.2).any())
            kind, text, data = door.doorway_event(someone, self.config.doorway_wait_s)
            self._event(kind, text, **data)
            self._doorway = (self._time, stamp)
            return STOP
        waited = self._time - self._doorway[0]
        if waited < self.config.doorway_wait_s - 1e-9:
            self._doorway = (self._doorway[0], stamp)
            return STOP
        kind, text, data = door.stays_event(waited)
        self._event(kind, text, **data)
        self._set(NavState.FOLLOWING)
        return STOP

    def _enter_correcting(self) -> None:
        self.approach.begin(self._time)
        self.est.request(self._goal())
        self._after_fix(NavState.CORRECTING)

    def _correcting(self, frame: SensorFrame) -> VelocityCommand:
        """CORRECTING: drive to the exact station point."""
        goal, est = self._goal(), self.estimate
        if self.approach.in_position(est, (goal.x, goal.y), self._time):
            self._set(NavState.TURNING)
            return STOP
        if frame.bumped:
            return self._contact_at_station(frame)
        command = self._passerby_guard(self.approach.drive_command(est, (goal.x, goal.y)))
        return self._forward_guard(command)

    def _contact_at_station(self, frame: SensorFrame) -> VelocityCommand:
        """A bumper contact on the way to the exact station point. The robot drove into
        something that stays there: "target blocked". Someone pressed on it, or is beside it
        (:meth:`_someone_at_target`): wait for the station to be clear, ``target_wait_s`` per
        leg at most (people who do not give way walk on), then rule d."""
        self._event("bump", "bumper contact at the station")
        est, goal = self.estimate, self._goal()
        someone = not self.contacts.contact.by_robot or self._someone_at_target(goal)
        if someone and self._wait_left(self.config.target_wait_s) > 0.0:
            return self._enter_waiting(Situation.POINT_OCCUPIED, "someone is at the station",
                                       math.hypot(goal.x - est.x, goal.y - est.y),
                                       limit=self.config.target_wait_s)
        return self._fail(Reason.TARGET_BLOCKED)

    def _someone_at_target(self, goal: Point) -> bool:
        """Whether someone who came is on the target or beside the robot (``mover_cells``
        mover cells within ``passerby_near`` of the point's circle or of the robot's) while
        there is wait left for them on this leg (``target_wait_s`` in all): people who do not
        give way walk on, a chair on the station brings no mover cells (rule d after the
        ``passerby_wait_s`` wait)."""
        cfg = self.config
        if self._wait_left(cfg.target_wait_s) <= 0.0:
            return False
        return self._someone_beside() or someone_near(
            self.movers.movers(self._time), goal.x, goal.y,
            cfg.clearance_radius + cfg.passerby_near, cfg.mover_cells)

    def _turning(self, frame: SensorFrame) -> VelocityCommand:
        """TURNING: turn to the station's final heading; then verify (or done when the station
        has no localization info: the estimate is all there is)."""
        goal = self._goal()
        command = self.approach.turn_command(self.estimate, goal.final_angle)
        if command is not None:
            return command
        if self.config.localization and goal.localization is not None:
            self._misses, self._looks = 0, []
            self.est.request(goal)
            self._set(NavState.VERIFYING)
            return STOP
        return self._finish(Reason.REACHED)

    def _verifying(self, frame: SensorFrame) -> VelocityCommand:
        """VERIFYING: localize at the station; OK only when the corrected estimate is within
        the tolerances of the station, else drive or turn again (``final_passes`` in all),
        else ERROR "not at the station". Without a fix nothing is verified: another scan is
        tried ``verify_tries`` times in all. A fix that moves the standing robot's estimate
        beyond the tolerances is not acted on alone (a wrong match happens: another corner):
        the robot looks again until a fix agrees with an earlier one, ``verify_tries`` looks
        at most, then takes the last."""
        if self.est.pending is not None:
            return STOP
        goal = self._goal()
        axis = open_axis(goal) if self.est.fix is not None else self._any_fix(frame, goal)
        if self.est.fix is None:
            self._misses += 1
            if self._misses < self.config.verify_tries:
                self.est.request(goal)
                return STOP
            self._event("unverified", f"station {goal.number}: no localization after "
                        f"{self._misses} scans, the position is not verified")
            return self._fail(Reason.NOT_AT_STATION)
        before = self.est.fix.before
        est = self._complete_fix(frame, goal, axis)
        jump = self.approach.off(est, (before.x, before.y), before.theta)
        agreed = any(self.approach.off(est, (p.x, p.y), p.theta) is None for p in self._looks)
        if jump is not None and not agreed and len(self._looks) < self.config.verify_tries:
            self._looks.append(est)
            self._event("verify", f"station {goal.number}: the fix moved the estimate "
                        f"{jump[0]:.2f} m / {math.degrees(jump[1]):.1f} deg: looking again")
            self.est.request(goal)
            return STOP
        off = self.approach.off(est, (goal.x, goal.y), goal.final_angle)
        if off is None:
            return self._finish(Reason.REACHED)
        text = f"{off[0]:.2f} m / {math.degrees(off[1]):.1f} deg off"
        if self.approach.passes < self.config.final_passes:
            self._event("verify", f"station {goal.number}: {text}, correcting again",
                        off_m=off[0], off_deg=math.degrees(off[1]))
            self.approach.start(self._time)
            drive = math.hypot(goal.x - est.x, goal.y - est.y) > self.approach.tolerance
            self._set(NavState.CORRECTING if drive else NavState.TURNING)
            return STOP
        self._event("unverified", f"not at the station {goal.number}: {text} after "
                    f"{self.approach.passes} passes", off_m=off[0], off_deg=math.degrees(off[1]))
        return self._fail(Reason.NOT_AT_STATION)

    def _any_fix(self, frame: SensorFrame, goal: Point) -> str | None:
        """No fix from the station's own feature (a chair in the way, or a turn on the spot
        left the heading too far off to find it): take what the map offers in this scan. It
        verifies what it fixes; returns the coordinate it leaves open."""
        scan = frame.laser
        if scan is None:
            return None
        if refine_by_map(self.est, scan, goal, self.world):   # every wall in view: all three
            return None
        at = self.est.at(scan.pose)
        found = localize_any(scan.ranges, at, self.waypoints.corners, self.world)
        if found is not None and found.accepted and \
                at.distance_to(found.pose) <= self.config.fix_gate_m and \
                abs(math.degrees(wrap_angle(found.pose.theta - at.theta))) <= \
                self.config.fix_gate_deg and \
                self.est.consistent(at, found.pose, found.fixed, goal, found.method):
            self.est.apply(found.pose, scan.pose, goal, found.method, found.fixed)
            return left_open(found.fixed)
        return None

    def _complete_fix(self, frame: SensorFrame, goal: Point, axis: str | None) -> Pose:
        """After a fix at the station: the coordinate ``axis`` it leaves open (a WALL or
        CORRIDOR), from the same scan, then the scan matched to the map's walls when that
        determines the whole pose (:mod:`core.stationfix`); the estimate then."""
        scan = frame.laser
        if scan is not None:
            found = completing_fix(scan.ranges, self.est.at(scan.pose), axis, self.world,
                                   self.waypoints.corners)
            at = self.est.at(scan.pose)
            if found is not None and \
                    self.est.consistent(at, found.pose, (axis,), goal, found.method):
                self.est.apply(found.pose, scan.pose, goal, found.method, (axis,))
            if self.est.fix.method != MAP_METHOD:   # then every wall in view refines it
                refine_by_map(self.est, scan, goal, self.world)
        return self.estimate

    # ------------------------------------------------------------------ helpers
    def _goal(self) -> Point:
        """The next point, where it is aimed at: displaced when something stays on it."""
        point = self.waypoints.points[self.follower.next_point]
        d = self._displaced
        if d is None or d.point != point.number:
            return point
        return replace(point, x=d.goal[0], y=d.goal[1])

    def _is_door_edge(self, a: int, b: int) -> bool:
        return self._work.has_edge(a, b) and self._work.edges[a, b].get("door") is not None


Handler = Callable[[Navigator, SensorFrame], VelocityCommand]

HANDLERS: dict[NavState, Handler] = {
    NavState.READY: Navigator._stand,
    NavState.LOCALIZING: Navigator._localizing,
    NavState.FOLLOWING: Navigator._following,
    NavState.BACKING_OFF: Navigator._backing_off,
    NavState.WAITING: Navigator._waiting,
    NavState.FACING_DOOR: Navigator._facing_door,
    NavState.CHECKING_DOOR: Navigator._checking_door,
    NavState.CORRECTING: Navigator._correcting,
    NavState.TURNING: Navigator._turning,
    NavState.VERIFYING: Navigator._verifying,
    NavState.WAIT_RESUME: Navigator._stand,
    NavState.DONE: Navigator._stand,
}
"""Fig. 10 as a table: the handler of each state a cycle can start in (every state but the
instant ones). A handler returns the cycle's command and makes the state's transitions."""
