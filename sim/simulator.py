"""The simulator: a PeopleBot on the floor of a world model, under a scenario, in 100 ms steps.

``Simulator.step(command)`` advances the physics by one cycle and returns what the robot
reports (:class:`core.frames.SensorFrame`): odometry, a laser scan when one is due, the
sonar ring, the bumpers and the simulated time. What really happened (true pose, contacts,
doors, obstacles, people) is in :meth:`Simulator.truth` (a :class:`core.truth.Truth`), for
tests, the recording and the console only.

Randomness comes from ``numpy.random.Generator`` streams derived from ``seed`` (one each
for the odometry, the laser and the sonar); nothing reads the wall clock. The same world,
waypoints, scenario, seed and commands give bit-identical frames.

Examples
--------
>>> from pathlib import Path
>>> from core.world import parse_world
>>> from core.interpoints import Waypoints
>>> from core.frames import VelocityCommand
>>> w = parse_world("width 10000\\nheight 10000\\n0 0 10000 0\\nposition 5000 5000 0")
>>> sim = Simulator(w, Waypoints(), Scenario.default(), seed=1)
>>> frame = sim.step(VelocityCommand(0.4, 0.0))
>>> frame.cycle, round(frame.time, 3), frame.sonar.shape
(0, 0.1, (16,))
"""

from __future__ import annotations

import numpy as np
import pymunk

from core.doors import find_door_gap
from core.frames import CYCLE_S, LaserScan, SensorFrame, VelocityCommand
from core.geometry import Pose, wrap_angle
from core.interpoints import Waypoints
from core.robot import ROBOT_RADIUS
from core.truth import TrueObstacle, Truth
from core.world import World
from sim.contents import (
    DOOR_CLEARANCE,
    DoorState,
    Obstacle,
    Person,
    SensorGeometry,
    add_walls,
    box_shape,
    door_orientations,
    obstacle_shape,
    sensor_geometry,
)
from sim.odometry import Odometry, motion_between
from sim.raycast import SegmentGrid
from sim.robot import COLLISION_DOOR, SUBSTEPS, Robot
from sim.scenario import (
    SENSORS,
    SONAR_ROWS,
    ObstacleSpec,
    PersonSpec,
    Scenario,
    ScenarioError,
    same_door,
)
from sim.sensors import Laser, Sonar, sense, sense_geometry


def start_pose(scenario: Scenario, waypoints: Waypoints, world: World) -> Pose:
    """The nominal start pose: the scenario's point (its x, y and final angle) or pose.

    Point 1 falls back to the world's ``position`` when the waypoints have no point 1.
    """
    st = scenario.start
    if isinstance(st, Pose):
        return st
    p = waypoints.points.get(st)
    if p is not None:
        return Pose(p.x, p.y, wrap_angle(p.final_angle))
    if st == 1 and world.start is not None:
        return world.start
    raise ScenarioError(f"{scenario.source or scenario.name}: `start`: point {st} is not in the "
                        "waypoints and the world has no `position`")


