"""The navigator's parameters (:class:`NavConfig`), in SI units; they travel in recordings.

>>> NavConfig.from_dict({"reach_radius": 0.7, "unknown": 1}).reach_radius
0.7
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from core.robot import CLEARANCE_RADIUS, REACH_RADIUS


@dataclass(frozen=True)
class NavConfig:
    """Parameters of the navigator (SI units). ``to_dict``/``from_dict`` travel in recordings."""

    reach_radius: float = REACH_RADIUS          # cyan circle: an intermediate point is reached
    clearance_radius: float = CLEARANCE_RADIUS  # magenta circle: the point is occupied if this is
    clearance_check_range: float = 2.5   # check occupation when the robot is this close
    occupied_for_s: float = 2.0          # ... and it stays occupied this long
    approach_radius: float = 0.5         # switch to the exact final approach
    target_tolerance: float = 0.03
    heading_tolerance_deg: float = 1.5
    approach_speed: float = 0.15
    approach_max_s: float = 40.0         # give the exact approach this long, then turn
    turn_speed: float = 0.8              # rad/s
    final_passes: int = 5                # passes at a station, then "not at the station"
    verify_tries: int = 3                # scans tried for the fix that verifies the station
    no_path_s: float = 6.0
    progress_window_s: float = 25.0
    progress_min_m: float = 0.3
    leg_limit_s: float = 300.0           # a leg between two points taking longer (s, its waits
                                         # included) makes no progress: rule c
    bump_limit: int = 3
    backoff_s: float = 1.2
    backoff_speed: float = 0.15
    localization: bool = True
    fix_gate_m: float = 0.6
    fix_gate_deg: float = 20.0
    start_fix_required: bool = True
    door_blocked_fraction: float = 0.5
    doorway_wait_s: float = 10.0         # something in a doorway (no leaf): wait this long (s)
    escape_distance: float = 0.45        # creep away from an obstacle this close ...
    escape_speed: float = 0.08           # ... at this speed, when no path is left
    relocalize_every_m: float = 1.5      # localize on the way after this much driving
    relocalize_every_deg: float = 90.0   # ... or this much turning (odometry errs in turns too)
    # the estimate's uncertainty (core.uncertainty), which gates every fix; the odometry error
    # model is the worst odometry to cope with (the campaign's is 3 % and 1.5 deg/m at most)
    odometry_scale_error: float = 0.05   # the odometry error model: distance and turn error
    odometry_drift_deg_per_m: float = 2.5    # ... and heading drift per metre driven
    start_uncertainty_m: float = 0.3     # the start pose is known to this in x and y ...
    start_uncertainty_deg: float = 10.0  # ... and to this in heading
    fix_accuracy_m: float = 0.03         # a fix knows the components it fixes to this ...
    fix_accuracy_deg: float = 1.0
    fix_tolerance_m: float = 0.10        # a fix may err this much beyond the uncertainty
    fix_tolerance_deg: float = 2.0
    scan_wait_s: float = 1.0             # give up waiting for a usable scan after this
    # passers-by (core/movers.py): what came where the laser saw nothing a moment before
    passerby_wait_s: float = 20.0        # wait for them this long per leg before rules a, c, d
    passerby_clear_s: float = 1.0        # ... until the way has been clear this long
    passerby_patience_s: float = 120.0   # stand for people crossing the way this long in all per
                                         # leg between two points (s), then rule c
    # an occupied door point (core/displacement.py) is aimed past on its door's axis ...
    displace_max_m: float = 1.2          # ... at most this far (m) from the declared point ...
    displace_door_min_m: float = 0.6     # ... and this far (m) from the door centre (the reach
                                         # circle: the robot is through the door when it is in it)
    displace_door_front_m: float = 0.4   # ... or this far, in sight (right in front of the
                                         # door, the robot's circle clear of the wall)
    displace_tries: int = 3              # displacements per leg at most; at once unless ...
    mover_cells: int = 3                 # ... this many mover cells near the point (someone came)
    displace_look_s: float = 30.0        # a position on the axis out of sight (beyond the box on
                                         # the point): go and look, give it up after this (s)
    door_wait_s: float = 60.0            # what blocks the way to a door (no such position): wait
                                         # this long per leg for it (s), then rule a
    axis_look_s: float = 1.0             # ... looking again for a free position every this (s)
    target_wait_s: float = 60.0          # someone who came (mover cells) on the target or beside
                                         # the robot: wait this long per leg (s), then rule d
    contact_recent_s: float = 3.0        # at a contact: cells something came into this recently
                                         # (s) near the robot tell someone is there
    passerby_near: float = 0.6           # a passer-by this close (m) to the robot or to the
                                         # occupied point's circle is the trouble
    passerby_recent_s: float = 2.0       # slow down for what moved within this (s) ...
    passerby_slow_gap: float = 1.5       # ... closer than this (m) ahead of the robot's edge
    passerby_stop_gap: float = 0.45      # ... and stand closer than this (m)
    passerby_lane: float = 0.35          # ahead: within the robot's radius + this (m) of its line
    passerby_motion_s: float = 1.0       # a mover's velocity: from what came within this (s) ...
    passerby_horizon_s: float = 2.0      # ... give way if it crosses the lane ahead within this (s)
    passerby_decel: float = 0.5          # beside someone standing: stop at this (m/s^2) ...
    passerby_walk_speed: float = 0.8     # ... before they could walk (m/s) into the robot ...
    passerby_latency_s: float = 0.2      # ... less this long to tell they walk (s) ...
    passerby_creep: float = 0.06         # ... but not slower than this (m/s)
    # near someone walking (core/movers.py walker_speed): be all but stopped by the time
    walker_watch: bool = True            # off: the speed as it was before it (tests compare)
    walker_speed: float = 1.0            # ... they could walk (m/s) into the robot, whichever
                                         # way they turn, braking at passerby_decel after ...
    walker_latency_s: float = 0.3        # ... this long (s: the scan, the command, the cycle
                                         # before a contact, whose speed tells who made it) ...
    walker_harmless: float = 0.015       # ... down to this (m/s) towards the bumper on their
                                         # side (more beside: 0.0485 m/s at 72 deg)
    # what comes at the robot in its lane (core/oncoming.py): stop before it is nearer than
    oncoming_margin: float = 0.15        # ... this (m) to the robot's edge, braking at
                                         # passerby_decel after ...
    oncoming_latency_s: float = 0.3      # ... this long (s: the scan's age and the command's)
    oncoming_reach: float = 4.0          # returns this far ahead (m) and nearer count
    # driving forward (core/forwardguard.py): the robot's circle swept along the commanded arc
    forward_guard: bool = True           # off: the planner's command as it is (tests compare)
    guard_margin: float = 0.02           # stops this far (m) from the laser's returns ...
    guard_latency_s: float = 0.1         # ... going on this long (s: one cycle) before braking
                                         # at passerby_decel

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> NavConfig:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})
