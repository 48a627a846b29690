"""Exact JSON form of the navigator's inputs and outputs, and back.

Floats are written with Python's shortest round-trip ``repr`` (:func:`dumps`), so decoding
gives back the very same ``float`` and a replay can compare outputs bit for bit. JSON has no
literal for infinities (``inf`` is "no echo" for the sonar), so :func:`message_bytes` writes
a non-finite float as ``0.0`` and names it in the message's ``nonfinite`` object, which
:func:`loads_message` applies again. Values that are absent (no scan, no target) are left
out of a message rather than written as ``null``, which keeps every field to one JSON type.

>>> from core.geometry import Pose
>>> data = message_bytes({"estimate": encode_pose(Pose(0.1, float("inf"), -0.0))})
>>> data
b'{"estimate":{"x":0.1,"y":0.0,"theta":-0.0},"nonfinite":{"/estimate/y":"inf"}}'
>>> decode_pose(loads_message(data)["estimate"])
Pose(x=0.1, y=inf, theta=-0.0)
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
from json.encoder import c_make_encoder, encode_basestring
from typing import TypeAlias

import numpy as np

from core.events import Event, LocalizationFix, NavOutput, NavState, Outcome, Reason, Result
from core.frames import LaserScan, SensorFrame, VelocityCommand
from core.geometry import Pose
from core.truth import TrueObstacle, Truth
from robias_console.record import OPERATOR, Command, command_from_message
from robias_console.recording.channels import TOPIC_EVENT, TOPIC_FIX, TOPIC_OUTPUT

_NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}

Json: TypeAlias = "None | bool | int | float | str | list[Json] | dict[str, Json]"
"""A JSON value as :mod:`json` reads and writes it."""


def real(x: float) -> float:
    """A float for a message (a Python ``float``, non-finite values included)."""
    return float(x)


def unreal(v: object) -> float:
    """A float read from a message; refuses anything that is not a number."""
    t = type(v)
    if t is float:  # what JSON gives for nearly every number: the cheap test first
        return v  # type: ignore[return-value]
    if t is int:
        return float(v)  # type: ignore[arg-type]
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"expected a number, got {v!r}")
    return float(v)


def dumps(obj: Json) -> bytes:
    """Compact UTF-8 JSON; refuses NaN/inf literals (use :func:`message_bytes`)."""
    return json.dumps(obj, separators=(",", ":"), allow_nan=False, ensure_ascii=False).encode()


def loads(data: bytes | str) -> Json:
    return json.loads(data)


def _nonfinite_name(x: float) -> str:
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")


def _escape(key: str) -> str:
    return key.replace("~", "~0").replace("/", "~1")


def finite(msg: dict) -> dict:
    """A copy of ``msg`` whose non-finite floats are 0.0, listed in ``nonfinite`` by their
    JSON Pointer (RFC 6901).

    >>> finite({"sonar": [1.5, float("inf")]})
    {'sonar': [1.5, 0.0], 'nonfinite': {'/sonar/1': 'inf'}}
    """
    found: dict[str, str] = {}

    def walk(v: Json, path: str) -> Json:
        t = type(v)
        if t is float:
            if math.isfinite(v):
                return v
            found[path] = _nonfinite_name(v)
            return 0.0
        # a path is made only for what may hold a non-finite float (most values are plain)
        if t is dict:
            out_d = {}
            for k, x in v.items():
                tx = type(x)
                out_d[k] = x if (tx is not dict and tx is not list and
                                 (tx is not float or math.isfinite(x))) \
                    else walk(x, f"{path}/{_escape(k)}")
            return out_d
        if t is list:
            out_l = []
            for i, x in enumerate(v):
                tx = type(x)
                out_l.append(x if (tx is not dict and tx is not list and
                                   (tx is not float or math.isfinite(x)))
                             else walk(x, f"{path}/{i}"))
            return out_l
        return v

    out = walk(msg, "")
    if found:
        out["nonfinite"] = found
    return out


_ENCODER = json.JSONEncoder(separators=(",", ":"), allow_nan=True, ensure_ascii=False)


def _unencodable(o: object) -> None:
    raise TypeError(f"Object of type {type(o).__name__} is not JSON serializable")


_C_ENCODE = None if c_make_encoder is None else c_make_encoder(
    None, _unencodable, encode_basestring, None, ":", ",", False, False, True)
"""The C encoder :data:`_ENCODER` makes for every call, made once (its arguments are
``_ENCODER``'s: separators, ``allow_nan``, UTF-8 strings; no circular-reference markers, as
messages are trees). Building it was a fifth of encoding a small message."""


def _encode(msg: Json) -> str:
    """``_ENCODER.encode(msg)``, the same text (``tests/test_recording_message_bytes.py``).

    >>> _encode({"v": 0.1, "s": "ä", "n": [1, None, True]})
    '{"v":0.1,"s":"ä","n":[1,null,true]}'
    """
    if _C_ENCODE is None or type(msg) is not dict:
        return _ENCODER.encode(msg)
    return "".join(_C_ENCODE(msg, 0))


def message_bytes(msg: dict) -> bytes:
    """The bytes of a JSON message as recorded: :func:`dumps` of :func:`finite`.

    One encoding that lets non-finite floats through as ``Infinity``/``NaN``: where neither
    word occurs, that is :func:`dumps` byte for byte (``allow_nan`` changes nothing else);
    otherwise (a non-finite float, or the word in a text) the message is made finite first.
    """
    text = _encode(msg)
    if "Infinity" not in text and "NaN" not in text:
        return text.encode()
    return dumps(finite(msg))


def restore(msg: dict) -> dict:
    """Inverse of :func:`finite`: put the non-finite values back (in place) and return msg."""
    marks = msg.pop("nonfinite", None)
    if not marks:
        return msg
    for path, name in marks.items():
        if name not in _NONFINITE or not path.startswith("/"):
            raise ValueError(f"nonfinite: {path!r} -> {name!r}: expected a JSON Pointer and "
                             "inf, -inf or nan")
        tokens = [t.replace("~1", "/").replace("~0", "~") for t in path[1:].split("/")]
        target = msg
        for t in tokens[:-1]:
            target = target[int(t)] if isinstance(target, list) else target[t]
        last = tokens[-1]
        target[int(last) if isinstance(target, list) else last] = _NONFINITE[name]
    return msg


def loads_message(data: bytes | str) -> dict:
    """A recorded JSON message, with its non-finite floats back in place."""
    msg = json.loads(data)
    if not isinstance(msg, dict):
        raise ValueError(f"expected a JSON object, got {type(msg).__name__}")
    return restore(msg)


def plain(value: object) -> Json:
    """Any value as plain JSON data, for event data and simulator objects.

    Dataclasses become objects, enums their value, tuples/arrays lists, numpy scalars Python;
    dict keys that are not strings (such as a door's ``(x, y)``) make the dict a list of
    ``[key, value]`` pairs.

    >>> plain({"at": (1, 2.5), "ok": np.bool_(True)})
    {'at': [1, 2.5], 'ok': True}
    """
    t = type(value)
    if t is float:
        return value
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
        return float(value)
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
    """A sensor frame without its laser ranges (those go to ``/laser``, exactly).

    ``laser`` and ``sonar`` are left out when the frame has none.
    """
    d = {
        "cycle": int(f.cycle),
        "time": real(f.time),
        "odometry": encode_pose(f.odometry),
        "velocity": [real(f.velocity[0]), real(f.velocity[1])],
        "laser_ok": bool(f.laser_ok),
        "bumpers": [bool(b) for b in f.bumpers],
    }
    if f.laser is not None:
        d["laser"] = {"stamp": real(f.laser.stamp), "pose": encode_pose(f.laser.pose),
                      "beams": int(len(f.laser.ranges))}
    if f.sonar is not None:
        d["sonar"] = [float(r) for r in np.asarray(f.sonar, dtype=float).tolist()]
    return d


def decode_frame(d: dict, ranges: np.ndarray | None) -> SensorFrame:
    """Rebuild a frame from :func:`encode_frame` and the exact ranges of its ``/laser`` scan."""
    laser = None
    if d.get("laser") is not None:
        if ranges is None:
            raise ValueError(f"cycle {d['cycle']}: the frame has a scan but /laser has none")
        if len(ranges) != d["laser"]["beams"]:
            raise ValueError(f"cycle {d['cycle']}: scan has {len(ranges)} ranges, "
                             f"expected {d['laser']['beams']}")
        laser = LaserScan(np.asarray(ranges, dtype=float), unreal(d["laser"]["stamp"]),
                          decode_pose(d["laser"]["pose"]))
    sonar = None
    if d.get("sonar") is not None:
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
    """The per-cycle part of a navigator output (events and fix have their own channels);
    ``target``, ``waypoint`` and ``outcome`` are left out when None."""
    d = {
        "cycle": int(cycle),
        "command": {"v": real(out.command.v), "w": real(out.command.w)},
        "state": str(out.state.value),
        "estimate": encode_pose(out.estimate),
        "sequence": [int(s) for s in out.sequence],
    }
    if out.target is not None:
        d["target"] = int(out.target)
    if out.waypoint is not None:
        d["waypoint"] = int(out.waypoint)
    if out.outcome is not None:
        d["outcome"] = encode_outcome(out.outcome)
    return d


_LAST_SEQUENCE: list = [(), ""]
"""The last sequence written and its text: a navigation's sequence is one tuple, cycle after
cycle (a tuple holds the same integers as long as it lives)."""


def _sequence_text(sequence: tuple[int, ...]) -> str:
    """The items of ``sequence`` as the encoder writes integers, comma-separated."""
    last = _LAST_SEQUENCE
    if last[0] is sequence:
        return last[1]
    text = ",".join([repr(int(k)) for k in sequence])
    last[0], last[1] = sequence, text
    return text


def output_bytes(cycle: int, out: NavOutput) -> bytes:
    """``message_bytes(encode_output(cycle, out))``, the same bytes, written directly: the
    replay check compares one such message a cycle (``tests/test_recording_message_bytes.py``).

    The text is :data:`_ENCODER`'s: integers and finite floats by their ``repr``, the state by
    :func:`json.encoder.encode_basestring`; a non-finite float or an outcome (a message of a
    few cycles) takes :func:`message_bytes`.

    >>> from core.events import NavState
    >>> from core.frames import VelocityCommand
    >>> out = NavOutput(VelocityCommand(0.1, 0.0), NavState.FOLLOWING, Pose(1.0, 2.0, -0.0),
    ...                 target=3, waypoint=2, sequence=(1, 2, 3))
    >>> output_bytes(7, out) == message_bytes(encode_output(7, out))
    True
    """
    c, e = out.command, out.estimate
    v, w, x, y, th = float(c.v), float(c.w), float(e.x), float(e.y), float(e.theta)
    if out.outcome is not None or not (math.isfinite(v) and math.isfinite(w) and
                                       math.isfinite(x) and math.isfinite(y) and
                                       math.isfinite(th)):
        return message_bytes(encode_output(cycle, out))
    seq = _sequence_text(out.sequence)
    text = (f'{{"cycle":{int(cycle)!r},"command":{{"v":{v!r},"w":{w!r}}},"state":'
            f'{encode_basestring(str(out.state.value))},"estimate":{{"x":{x!r},"y":{y!r},'
            f'"theta":{th!r}}},"sequence":[{seq}]')
    if out.target is not None:
        text += f',"target":{int(out.target)!r}'
    if out.waypoint is not None:
        text += f',"waypoint":{int(out.waypoint)!r}'
    text += "}"
    if "Infinity" in text or "NaN" in text:   # as message_bytes: such a word in the state
        return message_bytes(encode_output(cycle, out))
    return text.encode()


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


def encode_outputs(cycle: int, out: NavOutput) -> dict[str, dict | list[dict] | None]:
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
        target=d.get("target"),
        waypoint=d.get("waypoint"),
        sequence=tuple(int(s) for s in d["sequence"]),
        events=tuple(decode_event(e) for e in sorted(events, key=lambda e: e["index"])),
        fix=None if fix is None else decode_fix(fix),
        outcome=decode_outcome(d.get("outcome")),
    )


def encode_command(cycle: int, cmd: Command) -> dict:
    """A command applied at the start of ``cycle``, as a ``/robias/command`` message.

    ``source`` is written only when it is not ``"operator"`` (recordings made before
    commands had a source hold operator commands only).

    >>> from robias_console.record import GoTo
    >>> encode_command(3, GoTo(2)), encode_command(3, GoTo(2, source="guide"))["source"]
    ({'cycle': 3, 'kind': 'goto', 'args': {'station': 2}}, 'guide')
    """
    d = {"cycle": int(cycle), "kind": cmd.kind, "args": plain(cmd.args)}
    if cmd.source != OPERATOR:
        d["source"] = str(cmd.source)
    return d


def decode_command(d: dict) -> Command:
    """The typed command of an :func:`encode_command` message (no ``source``: ``"operator"``)."""
    return command_from_message(d["kind"], d["args"], d.get("source", OPERATOR))


def encode_truth(t: Truth) -> dict:
    """The simulator's :class:`core.truth.Truth` as a ``/robias/truth`` message body.

    Door dicts (keyed by the door centre) become lists of objects.
    """
    return {
        "time": real(t.time),
        "pose": encode_pose(t.pose),
        "odometry": encode_pose(t.odometry),
        "bumpers": [bool(b) for b in t.bumpers],
        "contacts": int(t.contacts),
        "doors": [{"x": real(k[0]), "y": real(k[1]), "open": bool(v)}
                  for k, v in t.doors.items()],
        "door_boxes": [{"x": real(k[0]), "y": real(k[1]), "box": [real(b) for b in v]}
                       for k, v in t.door_boxes.items()],
        "obstacles": [{"id": int(o.id), "kind": str(o.kind),
                       "geometry": [real(g) for g in o.geometry], "laser": bool(o.laser),
                       "sonar": bool(o.sonar), "name": str(o.name)} for o in t.obstacles],
        "people": [{"x": real(p[0]), "y": real(p[1]), "r": real(p[2])} for p in t.people],
    }


def decode_truth(d: dict) -> Truth:
    """The :class:`core.truth.Truth` an :func:`encode_truth` message was made from (fields
    it does not know, written by a later simulator, are left in the message)."""
    return Truth(
        time=unreal(d["time"]),
        pose=decode_pose(d["pose"]),
        odometry=decode_pose(d["odometry"]),
        bumpers=tuple(bool(b) for b in d["bumpers"]),
        contacts=int(d["contacts"]),
        doors={(unreal(o["x"]), unreal(o["y"])): bool(o["open"]) for o in d["doors"]},
        door_boxes={(unreal(o["x"]), unreal(o["y"])): tuple(unreal(b) for b in o["box"])
                    for o in d["door_boxes"]},
        obstacles=tuple(TrueObstacle(int(o["id"]), o["kind"],
                                     tuple(unreal(g) for g in o["geometry"]),
                                     bool(o["laser"]), bool(o["sonar"]), o["name"])
                        for o in d["obstacles"]),
        people=tuple((unreal(p["x"]), unreal(p["y"]), unreal(p["r"])) for p in d["people"]),
    )
