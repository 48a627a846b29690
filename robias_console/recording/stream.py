"""The messages of a session's channels, cycle by cycle: one definition for the MCAP
recording (:mod:`robias_console.recording.writer`) and the live Foxglove stream
(:mod:`robias_console.interop.foxglove_live`).

:class:`CycleMessages` turns each :class:`CycleRecord` into ``(topic, log_time_ns, cycle,
message)`` tuples -- JSON-ready dicts on the exact channels, protobuf messages on the
Foxglove ones -- remembering what it needs to send only changes (plan, doors, waypoints).
Topic names and schemas are in :mod:`robias_console.recording.channels`.

Examples
--------
>>> from robias_console.session import Session
>>> s = Session()
>>> msgs = CycleMessages(s.world, s.waypoints)
>>> [topic for topic, *_ in msgs.opening()]
['/map', '/waypoints']
>>> sorted({topic for topic, *_ in msgs.cycle(s.step())})[:3]
['/doors', '/laser', '/plan']
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from google.protobuf.descriptor_pb2 import FileDescriptorSet

from core.events import Outcome
from core.interpoints import Waypoints, parse_interpoints
from core.world import World
from robias_console.record import CycleRecord, LoadWaypoints
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording import foxglove as fg

PROTO_TYPES: dict[str, type] = {
    "foxglove.LaserScan": fg.FgLaserScan,
    "foxglove.FrameTransforms": fg.FrameTransforms,
    "foxglove.PoseInFrame": fg.PoseInFrame,
    "foxglove.PosesInFrame": fg.PosesInFrame,
    "foxglove.SceneUpdate": fg.SceneUpdate,
    "foxglove.Log": fg.Log,
}
"""Protobuf full name of a Foxglove channel's schema -> its message class."""

Message = tuple[str, int, int, Any]
"""``(topic, log_time_ns, cycle, message)``: message a dict (JSON) or a protobuf message."""


def proto_schema(name: str) -> bytes:
    """The serialized ``FileDescriptorSet`` of a Foxglove schema, as MCAP and the Foxglove
    WebSocket protocol carry protobuf schemas (the message's file and its dependencies)."""
    fds = FileDescriptorSet()
    seen: set[str] = set()

    def add(fd) -> None:
        for dep in fd.dependencies:
            if dep.name not in seen:
                seen.add(dep.name)
                add(dep)
        fd.CopyToProto(fds.file.add())

    add(PROTO_TYPES[name].DESCRIPTOR.file)
    return fds.SerializeToString()


def message_bytes(message: Any) -> bytes:
    """A message as the bytes its channel carries: compact JSON for dicts, protobuf wire
    format otherwise."""
    return codec.message_bytes(message) if isinstance(message, dict) \
        else message.SerializeToString()


class CycleMessages:
    """What the channels carry for a session on ``world`` with ``waypoints``.

    Attributes
    ----------
    outcomes : list of Outcome
        The outcomes seen in the outputs so far.
    """

    def __init__(self, world: World, waypoints: Waypoints) -> None:
        self._world = world
        self._waypoints = waypoints
        self._last_time_ns = 0
        self._last_sequence: tuple[int, ...] | None = None
        self._last_doors: dict | None = None
        self.outcomes: list[Outcome] = []

    def opening(self) -> list[Message]:
        """The messages a session starts with: the map and the waypoint graph."""
        return [(ch.TOPIC_MAP, 0, 0, fg.world_scene(self._world)),
                (ch.TOPIC_WAYPOINTS, 0, 0, fg.waypoints_scene(self._waypoints))]

    def cycle(self, rec: CycleRecord) -> Iterator[Message]:
        """The messages of one cycle (a :class:`CycleRecord`), in the recording's order."""
        cycle, frame, out = int(rec.cycle), rec.frame, rec.output
        t = float(frame.time)
        t_ns = max(self._last_time_ns, int(round(t * 1e9)))
        self._last_time_ns = t_ns

        yield ch.TOPIC_FRAME, t_ns, cycle, codec.encode_frame(frame)
        if frame.laser is not None:
            yield ch.TOPIC_LASER, t_ns, cycle, fg.laser_scan(frame.laser)
        for cmd in rec.commands:
            yield ch.TOPIC_COMMAND, t_ns, cycle, codec.encode_command(cycle, cmd)
            yield ch.TOPIC_LOG, t_ns, cycle, fg.command_log(t, cmd)
            if isinstance(cmd, LoadWaypoints):
                yield from self._new_waypoints(cmd.text, t_ns, cycle, t)

        outputs = codec.encode_outputs(cycle, out)
        yield ch.TOPIC_OUTPUT, t_ns, cycle, outputs[ch.TOPIC_OUTPUT]
        for e, d in zip(out.events, outputs[ch.TOPIC_EVENT], strict=True):
            yield ch.TOPIC_EVENT, t_ns, cycle, d
            yield ch.TOPIC_LOG, t_ns, cycle, fg.event_log(t, e)
        if out.fix is not None:
            yield ch.TOPIC_FIX, t_ns, cycle, outputs[ch.TOPIC_FIX]
            yield ch.TOPIC_LOG, t_ns, cycle, fg.fix_log(t, out.fix)
        if out.outcome is not None:
            self.outcomes.append(out.outcome)
            yield ch.TOPIC_LOG, t_ns, cycle, fg.outcome_log(t, out.outcome)

        truth = rec.truth
        true_pose = None
        if truth is not None:
            yield (ch.TOPIC_TRUTH, t_ns, cycle,
                   {"cycle": cycle, "truth": codec.encode_truth(truth)})
            true_pose = truth.pose
            yield ch.TOPIC_TRUTH_POSE, t_ns, cycle, fg.pose_in_frame(true_pose, t)
            doors = dict(truth.doors)
            if doors != self._last_doors:
                yield ch.TOPIC_DOORS, t_ns, cycle, fg.doors_scene(self._waypoints, doors, t)
                self._last_doors = doors
        yield (ch.TOPIC_TF, t_ns, cycle,
               fg.frame_transforms(t, out.estimate, frame.odometry, true_pose))
        yield ch.TOPIC_ESTIMATE, t_ns, cycle, fg.pose_in_frame(out.estimate, t)
        if tuple(out.sequence) != self._last_sequence:
            yield ch.TOPIC_PLAN, t_ns, cycle, fg.plan(t, out.sequence, self._waypoints)
            self._last_sequence = tuple(out.sequence)

    def _new_waypoints(self, text: str, t_ns: int, cycle: int, t: float) -> Iterator[Message]:
        """Edited waypoints were loaded: draw them, and the plan over them, from now on."""
        waypoints = parse_interpoints(text, self._world)
        if not waypoints.ok:
            return
        self._waypoints = waypoints
        yield ch.TOPIC_WAYPOINTS, t_ns, cycle, fg.waypoints_scene(waypoints, t)
        self._last_sequence = None
