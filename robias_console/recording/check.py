"""The replay check: does today's code do exactly what the recorded run did?

Both checks run the session loop itself: a :class:`~robias_console.session.Session` built
from the recording's metadata (:meth:`Session.from_meta`: the recorded world file, waypoint
file, scenario, seed and navigator configuration) is fed the recorded inputs, and every
output is compared with the recorded one, field by field, cycle by cycle. Floats compare
exactly (bit for bit, so ``-0.0 != 0.0``): the core is deterministic.

:func:`check` runs the session without a simulator: each cycle gets the recorded sensor
frame and the commands recorded at that cycle. :func:`resimulate` runs it with today's
simulator in closed loop (today's simulator driven by today's navigator) and also compares
the sensor frames, laser ranges and simulator truth.

>>> from robias_console.recording.golden import RECORDINGS
>>> from robias_console.recording.reader import read_recording
>>> result = check(read_recording(RECORDINGS / "nominal_leg.mcap"))
>>> result.ok, result.cycles == result.total
(True, True)
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.events import NavOutput
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording.reader import MalformedMessage, Recording, StoredCycle
from robias_console.session import Session, SessionError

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


def _compare_outputs(cycle: int, stored: StoredCycle, out: NavOutput) -> Difference | None:
    """The first difference between the recorded outputs of ``cycle`` and ``out``.

    The recorder wrote exactly :func:`codec.message_bytes` of the same encoding, and ``repr``
    keeps every bit of a float, so equal bytes mean equal outputs: the recorded messages are
    compared as bytes, and decoded only when the bytes differ, to name the field (bytes can
    differ with equal contents, such as a message written by another JSON writer: then there
    is no difference).
    """
    # the output message (one a cycle) made as bytes directly; events and fixes are rare
    now = None
    if (codec.output_bytes(cycle, out) == stored.output_bytes
            and len(out.events) == len(stored.event_bytes)
            and (out.fix is None) == (stored.fix_bytes is None)):
        if not out.events and out.fix is None:
            return None
        now = codec.encode_outputs(cycle, out)
        fix = now[ch.TOPIC_FIX]
        if (all(codec.message_bytes(e) == b
                for e, b in zip(now[ch.TOPIC_EVENT], stored.event_bytes, strict=True))
                and (None if fix is None else codec.message_bytes(fix)) == stored.fix_bytes):
            return None
    if now is None:
        now = codec.encode_outputs(cycle, out)
    recorded = stored.outputs
    for topic in ch.OUTPUT_TOPICS:
        d = first_difference(recorded[topic], now[topic])
        if d is not None:
            return Difference(cycle, topic, *d)
    return None


def _same_message(data: bytes, message: dict) -> bool:
    """``message`` encodes to exactly the recorded ``data`` (the cheap test before decoding
    ``data`` to find the field that differs)."""
    return codec.message_bytes(message) == data


def replay_session(rec: Recording, *, simulate: bool) -> Session:
    """A session made from ``rec``'s metadata, at cycle 0 (see :meth:`Session.from_meta`).

    Raises
    ------
    ReplayError
        The recording starts after cycle 0, or its files no longer load.
    """
    if rec.inputs and rec.inputs[0].cycle != 0:
        raise ReplayError(f"{rec.path}: the recording starts at cycle {rec.inputs[0].cycle} "
                          "(it was started in the middle of a session): the navigator's state "
                          "at that cycle is not in the file, so it cannot be replayed")
    try:
        return Session.from_meta(rec.session_meta(), simulate=simulate)
    except SessionError as exc:
        raise ReplayError(f"{rec.path}: {exc}") from None


def _malformed(rec: Recording, exc: MalformedMessage) -> ReplayError:
    return ReplayError(f"{rec.path}: malformed recording: {exc}")


def check(rec: Recording) -> CheckResult:
    """Replay the recorded inputs through today's navigator; stop at the first difference.

    Raises
    ------
    ReplayError
        The recording cannot be replayed (see :func:`replay_session`), or a recorded output
        that differs from today's is not a message that decodes.
    """
    session = replay_session(rec, simulate=False)
    step, submit = session.step, session.submit
    total, n = len(rec.inputs), 0
    try:
        for c, stored in zip(rec.inputs, rec.stored, strict=True):
            for cmd in c.commands:
                submit(cmd)
            out = step(c.frame).output
            n += 1
            diff = _compare_outputs(c.cycle, stored, out)
            if diff is not None:
                return CheckResult(n, total, diff)
    except MalformedMessage as exc:
        raise _malformed(rec, exc) from None
    return CheckResult(n, total, None)


def resimulate(rec: Recording) -> CheckResult:
    """Re-run simulator and navigator in closed loop; compare frames, outputs and truth.

    Each recorded message is compared as bytes first, as in :func:`check`.

    Raises
    ------
    ReplayError
        As :func:`check`.
    """
    session = replay_session(rec, simulate=True)
    total, n = len(rec.inputs), 0

    def differs(d: Difference) -> CheckResult:
        return CheckResult(n, total, d, "resimulate")

    try:
        for c, stored in zip(rec.inputs, rec.stored, strict=True):
            for cmd in c.commands:
                session.submit(cmd)
            now = session.step()
            n += 1
            frame = codec.encode_frame(now.frame)
            if not _same_message(stored.frame_bytes, frame):
                d = first_difference(stored.frame, frame)
                if d is not None:
                    return differs(Difference(c.cycle, ch.TOPIC_FRAME, *d))
            r = _ranges_difference(None if c.frame.laser is None else c.frame.laser.ranges,
                                   None if now.frame.laser is None else now.frame.laser.ranges)
            if r is not None:
                return differs(Difference(c.cycle, ch.TOPIC_LASER, *r))
            diff = _compare_outputs(c.cycle, stored, now.output)
            if diff is not None:
                return differs(diff)
            if stored.truth_bytes is not None and now.truth is not None:
                truth = codec.encode_truth(now.truth)
                if not _same_message(stored.truth_bytes, {"cycle": c.cycle, "truth": truth}):
                    d = first_difference(stored.truth, truth)
                    if d is not None:
                        return differs(Difference(c.cycle, ch.TOPIC_TRUTH, *d))
    except MalformedMessage as exc:
        raise _malformed(rec, exc) from None
    return CheckResult(n, total, None, "resimulate")