class Simulator:
    """The simulated robot and floor.

    Parameters
    ----------
    world : World
        The map; every segment is solid, sensors see it by its visibility masks.
    waypoints : Waypoints
        For the door centres (DOOR edges) and the start point.
    scenario : Scenario
        Doors, obstacles, people, faults, error models, start.
    seed : int
        Seed of all randomness.

    Raises
    ------
    ScenarioError
        When a door of the scenario has no gap in the world, or the start is unknown.
    """

    def __init__(self, world: World, waypoints: Waypoints, scenario: Scenario | None = None,
                 seed: int = 0):
        scenario = scenario if scenario is not None else Scenario.default()
        self.world = world
        self.waypoints = waypoints
        self.scenario = scenario
        self.seed = int(seed)
        ss = np.random.SeedSequence(self.seed)
        self._rng_odo, self._rng_laser, self._rng_sonar = (np.random.default_rng(s)
                                                            for s in ss.spawn(3))
        self.cycle = 0
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.collision_slop = 0.0005
        self.space.iterations = 15
        add_walls(self.space, world)

        nominal = start_pose(scenario, waypoints, world)
        dx, dy, dth = scenario.start_offset
        true_start = Pose(nominal.x + dx, nominal.y + dy, wrap_angle(nominal.theta + dth))
        self.robot = Robot(self.space, true_start)
        self.odometry = Odometry(nominal, scenario.odometry, self._rng_odo)

        self._door_orient = door_orientations(waypoints)
        self.doors: dict[tuple[float, float], DoorState] = {}
        self._door_errors: dict[tuple[float, float], ValueError] = {}
        for centre, orient in self._door_orient.items():
            try:
                self.doors[centre] = DoorState(centre, find_door_gap(world, centre, orient))
            except ValueError as e:  # no gap there: an error once a scenario uses the door
                self._door_errors[centre] = e
        self._pending_close: set[tuple[float, float]] = set()
        self._events = sorted(scenario.doors, key=lambda e: e.at_time)
        for ev in self._events:
            self._door(ev.at)  # every door the scenario names must exist now
        self._next_event = 0
        self._apply_events(0.0)

        self.obstacles: dict[int, Obstacle] = {}
        self._next_id = 1
        for spec in scenario.obstacles:
            self.add_obstacle(spec)
        self.people = [Person(p, self.space) for p in scenario.people]

        laser_grid = SegmentGrid(world.segments[world.laser_visible], world.width, world.height)
        sonar_grid = SegmentGrid(world.segments[world.sonar_visible], world.width, world.height)
        self.laser = Laser(laser_grid, scenario.sensors)
        self.sonar = Sonar(sonar_grid, scenario.sensors)
        self._laser_every = max(1, round(scenario.sensors.laser_period / CYCLE_S))
        self._static_geom: SensorGeometry | None = None
        self._sense_static: tuple | None = None
        self._truth_parts: tuple | None = None
        self._last_odom = self.odometry.pose

    # ------------------------------------------------------------------ doors and obstacles

    def _door(self, at: tuple[float, float]) -> DoorState:
        for centre, door in self.doors.items():
            if same_door(centre, at):
                return door
        for centre, err in self._door_errors.items():
            if same_door(centre, at):
                raise ScenarioError(f"{self.scenario.source or self.scenario.name}: {err}")
        known = ", ".join(f"[{c[0] * 1000:.0f}, {c[1] * 1000:.0f}]" for c in self.doors) or "none"
        raise ScenarioError(f"no DOOR edge has its centre at [{at[0] * 1000:.0f}, "
                            f"{at[1] * 1000:.0f}] mm; expected one of {known}")

    def set_door(self, at: tuple[float, float], open: bool) -> None:
        """Open or close the door whose DOOR centre is ``at`` (m), effective for the next step.

        A door never closes onto the robot, nor just in front of it: while the robot's body is
        within ``sim.contents.DOOR_CLEARANCE`` of the gap's box the closing waits (the door
        stays open in :meth:`truth`) and happens as soon as the robot is that clear -- behind
        it, once it has driven through.

        Raises
        ------
        ScenarioError
            When no DOOR edge has that centre.
        """
        door = self._door(at)
        self._pending_close.discard(door.centre)
        if door.open == bool(open):
            return
        if open:
            self.space.remove(door.shape)
            door.shape = None
        elif self._robot_in(door.box):
            self._pending_close.add(door.centre)  # never onto, nor just before, the robot
            return
        else:
            door.shape = box_shape(self.space, door.box, COLLISION_DOOR)
        door.open = bool(open)
        self._static_geom = None

    def _robot_in(self, box: tuple[float, float, float, float]) -> bool:
        """Whether the robot's body is within ``DOOR_CLEARANCE`` of ``box`` (m)."""
        p = self.robot.pose
        x1, y1, x2, y2 = box
        dx = max(x1 - p.x, 0.0, p.x - x2)
        dy = max(y1 - p.y, 0.0, p.y - y2)
        return dx * dx + dy * dy < (ROBOT_RADIUS + DOOR_CLEARANCE) ** 2

    def _apply_events(self, now: float) -> None:
        for centre in sorted(self._pending_close):
            self.set_door(centre, False)
        while (self._next_event < len(self._events)
               and self._events[self._next_event].at_time <= now + 1e-9):
            ev = self._events[self._next_event]
            self.set_door(ev.at, ev.open)
            self._next_event += 1

    def add_obstacle(self, spec: ObstacleSpec | None = None, *,
                     box: tuple[float, float, float, float] | None = None,
                     circle: tuple[float, float, float] | None = None,
                     visible_to: tuple[str, ...] = SENSORS,
                     sonar_rows: tuple[str, ...] = SONAR_ROWS, name: str = "") -> int:
        """Place a solid obstacle now; returns its id (for :meth:`remove_obstacle`).

        Give an :class:`~sim.scenario.ObstacleSpec`, or exactly one of ``box`` (x1, y1, x2, y2)
        and ``circle`` (x, y, r), in metres. ``visible_to`` names the sensors that see it
        ("laser", "sonar"); ``sonar_rows`` the sonar rows ("low", "high"). For example
        ``sim.add_obstacle(circle=(9.0, 9.6, 0.3), visible_to=("laser",))`` places a post only
        the laser sees.
        """
        if spec is None:
            if (box is None) == (circle is None):
                raise ValueError("add_obstacle: give exactly one of box=(x1, y1, x2, y2) or "
                                 "circle=(x, y, r), in metres")
            if any(v not in SENSORS for v in visible_to):
                raise ValueError(f"add_obstacle: visible_to takes {SENSORS}, got {visible_to}")
            if any(v not in SONAR_ROWS for v in sonar_rows):
                raise ValueError(f"add_obstacle: sonar_rows takes {SONAR_ROWS}, got {sonar_rows}")
            if box is not None:
                x1, y1, x2, y2 = (float(v) for v in box)
                if x1 == x2 or y1 == y2:
                    raise ValueError("add_obstacle: a box needs a non-zero width and height")
                spec = ObstacleSpec("box", (min(x1, x2), min(y1, y2), max(x1, x2), max(y1, y2)),
                                    "laser" in visible_to, "sonar" in visible_to,
                                    frozenset(sonar_rows), name)
            else:
                x, y, r = (float(v) for v in circle)  # type: ignore[union-attr]
                if r <= 0:
                    raise ValueError("add_obstacle: a circle needs a positive radius")
                spec = ObstacleSpec("circle", (x, y, r), "laser" in visible_to,
                                    "sonar" in visible_to, frozenset(sonar_rows), name)
        oid = self._next_id
        self._next_id += 1
        self.obstacles[oid] = Obstacle(oid, spec, obstacle_shape(self.space, spec))
        self._static_geom = None
        return oid

    def remove_obstacle(self, oid: int) -> None:
        """Remove the obstacle with id ``oid``; ``KeyError`` if there is none."""
        ob = self.obstacles.pop(oid)
        self.space.remove(ob.shape)
        self._static_geom = None

    def add_person(self, spec: PersonSpec) -> None:
        """Let one more person walk, from the current time on its path's first point."""
        self.people.append(Person(spec, self.space))

    # ------------------------------------------------------------------ stepping

    @property
    def time(self) -> float:
        """Simulated time (s) reached so far."""
        return self.cycle * CYCLE_S

    def _geometry(self) -> SensorGeometry:
        if self._static_geom is None:
            self._static_geom = sensor_geometry(list(self.doors.values()),
                                                list(self.obstacles.values()))
        g = self._static_geom
        if not self.people:
            return g
        pc = np.array([(*p.position, p.spec.radius) for p in self.people], dtype=float)
        return SensorGeometry(g.segments, {k: (np.vstack([v, pc]) if len(v) else pc)
                                           for k, v in g.circles.items()},
                              g.rows_same)  # people: seen by both rows alike

    def _sense_geometry(self) -> tuple:
        """:func:`sim.sensors.sense_geometry` of :meth:`_geometry`, the static part kept."""
        if self._static_geom is None:
            self._static_geom = sensor_geometry(list(self.doors.values()),
                                                list(self.obstacles.values()))
        g = self._static_geom
        if self._sense_static is None or self._sense_static[0] is not g:
            self._sense_static = (g, sense_geometry(g))
        kg = self._sense_static[1]
        if not self.people:
            return kg
        pc = np.array([(*p.position, p.spec.radius) for p in self.people], dtype=float)
        l_seg, l_circ, lo_seg, lo_circ, hi_seg, hi_circ, split = kg
        # people: seen by both rows alike, after the static circles (as _geometry stacks them)
        return (l_seg, np.vstack([l_circ, pc]) if len(l_circ) else pc, lo_seg,
                np.vstack([lo_circ, pc]) if len(lo_circ) else pc, hi_seg,
                np.vstack([hi_circ, pc]) if len(hi_circ) else pc, split)

    def step(self, command: VelocityCommand) -> SensorFrame:
        """Advance one 100 ms cycle under ``command`` and return the robot's report."""
        cycle = self.cycle
        t0 = cycle * CYCLE_S
        if self._pending_close or self._next_event < len(self._events):
            self._apply_events(t0)
        robot = self.robot
        x0, y0, th0 = robot.xyt()
        robot.command(float(command.v), float(command.w))
        people = self.people
        for p in people:
            p.plan(t0, CYCLE_S, (x0, y0))
        robot.advance(CYCLE_S / SUBSTEPS, SUBSTEPS)
        for p in people:
            p.commit()
        x, y, th = robot.xyt()
        ds, dth = motion_between(x0, y0, th0, x, y, th)
        odometry = self.odometry
        odom = odometry.update(ds, dth)
        ds_o, dth_o = odometry.last_motion
        self._last_odom = odom

        self.cycle = cycle + 1
        t1 = self.cycle * CYCLE_S
        faults = self.scenario.faults
        laser_ok = faults.laser_off_at is None or t1 < faults.laser_off_at - 1e-9
        sonar_ok = faults.sonar_off_at is None or t1 < faults.sonar_off_at - 1e-9
        scan = sonar = None
        laser_due = laser_ok and cycle % self._laser_every == 0
        if laser_due or sonar_ok:
            ranges, sonar = sense(self.laser, self.sonar, x, y, th, self._sense_geometry(),
                                  self._rng_laser if laser_due else None,
                                  self._rng_sonar if sonar_ok else None)
            if ranges is not None:
                ranges.setflags(write=False)
                scan = LaserScan(ranges=ranges, stamp=t1, pose=odom)
            if sonar is not None:
                sonar.setflags(write=False)
        return SensorFrame(cycle=cycle, time=t1, odometry=odom,
                           velocity=(ds_o / CYCLE_S, dth_o / CYCLE_S), laser=scan,
                           laser_ok=laser_ok, sonar=sonar, bumpers=tuple(robot.bumpers))

    def truth(self) -> Truth:
        """Ground truth now: true pose, contacts, doors, obstacles, people.

        The doors' and obstacles' parts are built again only after they changed (read them,
        do not change them: successive truths may share them).
        """
        if self._static_geom is None:
            self._geometry()
        parts = self._truth_parts
        if parts is None or parts[0] is not self._static_geom:
            parts = self._truth_parts = (
                self._static_geom,
                {c: d.open for c, d in self.doors.items()},
                {c: d.box for c, d in self.doors.items()},
                tuple(TrueObstacle(o.id, o.kind, o.geometry, o.spec.laser, o.spec.sonar,
                                   o.spec.name) for o in self.obstacles.values()))
        return Truth(
            time=self.time,
            pose=self.robot.pose,
            bumpers=tuple(self.robot.bumpers),
            contacts=self.robot.contacts,
            doors=parts[1],
            door_boxes=parts[2],
            obstacles=parts[3],
            people=tuple((*p.position, p.spec.radius) for p in self.people),
            odometry=self._last_odom,
        )
