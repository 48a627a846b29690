"""The replay check: does today's code do exactly what the recorded run did?

:func:`check` feeds the recorded inputs (sensor frames, operator commands at the cycle they
arrived) to a fresh :class:`core.navigator.Navigator` built from the recorded world file,
waypoint file and navigator configuration, and compares every output channel, field by
field, cycle by cycle. Floats compare exactly (bit for bit, so ``-0.0 != 0.0``): the core is
deterministic. :func:`resimulate` also re-runs the simulator from the recorded scenario and
seed in closed loop (today's simulator driven by today's navigator) and compares the sensor
frames, laser ranges and simulator truth too.

>>> result = check(read_recording(Path("recordings/nominal_leg.mcap")))  # doctest: +SKIP
>>> result.ok, result.cycles == result.total                             # doctest: +SKIP
(True, True)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.world import parse_world
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording.reader import Recording

ABSENT = "<absent>"


@dataclass(frozen=True, slots=True)
class Difference:
    """The first place where now differs from the recording."""

    cycle: int
    channel: str
    field: str
    recorded: Any
    now: Any

    def describe(self) -> str:
        return (f"cycle {self.cycle}, channel {self.channel}, field {self.field or '(whole)'}: "
                f"recorded {_show(self.recorded)}, now {_show(self.now)}")

    def to_dict(self) -> dict:
        def js(v):
            return repr(v) if isinstance(v, float) and not math.isfinite(v) else v

        return {"cycle": self.cycle, "channel": self.channel, "field": self.field,
                "recorded": js(self.recorded), "now": js(self.now)}


@dataclass(frozen=True, slots=True)
class CheckResult:
    """``cycles`` compared (of ``total``); ``difference`` is None when all were identical."""

    cycles: int
    total: int
    difference: Difference | None
    mode: str = "check"

    @property
    def ok(self) -> bool:
        return self.difference is None


class ReplayError(Exception):
    """The recording cannot be replayed (its map, waypoints or scenario no longer load)."""


def _show(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, dict | list):
        return json.dumps(v, separators=(",", ":"))  # a message for people: Infinity is fine
    return repr(v)


def _same_scalar(a: Any, b: Any) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        if type(a) is not type(b):
            return False
        if math.isnan(a) and math.isnan(b):
            return True
        return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
    return type(a) is type(b) and a == b


def first_difference(recorded: Any, now: Any, path: str = "") -> tuple[str, Any, Any] | None:
    """The first field (dotted path, ``[i]`` for list items) where two JSON values differ.

    >>> first_difference({"a": [1, 2.0]}, {"a": [1, 2.0000000000000004]})
    ('a[1]', 2.0, 2.0000000000000004)
    >>> first_difference({"a": 1}, {"a": 1}) is None
    True
    """
    if isinstance(recorded, dict) and isinstance(now, dict):
        for key in list(recorded) + [k for k in now if k not in recorded]:
            sub = f"{path}.{key}" if path else str(key)
            if key not in now:
                return sub, recorded[key], ABSENT
            if key not in recorded:
                return sub, ABSENT, now[key]
            d = first_difference(recorded[key], now[key], sub)
            if d is not None:
                return d
        return None
    if isinstance(recorded, list) and isinstance(now, list):
        for i in range(max(len(recorded), len(now))):
            sub = f"{path}[{i}]"
            if i >= len(now):
                return sub, recorded[i], ABSENT
            if i >= len(recorded):
                return sub, ABSENT, now[i]
            d = first_difference(recorded[i], now[i], sub)
            if d is not None:
                return d
        return None
    if isinstance(recorded, dict | list) or isinstance(now, dict | list):
        return (path, recorded, now) if recorded != now else None
    return None if _same_scalar(recorded, now) else (path, recorded, now)


def _ranges_difference(recorded: np.ndarray | None, now: np.ndarray | None):
    if recorded is None or now is None:
        if recorded is None and now is None:
            return None
        return "laser", "none" if recorded is None else f"{len(recorded)} ranges", \
            "none" if now is None else f"{len(now)} ranges"
    r, n = np.asarray(recorded, dtype=float), np.asarray(now, dtype=float)
    if r.shape != n.shape:
        return "ranges", f"{r.size} ranges", f"{n.size} ranges"
    bad = np.flatnonzero(r.view(np.uint64) != n.view(np.uint64))
    if bad.size == 0:
        return None
    i = int(bad[0])
    return f"ranges[{i}]", float(r[i]), float(n[i])


def build_navigator(rec: Recording):
    """A fresh navigator from the recording's own world, waypoints and configuration."""
    from core.interpoints import parse_interpoints
    from core.navigator import NavConfig, Navigator

    world = parse_world(rec.world_text)
    if not world.ok:
        raise ReplayError(f"{rec.path}: the recorded world file no longer parses: "
                          f"{next(d for d in world.diagnostics if d.is_error).message}")
    waypoints = parse_interpoints(rec.interpoints_text, world)
    if not waypoints.ok:
        raise ReplayError(f"{rec.path}: the recorded interpoints.txt no longer parses: "
                          f"{next(d for d in waypoints.diagnostics if d.is_error).message}")
    return Navigator(world, waypoints, NavConfig.from_dict(rec.nav_config)), world, waypoints


