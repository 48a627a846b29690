"""Headless runs: one GoTo leg or a tour of legs, with the figures a test or operator wants."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

from core import tourguide
from core.contacts import toward_speed
from core.events import Reason, Result
from core.frames import CYCLE_S
from core.geometry import wrap_angle
from robias_console.record import CycleRecord
from robias_console.session import Session


@dataclass
class LegStats:
    """Figures gathered cycle by cycle while a leg runs (a session listener)."""

    path_length_m: float = 0.0
    bumper_contacts: int = 0
    forward_contacts: int = 0
    """Of ``bumper_contacts``, those begun on a front bumper while the robot drove forward
    (the command in force, or the speed measured the cycle before the contact: the cycle of
    the contact measures the push of whoever walked into the robot too): the robot drove
    into something. The others are someone walking into a robot that stood, turned or
    backed away."""
    fixes: list[float] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    planned_length_m: float | None = None
    max_estimate_error_m: float = 0.0
    _last_xy: tuple[float, float] | None = None
    _bumped: bool = False
    _last_v: float = 0.0
    _last_measured: float = 0.0

    def __call__(self, rec: CycleRecord, session: Session) -> None:
        # a real robot has no truth: the path is then the odometry's, the estimate error unknown
        p = rec.truth.pose if rec.truth is not None else rec.frame.odometry
        if self._last_xy is not None:
            self.path_length_m += math.hypot(p.x - self._last_xy[0], p.y - self._last_xy[1])
        self._last_xy = (p.x, p.y)
        bumped = any(rec.frame.bumpers)
        if bumped and not self._bumped:
            self.bumper_contacts += 1
            if driving_into(rec.frame.bumpers, self._last_v, self._last_measured):
                self.forward_contacts += 1
        self._bumped = bumped
        self._last_v = rec.output.command.v
        self._last_measured = rec.frame.velocity[0]
        est = rec.output.estimate
        if rec.truth is None:
            self.max_estimate_error_m = float("nan")
        elif not math.isnan(self.max_estimate_error_m):
            self.max_estimate_error_m = max(self.max_estimate_error_m,
                                            math.hypot(est.x - p.x, est.y - p.y))
        if rec.output.fix is not None:
            self.fixes.append(rec.output.fix.correction_m)
        for e in rec.output.events:
            self.events.append({"cycle": e.cycle, "kind": e.kind, "text": e.text})
            if e.kind == "plan" and self.planned_length_m is None and "sequence" in e.data:
                self.planned_length_m = sequence_length(session, e.data["sequence"])


FORWARD_V = 0.02
"""Speed (m/s) towards a contact above which the robot counts as driving into it."""


def driving_into(bumpers: tuple[bool, ...], commanded_v: float, measured_v: float) -> bool:
    """Whether a contact on ``bumpers`` was the robot driving into something: a front bumper
    (0..4, at +72 .. -72 deg) pressed while the robot's forward speed -- the command in force
    or the measured one (m/s), the larger -- carried it towards that bumper's side faster
    than ``FORWARD_V``. Someone walking into a robot that stood, turned on the spot, backed
    away or was all but stopped is no contact driven into.

    >>> front, side = (False, False, True) + (False,) * 7, (True,) + (False,) * 9
    >>> driving_into(front, 0.0, 0.0), driving_into(front, 0.3, 0.0), driving_into(side, 0.0, 0.04)
    (False, True, False)
    """
    front = tuple(bumpers[:5]) + (False,) * (len(bumpers) - 5)
    return toward_speed(front, max(commanded_v, measured_v)) > FORWARD_V


def sequence_length(session: Session, sequence: list[int]) -> float:
    pts = session.waypoints.points
    return sum(math.hypot(pts[b].x - pts[a].x, pts[b].y - pts[a].y)
               for a, b in zip(sequence[:-1], sequence[1:], strict=True))


@dataclass
class LegResult:
    """The JSON object of ``robias goto --json`` (one per leg for ``robias tour``)."""

    outcome: str
    reason: str
    station: int
    message: str
    sim_time_s: float
    wall_time_s: float
    final_error_m: float
    final_heading_error_deg: float
    bumper_contacts: int
    path_length_m: float
    planned_length_m: float
    max_estimate_error_m: float
    localizations: dict
    resumes: int
    events: list[dict]
    truth: bool = True
    """False against a real robot: no true pose, so no final or estimate error."""
    forward_contacts: int = 0
    """Bumper contacts begun while the robot drove forward (see :func:`driving_into`)."""

    @property
    def ok(self) -> bool:
        return self.outcome == Result.OK.value

    def to_dict(self) -> dict:
        return asdict(self)


ABORT_CYCLES = 50
"""Cycles allowed, beyond ``max_time_s``, for the Resume(false) that ends a failed leg."""


def run_leg(session: Session, station: int, *, max_time_s: float = 900.0,
            on_error: str = "stop", resume_after_s: float = 30.0, max_resumes: int = 3,
            on_cycle: Callable[[CycleRecord], None] | None = None) -> LegResult:
    """GoTo(station) on ``session`` until it ends; with ``on_error="resume"`` an ERROR is
    answered, after ``resume_after_s`` simulated seconds, by Resume(true), at most
    ``max_resumes`` times, and the last ERROR is answered by Resume(false).

    ``max_time_s`` (simulated seconds) bounds the whole leg: the GoTo, every wait before a
    Resume and every resumed navigation together. When it runs out,
    :class:`core.tourguide.NavigationTimeout` is raised.
    """
    stats = LegStats()

    def listen(rec: CycleRecord) -> None:
        stats(rec, session)
        if on_cycle is not None:
            on_cycle(rec)

    session.add_listener(listen)
    t0_sim, t0_wall = session.time, time.perf_counter()
    resumes = 0
    deadline = session.cycle + max(1, int(round(max_time_s / CYCLE_S)))

    def left() -> int:
        n = deadline - session.cycle
        if n <= 0:
            raise tourguide.NavigationTimeout(
                f"GoTo({station}) did not end within {max_time_s:g} s of simulated time "
                f"(--max-time; {resumes} Resume(true) so far)")
        return n

    try:
        try:
            outcome = tourguide.goto(session, station, left())
            while outcome.result is Result.ERROR and on_error == "resume" and \
                    resumes < max_resumes and outcome.reason is not Reason.INVALID_TARGET:
                # the tour guide asks the visitors for help
                for _ in range(int(round(resume_after_s / CYCLE_S))):
                    left()
                    session.step()
                resumes += 1
                outcome = tourguide.resume(session, True, left())
        except tourguide.NavigationTimeout as exc:
            raise tourguide.NavigationTimeout(
                f"GoTo({station}) did not end within {max_time_s:g} s of simulated time "
                f"(--max-time; {resumes} Resume(true) so far)") from exc
        if outcome.result is Result.ERROR and on_error in ("resume", "skip") and \
                outcome.reason is not Reason.INVALID_TARGET:
            # end this GoTo; the leg keeps the ERROR that ended it
            tourguide.resume(session, False, ABORT_CYCLES)
    finally:
        session.remove_listener(listen)
    true_state = session.truth()
    truth = true_state.pose if true_state is not None else None
    point = session.waypoints.points.get(station)
    if point is not None and truth is not None:
        err = math.hypot(truth.x - point.x, truth.y - point.y)
        herr = abs(math.degrees(wrap_angle(truth.theta - point.final_angle)))
    else:
        err = herr = float("nan")
    return LegResult(
        outcome=outcome.result.value, reason=outcome.reason.value, station=station,
        message=outcome.message,
        sim_time_s=round(session.time - t0_sim, 3),
        wall_time_s=round(time.perf_counter() - t0_wall, 3),
        final_error_m=err, final_heading_error_deg=herr,
        bumper_contacts=stats.bumper_contacts, forward_contacts=stats.forward_contacts,
        path_length_m=stats.path_length_m,
        planned_length_m=stats.planned_length_m or 0.0,
        max_estimate_error_m=stats.max_estimate_error_m,
        localizations={"count": len(stats.fixes),
                       "mean_correction_m": (sum(stats.fixes) / len(stats.fixes))
                       if stats.fixes else 0.0},
        resumes=resumes, events=stats.events, truth=truth is not None)
