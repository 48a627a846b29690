"""Navigation control: the state machine of the thesis' Fig. 10, joining the six components.

The navigator knows the robot only through a :class:`core.frames.SensorFrame` each 100 ms
cycle and answers with a :class:`core.events.NavOutput` (a velocity command, its state, the pose
estimate, events, localization fixes and, when a GoTo or Resume ends, its outcome).

    Ready --GoTo--> Planning --> Following <--> Localizing --> ... --> Correcting --> Done/Ready
                                    |
                                    +--> Alternative --> (new plan | Wait for resume)
    Wait for resume --Resume(true)--> Following;  --Resume(false)--> Ready

The pose estimate is the odometry composed with a correction transform; a localization fix
updates the correction, it does not move the robot -- except at the final point, where the
robot drives to the exact station pose and heading (thesis 3.4.3.4).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import networkx as nx
import numpy as np

from core.alternatives import Decision, Situation, find_alternative
from core.doorcheck import door_blocked_fraction, measure_opening
from core.doors import DoorGap, find_gap
from core.events import (
    Event,
    LocalizationFix,
    NavOutput,
    NavState,
    Outcome,
    Reason,
)
from core.frames import STOP, SensorFrame, VelocityCommand
from core.geometry import IDENTITY, Pose, compose, inverse, wrap_angle
from core.gradient import GradientPlanner
from core.interpoints import Orientation, Point, Waypoints
from core.localgrid import LocalGrid
from core.localization import localize, localize_any
from core.planner import PlanError, build_graph
from core.planner import plan as plan_route
from core.world import World


@dataclass(frozen=True)
class NavConfig:
    """Parameters of the navigator (SI units). ``to_dict``/``from_dict`` travel in recordings."""

    reach_radius: float = 0.6            # cyan circle: an intermediate point counts as reached
    clearance_radius: float = 0.35       # magenta circle: the point is occupied if this is
    clearance_check_range: float = 2.5   # check occupation when the robot is this close
    occupied_for_s: float = 2.0          # ... and it stays occupied this long
    approach_radius: float = 0.5         # switch to the exact final approach
    target_tolerance: float = 0.03
    heading_tolerance_deg: float = 1.5
    approach_speed: float = 0.15
    approach_max_s: float = 40.0         # give the exact approach this long, then turn
    turn_speed: float = 0.8              # rad/s
    final_passes: int = 3
    no_path_s: float = 6.0
    progress_window_s: float = 25.0
    progress_min_m: float = 0.3
    bump_limit: int = 3
    backoff_s: float = 1.2
    backoff_speed: float = 0.15
    localization: bool = True
    fix_gate_m: float = 0.6
    fix_gate_deg: float = 20.0
    start_fix_required: bool = True
    door_blocked_fraction: float = 0.5
    escape_distance: float = 0.45        # creep away from an obstacle this close ...
    escape_speed: float = 0.08           # ... at this speed, when no path is left
    relocalize_every_m: float = 1.5      # localize on the way after this much driving
    door_fix_gate_m: float = 0.3         # largest along-wall correction taken from a door
    scan_wait_s: float = 1.0             # give up waiting for a usable scan after this

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> NavConfig:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


def _shifted_along(pose: Pose, gap: DoorGap, offset: float) -> Pose:
    """``pose`` moved by ``-offset`` (m) along the wall of ``gap``'s door: the correction a
    measured door opening (:class:`core.doorcheck.Opening`) gives."""
    if gap.door.orientation is Orientation.HORIZONTAL:
        return Pose(pose.x - offset, pose.y, pose.theta)
    return Pose(pose.x, pose.y - offset, pose.theta)


# Sub-phases of the states that take several cycles.
_PH_NONE = ""
_PH_START_FIX = "start_fix"
_PH_DOOR_FIX = "door_fix"
_PH_DOOR_TURN = "door_turn"
_PH_DOOR_LOOK = "door_look"
_PH_BACKOFF = "backoff"
_PH_DRIVE = "drive"
_PH_TURN = "turn"
_PH_VERIFY = "verify"


class Navigator:
    """The RobIAS navigation software, one cycle at a time.

    Parameters
    ----------
    world : World
        The known map (walls, cupboards, tables).
    waypoints : Waypoints
        A loaded ``interpoints.txt`` without errors.
    config : NavConfig, optional

    Notes
    -----
    Drive it one cycle at a time: ``nav.goto(5)`` (or ``nav.resume(True)``) is taken at the
    next ``nav.step(frame)``; every step returns the command for the robot, and the step that
    ends the navigation carries ``outcome``. The first frame's odometry is the start pose (a
    driver sets it from the world's ``position``, as Saphira does). ``robias_console.session``
    joins it to the simulator; ``core.tourguide`` wraps the blocking GoTo/Resume contract.
    """

    def __init__(self, world: World, waypoints: Waypoints, config: NavConfig | None = None):
        if not waypoints.ok:
            raise ValueError("the waypoint file has errors and cannot be loaded")
        self.world = world
        self.config = config or NavConfig()
        self._load(waypoints)
        self._since_fix_m = 0.0            # driven since the last localization fix (m)
        self.grid = LocalGrid(world)
        self.gradient = GradientPlanner()
        self.state = NavState.READY
        self._phase = _PH_NONE
        self._correction = IDENTITY        # estimate = correction ⊕ odometry
        self._odometry = IDENTITY
        self._started = False              # odometry initialised from the first frame
        self._localized_once = False
        self._pending: list[tuple[str, object]] = []
        self._events: list[Event] = []
        self._fix: LocalizationFix | None = None
        self._outcome: Outcome | None = None
        self._cycle = 0
        self._time = 0.0
        # the current GoTo
        self.target: int | None = None
        self._work_graph: nx.Graph = self.graph
        self.sequence: tuple[int, ...] = ()
        self.index = 0
        self.last_point: int | None = None
        self._fix_point: Point | None = None
        self._fix_requested_at = 0.0
        self._phase_since = 0.0
        self._occupied_since: float | None = None
        self._no_path_since: float | None = None
        self._progress_best = math.inf
        self._progress_since = 0.0
        self._bumps = 0
        self._passes = 0
        self._backoff_v = 0.0

    def _load(self, waypoints: Waypoints) -> None:
        self.waypoints = waypoints
        self.graph: nx.Graph = build_graph(waypoints)
        self.gaps: dict[tuple[int, int], DoorGap] = {}
        for e in waypoints.edges:
            if e.door is not None:
                gap = find_gap(self.world, e.door)
                if gap is not None:
                    self.gaps[(e.a, e.b)] = self.gaps[(e.b, e.a)] = gap
        self._unique_gaps = {(round(g.door.x, 3), round(g.door.y, 3)): g
                             for g in self.gaps.values()}
        self._doors_passed: set[tuple[float, float]] = set()

    def set_waypoints(self, waypoints: Waypoints) -> None:
        """Load another waypoint file while idle (Ready or Done); the pose estimate stays.

        Raises
        ------
        ValueError
            The file has errors, or a GoTo is running or waiting for Resume.
        """
        if not waypoints.ok:
            raise ValueError("the waypoint file has errors and cannot be loaded")
        if self.state not in (NavState.READY, NavState.DONE):
            raise ValueError(f"the navigator is busy ({self.state.value})")
        self._load(waypoints)
        self._work_graph = self.graph
        if self.last_point is not None and self.last_point not in waypoints.points:
            self.last_point = None
        if self._started and self.last_point is None:
            self.last_point = self._point_at(self.estimate, 0.5)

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

    # ------------------------------------------------------------------ estimate
    @property
    def estimate(self) -> Pose:
        return compose(self._correction, self._odometry)

    def _estimate_at(self, odometry: Pose) -> Pose:
        return compose(self._correction, odometry)

    def _apply_fix(self, corrected: Pose, odometry_at_scan: Pose, point: Point, method: str):
        before = self._estimate_at(odometry_at_scan)
        self._correction = compose(corrected, inverse(odometry_at_scan))
        self._fix = LocalizationFix(self._cycle, point.number, method, before, corrected)
        self._localized_once = True
        self._since_fix_m = 0.0
        if before.distance_to(corrected) > 0.03:
            self.grid.clear_sensors()  # what was seen before was placed with the old estimate
        self._event("fix", f"localized at {point.number} by {method}: corrected "
                    f"{before.distance_to(corrected):.3f} m, "
                    f"{math.degrees(abs(wrap_angle(corrected.theta - before.theta))):.1f} deg",
                    point=point.number, method=method)

    # ------------------------------------------------------------------ cycle
    def step(self, frame: SensorFrame) -> NavOutput:
        """Consume one sensor frame and answer with a command and what happened."""
        self._cycle = frame.cycle
        self._time = frame.time
        self._events = []
        self._fix = None
        self._outcome = None
        if not self._started:
            # The driver starts odometry in the map frame, at the start pose it was given (as
            # Saphira does with the world's `position`); the point there is the first one reached.
            self._odometry = frame.odometry
            self.last_point = self._point_at(frame.odometry, 0.5)
            self._started = True
        self._since_fix_m += frame.odometry.distance_to(self._odometry)
        self._odometry = frame.odometry
        for kind, arg in self._pending:
            self._command(kind, arg, frame)
        self._pending.clear()
        self.grid.update(frame, self._estimate_at)
        command = STOP
        if self.state in (NavState.READY, NavState.DONE, NavState.WAIT_RESUME):
            command = STOP
        elif not frame.laser_ok or frame.sonar is None:
            which = "laser" if not frame.laser_ok else "sonar"
            self._event("sensor", f"the {which} is not answering: stopped")
            self._fail(Reason.SENSOR_MISSING)
        else:
            command = self._run(frame)
        return NavOutput(
            command=command,
            state=self.state,
            estimate=self.estimate,
            target=self.target,
            waypoint=self.sequence[self.index] if self.sequence and
            self.index < len(self.sequence) else None,
            sequence=self.sequence,
            events=tuple(self._events),
            fix=self._fix,
            outcome=self._outcome,
        )

    # ------------------------------------------------------------------ commands
    def _command(self, kind: str, arg, frame: SensorFrame) -> None:
        if kind == "goto":
            station = int(arg)
            point = self.waypoints.points.get(station)
            if self.state not in (NavState.READY, NavState.DONE):
                self._event("refused", f"GoTo({station}) refused: navigation is running")
                return
            if point is None or not point.is_station:
                self._event("invalid", f"GoTo({station}): no such station in the waypoint file")
                self._outcome = Outcome.of(Reason.INVALID_TARGET, station)
                return
            self.target = station
            self._work_graph = self.graph
            self._bumps = 0
            self._event("goto", f"GoTo({station})", station=station)
            if not frame.laser_ok or frame.sonar is None:
                which = "laser" if not frame.laser_ok else "sonar"
                self._event("sensor", f"the {which} is missing: cannot start")
                self._fail(Reason.SENSOR_MISSING)
                return
            self._plan()
            if self.state is NavState.FOLLOWING and not self._localized_once and \
                    self.config.localization and self.last_point is not None:
                start = self.waypoints.points[self.last_point]
                if start.localization is not None:
                    self._request_fix(start)
                    self._set_phase(_PH_START_FIX)
        elif kind == "resume":
            if self.state is not NavState.WAIT_RESUME:
                self._event("refused", "Resume refused: not waiting for resume")
                return
            if arg:
                self._event("resume", "Resume(true): continuing")
                self._work_graph = self.graph
                self._bumps = 0
                self._plan()
            else:
                self._event("resume", "Resume(false): the tour ends here")
                self._finish(Reason.ABORTED)
        elif kind == "stop":
            if self.state in (NavState.READY, NavState.DONE):
                self._event("refused", "Stop refused: no navigation is running")
                return
            self._event("stop", f"Stop: the operator stopped the navigation in {self.state.value}")
            self._fix_point = None  # a localization asked for is not taken any more
            self._finish(Reason.STOPPED)

    def _plan(self) -> None:
        self.state = NavState.PLANNING
        start = self.last_point if self.last_point is not None else \
            self._nearest_point(self.estimate)
        try:
            route = plan_route(self._work_graph, start, self.target)
        except PlanError as exc:
            self._event("plan", f"no sequence of points to {self.target}: {exc}")
            self._fail(Reason.WAY_BLOCKED)
            return
        self._start_sequence(tuple(route.points))

    def _start_sequence(self, sequence: tuple[int, ...]) -> None:
        self.sequence = sequence
        self.index = 1 if len(sequence) > 1 else 0
        self.last_point = sequence[0]
        self._event("plan", "sequence " + " ".join(map(str, sequence)), sequence=list(sequence))
        self.state = NavState.FOLLOWING
        self._set_phase(_PH_NONE)
        self._reset_leg()
        if len(sequence) == 1:
            self._enter_correcting()
        elif self._is_door_edge(sequence[0], sequence[1]):
            self._enter_door_check()

    def _point_at(self, pose: Pose, radius: float) -> int | None:
        """The nearest point within ``radius`` (m) of ``pose``, or None."""
        if not self.waypoints.points:
            return None
        n = self._nearest_point(pose)
        p = self.waypoints.points[n]
        return n if math.hypot(p.x - pose.x, p.y - pose.y) <= radius else None

    def _nearest_point(self, pose: Pose) -> int:
        """The point nearest to ``pose`` (of equally near ones the lowest number)."""
        return min(self.waypoints.points.values(),
                   key=lambda p: (math.hypot(p.x - pose.x, p.y - pose.y), p.number)).number

    # ------------------------------------------------------------------ outcome
    def _fail(self, reason: Reason) -> None:
        self._outcome = Outcome.of(reason, self.target if self.target is not None else 0)
        self._event("error", f"ERROR: {reason.value} -- \"{self._outcome.message}\"",
                    reason=reason.value)
        self.state = NavState.WAIT_RESUME
        self._set_phase(_PH_NONE)

    def _finish(self, reason: Reason) -> None:
        self._outcome = Outcome.of(reason, self.target if self.target is not None else 0)
        if reason is Reason.REACHED:
            self._event("reached", f"OK: station {self.target} reached", station=self.target)
            self.last_point = self.target
        self.state = NavState.READY
        self._set_phase(_PH_NONE)
        self.sequence = ()
        self.index = 0

    def _event(self, kind: str, text: str, **data) -> None:
        self._events.append(Event(self._cycle, kind, text, data))

    def _set_phase(self, phase: str) -> None:
        self._phase = phase
        self._phase_since = self._time

    def _reset_leg(self) -> None:
        self._occupied_since = None
        self._no_path_since = None
        self._progress_best = math.inf
        self._progress_since = self._time

    # ------------------------------------------------------------------ running
    def _run(self, frame: SensorFrame) -> VelocityCommand:
        if self._fix_point is not None:
            self._try_fix(frame)
        if self._phase == _PH_START_FIX:
            if self._fix_point is None:
                if not self._localized_once and self.config.start_fix_required:
                    self._event("lost", "no localization at the start: the start pose is unknown")
                    self._fail(Reason.LOST)
                    return STOP
                self._set_phase(_PH_NONE)
            return STOP
        if self.state in (NavState.FOLLOWING, NavState.LOCALIZING):
            return self._follow(frame)
        if self.state is NavState.CORRECTING:
            return self._correct(frame)
        return STOP

    # localization --------------------------------------------------------
    def _request_fix(self, point: Point) -> None:
        if not self.config.localization or point.localization is None:
            return
        self._fix_point = point
        self._fix_requested_at = self._time
        self.state = NavState.LOCALIZING if self.state is NavState.FOLLOWING else self.state

    def _try_fix(self, frame: SensorFrame) -> None:
        point = self._fix_point
        scan = frame.laser
        if scan is None or scan.stamp <= self._fix_requested_at:
            if self._time - self._fix_requested_at > self.config.scan_wait_s:
                self._event("nofix", f"no laser scan to localize at {point.number}")
                self._end_fix()
            return
        estimate = self._estimate_at(scan.pose)
        result = localize(scan.ranges, estimate, point, self.waypoints.corners)
        if result is None:
            self._event("nofix", f"no {point.localization.kind.value.lower()} found at "
                        f"{point.number}: going on without a fix", point=point.number)
        else:
            corrected = result.pose
            dist = estimate.distance_to(corrected)
            dth = math.degrees(abs(wrap_angle(corrected.theta - estimate.theta)))
            if result.rejected or dist > self.config.fix_gate_m or \
                    dth > self.config.fix_gate_deg:
                self._event("badfix", f"localization at {point.number} rejected: it would "
                            f"correct {dist:.2f} m, {dth:.0f} deg", point=point.number)
            else:
                self._apply_fix(corrected, scan.pose, point, result.method)
        self._end_fix()

    def _end_fix(self) -> None:
        self._fix_point = None
        if self.state is NavState.LOCALIZING:
            self.state = NavState.FOLLOWING

    # following -----------------------------------------------------------
    def _goal(self) -> Point:
        return self.waypoints.points[self.sequence[self.index]]

    def _is_door_edge(self, a: int, b: int) -> bool:
        return self._work_graph.has_edge(a, b) and \
            self._work_graph.edges[a, b].get("door") is not None

    def _follow(self, frame: SensorFrame) -> VelocityCommand:
        cfg = self.config
        if self._phase in (_PH_DOOR_FIX, _PH_DOOR_TURN, _PH_DOOR_LOOK):
            return self._door_check(frame)
        if frame.laser is not None and self._fix_point is None and cfg.localization:
            self._passing_door_fix(frame)
            if self._since_fix_m >= cfg.relocalize_every_m:
                self._fix_on_the_way(frame)
        if self._phase == _PH_BACKOFF:
            if self._time - self._phase_since < cfg.backoff_s:
                return VelocityCommand(self._backoff_v, 0.0)
            self._set_phase(_PH_NONE)
        if frame.bumped:
            self._bumps += 1
            self.grid.mark_contact(self.estimate, frame.bumpers)
            self._progress_since = self._time  # trying around gets its own time
            self._event("bump", f"bumper contact ({self._bumps}): backing off",
                        bumpers=[i for i, b in enumerate(frame.bumpers) if b])
            if self._bumps >= cfg.bump_limit:
                return self._alternative(Situation.WAY_BLOCKED)
            self._set_phase(_PH_BACKOFF)
            front = any(frame.bumpers[:5])
            self._backoff_v = -cfg.backoff_speed if front else cfg.backoff_speed
            return VelocityCommand(self._backoff_v, 0.0)
        est = self.estimate
        goal = self._goal()
        final = self.index == len(self.sequence) - 1
        d = math.hypot(goal.x - est.x, goal.y - est.y)
        if final and d < cfg.approach_radius:
            self._enter_correcting()
            return STOP
        if not final and d < cfg.reach_radius:
            return self._reached_intermediate(goal)
        # occupied waypoint (clearance circle)
        if d < cfg.clearance_check_range and self.grid.occupied_near(
                goal.x, goal.y, cfg.clearance_radius, "sensor"):
            if self._occupied_since is None:
                self._occupied_since = self._time
            elif self._time - self._occupied_since >= cfg.occupied_for_s:
                self._event("occupied", f"point {goal.number} is occupied")
                return self._alternative(Situation.POINT_OCCUPIED, distance_to_target=d)
        else:
            self._occupied_since = None
        result = self.gradient.update(self.grid, est, (goal.x, goal.y))
        # way blocked: no path, or no progress
        if not result.path_exists:
            if self._no_path_since is None:
                self._no_path_since = self._time
            elif self._time - self._no_path_since >= cfg.no_path_s:
                self._event("blocked", f"no free path towards {goal.number}")
                return self._alternative(Situation.WAY_BLOCKED)
            return self._escape(result.window, est)
        self._no_path_since = None
        if d < self._progress_best - cfg.progress_min_m:
            self._progress_best = d
            self._progress_since = self._time
        elif self._time - self._progress_since > cfg.progress_window_s:
            self._event("blocked", f"no progress towards {goal.number}")
            return self._alternative(Situation.WAY_BLOCKED)
        return result.command

    def _escape(self, window, est: Pose) -> VelocityCommand:
        """No free path from here: when an obstacle is too close (someone stepped up to the
        robot), creep away from it so that the wavefront can find a way again."""
        cfg = self.config
        ii, jj = np.nonzero(window.occ)
        if ii.size == 0:
            return STOP
        cx = window.origin[0] + (ii + 0.5) * window.resolution
        cy = window.origin[1] + (jj + 0.5) * window.resolution
        d2 = (cx - est.x) ** 2 + (cy - est.y) ** 2
        k = int(np.argmin(d2))
        if d2[k] > cfg.escape_distance ** 2:
            return STOP
        bearing = wrap_angle(math.atan2(cy[k] - est.y, cx[k] - est.x) - est.theta)
        ahead = abs(bearing) < math.pi / 2
        # only if the other side is free for a while: look at the cells behind (or ahead)
        v = -cfg.escape_speed if ahead else cfg.escape_speed
        px, py = est.to_world(math.copysign(0.45, v), 0.0)
        i, j = window.cell_of(px, py)
        if not window.inside(i, j) or window.occ[i, j]:
            return STOP
        return VelocityCommand(v, 0.0)

    def _reached_intermediate(self, goal: Point) -> VelocityCommand:
        self._event("waypoint", f"point {goal.number} reached", point=goal.number)
        self.last_point = goal.number
        self.index += 1
        self._reset_leg()
        nxt = self.sequence[self.index]
        if self._is_door_edge(goal.number, nxt):
            self._enter_door_check()
            return STOP
        self._request_fix(goal)
        return self._follow_again()

    def _follow_again(self) -> VelocityCommand:
        est = self.estimate
        goal = self._goal()
        result = self.gradient.update(self.grid, est, (goal.x, goal.y))
        return result.command if result.path_exists else STOP

    # doors ---------------------------------------------------------------
    def _enter_door_check(self) -> None:
        point = self.waypoints.points[self.last_point]
        self._set_phase(_PH_DOOR_FIX)
        if self.config.localization and point.localization is not None:
            self._request_fix(point)
            self.state = NavState.LOCALIZING
        self._event("door", f"door ahead between {self.last_point} and "
                    f"{self.sequence[self.index]}: checking it")

    def _door_check(self, frame: SensorFrame) -> VelocityCommand:
        if self._phase == _PH_DOOR_FIX:
            if self._fix_point is not None:
                return STOP
            self._set_phase(_PH_DOOR_TURN)
        a, b = self.last_point, self.sequence[self.index]
        gap = self.gaps.get((a, b))
        est = self.estimate
        if self._phase == _PH_DOOR_TURN:
            if gap is None:
                self._set_phase(_PH_NONE)
                return STOP
            cx, cy = gap.door.x, gap.door.y
            err = wrap_angle(math.atan2(cy - est.y, cx - est.x) - est.theta)
            if abs(err) > math.radians(4.0):
                return self._turn_command(err)
            self._set_phase(_PH_DOOR_LOOK)
            return STOP
        # _PH_DOOR_LOOK: a scan taken after the turn decides
        scan = frame.laser
        if scan is None or scan.stamp <= self._phase_since + 1e-9:
            if self._time - self._phase_since > self.config.scan_wait_s:
                self._event("door", "no laser scan of the door: going on")
                self._set_phase(_PH_NONE)
            return STOP
        at_scan = self._estimate_at(scan.pose)
        opening = measure_opening(scan.ranges, at_scan, gap)
        self._set_phase(_PH_NONE)
        if opening is not None:
            self._event("dooropen", f"the door between {a} and {b} is open "
                        f"({opening.width:.2f} m wide)")
            if self.config.localization and abs(opening.offset) <= self.config.door_fix_gate_m:
                # the opening fixes the coordinate along the wall (thesis: "the expected opening")
                self._apply_fix(_shifted_along(at_scan, gap, opening.offset), scan.pose,
                                self.waypoints.points[a], "door")
            return STOP
        fraction = door_blocked_fraction(scan.ranges, at_scan, gap)
        if fraction is not None and fraction >= self.config.door_blocked_fraction:
            self._event("doorclosed", f"the door between {a} and {b} is closed",
                        door=[gap.door.x, gap.door.y])
            return self._alternative(Situation.DOOR_CLOSED)
        self._event("dooropen", f"the door between {a} and {b} looks open")
        return STOP

    def _fix_on_the_way(self, frame: SensorFrame) -> None:
        """Localize between waypoints with whatever the map offers in view (corner, corridor or
        wall) once the robot has driven ``relocalize_every_m`` since the last fix: detours and
        long legs must not let the estimate drift."""
        scan = frame.laser
        at_scan = self._estimate_at(scan.pose)
        result = localize_any(scan.ranges, at_scan, self.waypoints.corners, self.world)
        self._since_fix_m = 0.0  # tried: wait another stretch whatever came of it
        if result is None or result.rejected:
            return
        point = self.waypoints.points[self.last_point]
        self._apply_fix(result.pose, scan.pose, point, result.method)

    def _passing_door_fix(self, frame: SensorFrame) -> None:
        """Fix the coordinate along a wall from a door opening seen ahead while driving by.

        A door gap in a corridor wall is the one feature that fixes the position along the
        corridor; it is taken once as the robot approaches it (1..2.5 m ahead, 0.5..2 m aside).
        """
        scan = frame.laser
        at_scan = self._estimate_at(scan.pose)
        for key, gap in self._unique_gaps.items():
            door = gap.door
            horizontal = door.orientation is Orientation.HORIZONTAL
            along = (door.x - at_scan.x) if horizontal else (door.y - at_scan.y)
            across = abs(door.y - at_scan.y) if horizontal else abs(door.x - at_scan.x)
            heading = math.cos(at_scan.theta) if horizontal else math.sin(at_scan.theta)
            if key in self._doors_passed:
                if abs(along) > 5.0:
                    self._doors_passed.discard(key)
                continue
            if not (1.0 <= abs(along) <= 2.5 and 0.5 <= across <= 2.0 and
                    along * heading > 0.0 and abs(heading) > 0.9):
                continue
            # heading errors shift far wall points along the wall: fix heading first
            method = "door"
            first = localize_any(scan.ranges, at_scan, self.waypoints.corners, self.world)
            if first is not None and not first.rejected and \
                    first.method != "corner":
                at_scan, method = first.pose, f"{first.method}+door"
            opening = measure_opening(scan.ranges, at_scan, gap, width_tol=0.15)
            if opening is None or abs(opening.offset) > self.config.door_fix_gate_m:
                continue
            self._doors_passed.add(key)
            point = self.waypoints.points[self.last_point]
            self._apply_fix(_shifted_along(at_scan, gap, opening.offset), scan.pose, point,
                            method)
            return

    def _turn_command(self, err: float) -> VelocityCommand:
        w = max(-self.config.turn_speed, min(self.config.turn_speed, 2.0 * err))
        if abs(w) < 0.1:
            w = math.copysign(0.1, err)
        return VelocityCommand(0.0, w)

    # alternatives --------------------------------------------------------
    def _alternative(self, situation: Situation, distance_to_target: float = math.inf
                     ) -> VelocityCommand:
        self.state = NavState.ALTERNATIVE
        decision: Decision = find_alternative(self._work_graph, situation, self.sequence,
                                              self.index, distance_to_target=distance_to_target)
        self._event("alternative", f"{situation.value}: rule {decision.rule}")
        self._work_graph = decision.graph
        if decision.reached:
            self._finish(Reason.REACHED)
        elif decision.error is not None:
            self._fail(decision.error)
        elif decision.skip_to is not None:
            self.index = decision.skip_to
            self.state = NavState.FOLLOWING
            self._set_phase(_PH_NONE)
            self._reset_leg()
        else:
            self._start_sequence(decision.sequence)
        return STOP

    # final approach --------------------------------------------------------
    def _enter_correcting(self) -> None:
        self.state = NavState.CORRECTING
        self._passes = 0
        self._set_phase(_PH_DRIVE)
        self._request_fix(self._goal())

    def _correct(self, frame: SensorFrame) -> VelocityCommand:
        cfg = self.config
        goal = self._goal()
        est = self.estimate
        if self._fix_point is not None and self._phase != _PH_VERIFY:
            return STOP
        if self._phase == _PH_DRIVE:
            dx, dy = goal.x - est.x, goal.y - est.y
            d = math.hypot(dx, dy)
            if d <= cfg.target_tolerance or self._time - self._phase_since > cfg.approach_max_s:
                self._set_phase(_PH_TURN)
                return STOP
            if frame.bumped:
                self._event("bump", "bumper contact at the station")
                self._fail(Reason.TARGET_BLOCKED)
                return STOP
            # drive forwards or backwards, whichever needs the smaller turn
            err = wrap_angle(math.atan2(dy, dx) - est.theta)
            sign = 1.0
            if abs(err) > math.pi / 2:
                err, sign = wrap_angle(err - math.pi), -1.0
            if abs(err) > math.radians(25):
                return self._turn_command(err)
            v = sign * min(cfg.approach_speed, max(0.8 * d, 0.03))
            w = max(-cfg.turn_speed, min(cfg.turn_speed, 1.5 * err)) if d > 0.08 else 0.0
            return VelocityCommand(v, w)
        if self._phase == _PH_TURN:
            err = wrap_angle(goal.final_angle - est.theta)
            if abs(err) > math.radians(cfg.heading_tolerance_deg):
                return self._turn_command(err)
            self._passes += 1
            if self.config.localization and goal.localization is not None and \
                    self._passes <= cfg.final_passes:
                self._set_phase(_PH_VERIFY)
                self._fix_point = goal
                self._fix_requested_at = self._time
                return STOP
            self._finish(Reason.REACHED)
            return STOP
        if self._phase == _PH_VERIFY:
            if self._fix_point is not None:
                return STOP
            fix = self._fix
            moved = fix is not None and (
                fix.correction_m > cfg.target_tolerance
                or abs(wrap_angle(fix.after.theta - fix.before.theta))
                > math.radians(cfg.heading_tolerance_deg))
            if moved and self._passes < cfg.final_passes:
                self._set_phase(_PH_DRIVE)
                return STOP
            self._finish(Reason.REACHED)
            return STOP
        return STOP
