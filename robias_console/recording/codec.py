"""Exact JSON form of the navigator's inputs and outputs, and back.

Every float goes through :func:`real` and comes back through :func:`unreal`; with Python's
shortest round-trip ``repr`` in :func:`dumps` that gives back the very same ``float``, so a
replay can compare outputs bit for bit. JSON has no literal for infinities (``inf`` is "no
return" for the laser and sonar), so non-finite values become the strings ``"inf"``,
``"-inf"`` and ``"nan"``.

>>> from core.geometry import Pose
>>> d = encode_pose(Pose(0.1, float("inf"), -0.0))
>>> d
{'x': 0.1, 'y': 'inf', 'theta': -0.0}
>>> decode_pose(loads(dumps(d)))
Pose(x=0.1, y=inf, theta=-0.0)
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
from typing import Any

import numpy as np

from core.events import Event, LocalizationFix, NavOutput, NavState, Outcome, Reason, Result
from core.frames import LaserScan, SensorFrame, VelocityCommand
from core.geometry import Pose
from robias_console.recording.channels import TOPIC_EVENT, TOPIC_FIX, TOPIC_OUTPUT

_NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def real(x: float) -> float | str:
    """A float as JSON: itself when finite, else ``"inf"``, ``"-inf"`` or ``"nan"``."""
    x = float(x)
    if math.isfinite(x):
        return x
    if math.isnan(x):
        return "nan"
    return "inf" if x > 0 else "-inf"


def unreal(v: Any) -> float:
    """Inverse of :func:`real`."""
    if isinstance(v, str):
        try:
            return _NONFINITE[v]
        except KeyError:
            raise ValueError(f"expected a number or inf/-inf/nan, got {v!r}") from None
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"expected a number, got {v!r}")
    return float(v)


def dumps(obj: Any) -> bytes:
    """Compact UTF-8 JSON; refuses NaN/inf literals (they must have gone through :func:`real`)."""
    return json.dumps(obj, separators=(",", ":"), allow_nan=False, ensure_ascii=False).encode()


def loads(data: bytes | str) -> Any:
    return json.loads(data)


def plain(value: Any) -> Any:
    """Any value as plain JSON data, for event data and simulator objects.

    Dataclasses become objects, enums their value, tuples/arrays lists, floats :func:`real`;
    dict keys that are not strings (such as a door's ``(x, y)``) make the dict a list of
    ``[key, value]`` pairs.

    >>> plain({"at": (1, 2.5), "ok": np.bool_(True)})
    {'at': [1, 2.5], 'ok': True}
    """
    t = type(value)
    if t is float:
        return value if math.isfinite(value) else real(value)
    if value is None or t is bool or t is int or t is str:
        return value
    if t is tuple or t is list:
        return [plain(v) for v in value]
    if isinstance(value, enum.Enum):
        return plain(value.value)
    if isinstance(value, str):
        return str(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return real(value)
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        if all(isinstance(k, str) for k in value):
            return {k: plain(v) for k, v in value.items()}
        return [[plain(k), plain(v)] for k, v in value.items()]
    if isinstance(value, list | tuple | set | frozenset):
        items = sorted(value, key=repr) if isinstance(value, set | frozenset) else value
        return [plain(v) for v in items]
    raise TypeError(f"cannot record a value of type {type(value).__name__}: {value!r}")


def encode_pose(p: Pose) -> dict:
    return {"x": real(p.x), "y": real(p.y), "theta": real(p.theta)}


def decode_pose(d: dict) -> Pose:
    return Pose(unreal(d["x"]), unreal(d["y"]), unreal(d["theta"]))


def encode_frame(f: SensorFrame) -> dict:
    """A sensor frame without its laser ranges (those go to ``/laser``, exactly)."""
    laser = None
    if f.laser is not None:
        laser = {"stamp": real(f.laser.stamp), "pose": encode_pose(f.laser.pose),
                 "beams": int(len(f.laser.ranges))}
    return {
        "cycle": int(f.cycle),
        "time": real(f.time),
        "odometry": encode_pose(f.odometry),
        "velocity": [real(f.velocity[0]), real(f.velocity[1])],
        "laser": laser,
        "laser_ok": bool(f.laser_ok),
        "sonar": None if f.sonar is None else [real(r) for r in np.asarray(f.sonar).tolist()],
        "bumpers": [bool(b) for b in f.bumpers],
    }


def decode_frame(d: dict, ranges: np.ndarray | None) -> SensorFrame:
    """Rebuild a frame from :func:`encode_frame` and the exact ranges of its ``/laser`` scan."""
    laser = None
    if d["laser"] is not None:
        if ranges is None:
            raise ValueError(f"cycle {d['cycle']}: the frame has a scan but /laser has none")
        if len(ranges) != d["laser"]["beams"]:
            raise ValueError(f"cycle {d['cycle']}: scan has {len(ranges)} ranges, "
                             f"expected {d['laser']['beams']}")
        laser = LaserScan(np.asarray(ranges, dtype=float), unreal(d["laser"]["stamp"]),
                          decode_pose(d["laser"]["pose"]))
    sonar = None
    if d["sonar"] is not None:
        sonar = np.array([unreal(r) for r in d["sonar"]], dtype=float)
    return SensorFrame(
        cycle=int(d["cycle"]),
        time=unreal(d["time"]),
        odometry=decode_pose(d["odometry"]),
        velocity=(unreal(d["velocity"][0]), unreal(d["velocity"][1])),
        laser=laser,
        laser_ok=bool(d["laser_ok"]),
        sonar=sonar,
        bumpers=tuple(bool(b) for b in d["bumpers"]),
    )


def encode_outcome(o: Outcome | None) -> dict | None:
    if o is None:
        return None
    return {"result": str(o.result.value), "reason": str(o.reason.value),
            "station": int(o.station), "message": o.message}


def decode_outcome(d: dict | None) -> Outcome | None:
    if d is None:
        return None
    return Outcome(Result(d["result"]), Reason(d["reason"]), int(d["station"]), d["message"])


def encode_output(cycle: int, out: NavOutput) -> dict:
    """The per-cycle part of a navigator output (events and fix have their own channels)."""
    return {
        "cycle": int(cycle),
        "command": {"v": real(out.command.v), "w": real(out.command.w)},
        "state": str(out.state.value),
        "estimate": encode_pose(out.estimate),
        "target": None if out.target is None else int(out.target),
        "waypoint": None if out.waypoint is None else int(out.waypoint),
        "sequence": [int(s) for s in out.sequence],
        "outcome": encode_outcome(out.outcome),
    }


def encode_event(cycle: int, index: int, e: Event) -> dict:
    return {"cycle": int(cycle), "index": int(index), "kind": e.kind, "text": e.text,
            "data": plain(dict(e.data)) if e.data else {}} | (
        {"event_cycle": int(e.cycle)} if e.cycle != cycle else {})


def decode_event(d: dict) -> Event:
    return Event(int(d.get("event_cycle", d["cycle"])), d["kind"], d["text"], dict(d["data"]))


def encode_fix(cycle: int, fix: LocalizationFix) -> dict:
    d = {"cycle": int(cycle), "point": int(fix.point), "method": fix.method,
         "before": encode_pose(fix.before), "after": encode_pose(fix.after)}
    if fix.cycle != cycle:
        d["fix_cycle"] = int(fix.cycle)
    return d


def decode_fix(d: dict) -> LocalizationFix:
    return LocalizationFix(int(d.get("fix_cycle", d["cycle"])), int(d["point"]), d["method"],
                           decode_pose(d["before"]), decode_pose(d["after"]))


def encode_outputs(cycle: int, out: NavOutput) -> dict[str, Any]:
    """Everything the replay check compares for one cycle, keyed by channel topic."""
    return {
        TOPIC_OUTPUT: encode_output(cycle, out),
        TOPIC_EVENT: [encode_event(cycle, i, e) for i, e in enumerate(out.events)],
        TOPIC_FIX: None if out.fix is None else encode_fix(cycle, out.fix),
    }


def decode_output(d: dict, events: list[dict], fix: dict | None) -> NavOutput:
    return NavOutput(
        command=VelocityCommand(unreal(d["command"]["v"]), unreal(d["command"]["w"])),
        state=NavState(d["state"]),
        estimate=decode_pose(d["estimate"]),
        target=d["target"],
        waypoint=d["waypoint"],
        sequence=tuple(int(s) for s in d["sequence"]),
        events=tuple(decode_event(e) for e in sorted(events, key=lambda e: e["index"])),
        fix=None if fix is None else decode_fix(fix),
        outcome=decode_outcome(d["outcome"]),
    )