def _compare_outputs(cycle: int, raw: dict[str, Any], out,
                     raw_bytes: dict[str, Any] | None = None) -> Difference | None:
    now = codec.encode_outputs(cycle, out)
    if raw_bytes:
        # Fast path: the recorder wrote exactly codec.dumps of the same encoding, and repr
        # keeps every bit of a float, so equal bytes mean equal outputs.
        fix = now[ch.TOPIC_FIX]
        if (codec.message_bytes(now[ch.TOPIC_OUTPUT]) == raw_bytes[ch.TOPIC_OUTPUT]
                and tuple(codec.message_bytes(e) for e in now[ch.TOPIC_EVENT])
                == raw_bytes[ch.TOPIC_EVENT]
                and (None if fix is None else codec.message_bytes(fix))
                == raw_bytes[ch.TOPIC_FIX]):
            return None
    for topic in ch.OUTPUT_TOPICS:
        d = first_difference(raw[topic], now[topic])
        if d is not None:
            return Difference(cycle, topic, *d)
    return None


def _from_the_start(rec: Recording) -> None:
    if rec.cycles and rec.cycles[0].cycle != 0:
        raise ReplayError(f"{rec.path}: the recording starts at cycle {rec.cycles[0].cycle} "
                          "(it was started in the middle of a session): the navigator's state "
                          "at that cycle is not in the file, so it cannot be replayed")


def check(rec: Recording) -> CheckResult:
    """Replay the recorded inputs through today's navigator; stop at the first difference."""
    from robias_console.session import apply_command

    _from_the_start(rec)
    nav, _, _ = build_navigator(rec)
    n = 0
    for c in rec.cycles:
        for cmd in c.commands:
            apply_command(cmd, nav, None)
        diff = _compare_outputs(c.cycle, c.raw, nav.step(c.frame), c.raw_bytes)
        n += 1
        if diff is not None:
            return CheckResult(n, len(rec.cycles), diff)
    return CheckResult(n, len(rec.cycles), None)


def build_simulator(rec: Recording, world, waypoints):
    """Today's simulator from the recording's scenario text and seed."""
    from sim.scenario import Scenario, parse_scenario
    from sim.simulator import Simulator

    if rec.scenario_text.strip():
        try:
            scenario = parse_scenario(rec.scenario_text, waypoints, source=f"{rec.path}:scenario")
        except ValueError as exc:
            raise ReplayError(f"{rec.path}: the recorded scenario no longer loads: {exc}") from None
    else:
        scenario = Scenario.default()
    seed = rec.seed if rec.seed is not None else int(scenario.seed)
    return Simulator(world, waypoints, scenario, seed)


def resimulate(rec: Recording) -> CheckResult:
    """Re-run simulator and navigator in closed loop; compare frames, outputs and truth."""
    from core.frames import STOP
    from robias_console.session import apply_command

    _from_the_start(rec)
    nav, world, waypoints = build_navigator(rec)
    sim = build_simulator(rec, world, waypoints)
    command = STOP
    n = 0
    for c in rec.cycles:
        for cmd in c.commands:
            apply_command(cmd, nav, sim)
        frame = sim.step(command)
        n += 1
        d = first_difference(c.raw[ch.TOPIC_FRAME], codec.encode_frame(frame))
        if d is None:
            r = _ranges_difference(None if c.frame.laser is None else c.frame.laser.ranges,
                                   None if frame.laser is None else frame.laser.ranges)
            if r is not None:
                return CheckResult(n, len(rec.cycles), Difference(c.cycle, ch.TOPIC_LASER, *r),
                                   "resimulate")
        else:
            return CheckResult(n, len(rec.cycles), Difference(c.cycle, ch.TOPIC_FRAME, *d),
                               "resimulate")
        out = nav.step(frame)
        diff = _compare_outputs(c.cycle, c.raw, out, c.raw_bytes)
        if diff is not None:
            return CheckResult(n, len(rec.cycles), diff, "resimulate")
        if c.raw.get(ch.TOPIC_TRUTH) is not None:
            d = first_difference(c.raw[ch.TOPIC_TRUTH], codec.encode_truth(sim.truth()))
            if d is not None:
                return CheckResult(n, len(rec.cycles), Difference(c.cycle, ch.TOPIC_TRUTH, *d),
                                   "resimulate")
        command = out.command
    return CheckResult(n, len(rec.cycles), None, "resimulate")
