"""Our types as Foxglove's well-known protobuf messages (``foxglove_schemas_protobuf``).

Protobuf leaves unset nested messages absent, so every nested message Foxglove's schema
has (timestamps, poses with their orientation, colours, sizes, lifetimes) is set
explicitly here. Frames: ``map`` (the world file's frame) -> ``odom`` (where wheel odometry
would put the robot; the transform is the navigator's correction) -> ``base_link``; in
simulation also ``map`` -> ``true_base_link``. Units: metres, radians, seconds.

>>> from core.geometry import Pose
>>> m = pose_in_frame(Pose(1.0, 2.0, 0.0), 1.5, "map")
>>> (m.timestamp.seconds, m.timestamp.nanos, m.pose.orientation.w)
(1, 500000000, 1.0)
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan as FgLaserScan
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose as FgPose
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.duration_pb2 import Duration
from google.protobuf.timestamp_pb2 import Timestamp

from core.events import Event, LocalizationFix, Outcome
from core.frames import LASER_ANGLES, LaserScan
from core.geometry import Pose
from core.interpoints import Waypoints
from core.world import World
from robias_console.record import Command
from robias_console.recording.channels import (
    FRAME_BASE,
    FRAME_MAP,
    FRAME_ODOM,
    FRAME_TRUE_BASE,
)

WALL_COLOR = (0.85, 0.85, 0.85, 1.0)
HIDDEN_WALL_COLOR = (0.5, 0.5, 0.9, 1.0)   # in the map but invisible to some sensor (tables)
STATION_COLOR = (0.2, 0.8, 0.2, 1.0)
POINT_COLOR = (0.9, 0.7, 0.1, 1.0)
EDGE_COLOR = (0.6, 0.6, 0.2, 0.8)
DOOR_OPEN_COLOR = (0.2, 0.7, 0.9, 0.6)
DOOR_CLOSED_COLOR = (0.9, 0.2, 0.2, 0.9)


def timestamp(t: float) -> Timestamp:
    """Simulated time ``t`` (s) as a protobuf Timestamp (nanoseconds rounded)."""
    ns = int(round(t * 1e9))
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


def quaternion(theta: float) -> Quaternion:
    """A rotation by ``theta`` (rad) about +z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(theta / 2.0), w=math.cos(theta / 2.0))


def fg_pose(p: Pose | None = None) -> FgPose:
    """A planar pose as a Foxglove Pose (identity when ``p`` is None)."""
    if p is None:
        return FgPose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=quaternion(0.0))
    return FgPose(position=Vector3(x=float(p.x), y=float(p.y), z=0.0),
                  orientation=quaternion(float(p.theta)))


def _color(rgba: tuple[float, float, float, float]) -> Color:
    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def laser_scan(scan: LaserScan) -> FgLaserScan:
    """A scan in the robot's ``base_link`` frame at its stamp (identity pose, w = 1); ranges
    exact (float64). Foxglove places it through ``/tf`` (``odom -> base_link`` at the stamp is
    the scan's odometric pose). ``inf`` (no return) stays ``inf``: no point is drawn for it.
    """
    ranges = np.asarray(scan.ranges, dtype=float)
    n = len(ranges)
    start, end = (float(LASER_ANGLES[0]), float(LASER_ANGLES[-1])) if n == len(LASER_ANGLES) \
        else (-math.pi / 2, math.pi / 2)
    return FgLaserScan(timestamp=timestamp(scan.stamp), frame_id=FRAME_BASE,
                       pose=fg_pose(), start_angle=start, end_angle=end,
                       ranges=ranges.tolist())


def _transform(t: float, parent: str, child: str, p: Pose) -> FrameTransform:
    return FrameTransform(timestamp=timestamp(t), parent_frame_id=parent, child_frame_id=child,
                          translation=Vector3(x=float(p.x), y=float(p.y), z=0.0),
                          rotation=quaternion(float(p.theta)))


def map_to_odom(estimate: Pose, odometry: Pose) -> Pose:
    """The pose of the odometry frame in the map: ``estimate`` composed with ``odometry``^-1."""
    dth = estimate.theta - odometry.theta
    c, s = math.cos(dth), math.sin(dth)
    return Pose(estimate.x - (c * odometry.x - s * odometry.y),
                estimate.y - (s * odometry.x + c * odometry.y), dth)


def frame_transforms(t: float, estimate: Pose, odometry: Pose,
                     truth: Pose | None = None) -> FrameTransforms:
    """``map -> odom -> base_link`` from estimate and odometry; ``map -> true_base_link``."""
    tfs = [_transform(t, FRAME_MAP, FRAME_ODOM, map_to_odom(estimate, odometry)),
           _transform(t, FRAME_ODOM, FRAME_BASE, odometry)]
    if truth is not None:
        tfs.append(_transform(t, FRAME_MAP, FRAME_TRUE_BASE, truth))
    return FrameTransforms(transforms=tfs)


def pose_in_frame(p: Pose, t: float, frame_id: str = FRAME_MAP) -> PoseInFrame:
    return PoseInFrame(timestamp=timestamp(t), frame_id=frame_id, pose=fg_pose(p))


def plan(t: float, sequence: Iterable[int], waypoints: Waypoints) -> PosesInFrame:
    """The planned waypoint sequence as poses in ``map``, each facing the next point."""
    pts = [waypoints.points[n] for n in sequence if n in waypoints.points]
    poses = []
    for i, p in enumerate(pts):
        if i + 1 < len(pts):
            theta = math.atan2(pts[i + 1].y - p.y, pts[i + 1].x - p.x)
        else:
            theta = p.final_angle
        poses.append(fg_pose(Pose(p.x, p.y, theta)))
    return PosesInFrame(timestamp=timestamp(t), frame_id=FRAME_MAP, poses=poses)


def _entity(t: float, eid: str, **primitives) -> SceneEntity:
    return SceneEntity(timestamp=timestamp(t), frame_id=FRAME_MAP, id=eid,
                       lifetime=Duration(seconds=0, nanos=0), frame_locked=False, **primitives)


def _lines(segments: np.ndarray, rgba, thickness: float) -> LinePrimitive:
    pts = [Point3(x=float(v[0]), y=float(v[1]), z=0.0) for v in segments.reshape(-1, 2)]
    return LinePrimitive(type=LinePrimitive.Type.LINE_LIST, pose=fg_pose(), thickness=thickness,
                         scale_invariant=True, points=pts, color=_color(rgba))


def world_scene(world: World, t: float = 0.0) -> SceneUpdate:
    """The walls as line lists: one entity for walls every sensor sees, one for the others."""
    seen = np.asarray(world.laser_visible) & np.asarray(world.sonar_visible)
    entities = [_entity(t, "walls", lines=[_lines(world.segments[seen], WALL_COLOR, 2.0)])]
    if (~seen).any():
        entities.append(_entity(t, "hidden", lines=[_lines(world.segments[~seen],
                                                           HIDDEN_WALL_COLOR, 1.5)]))
    return SceneUpdate(deletions=[], entities=entities)


def _text(x: float, y: float, text: str, rgba) -> TextPrimitive:
    return TextPrimitive(pose=fg_pose(Pose(x, y + 0.25, 0.0)), billboard=True, font_size=12.0,
                         scale_invariant=True, color=_color(rgba), text=text)


def _door_cube(x: float, y: float, horizontal: bool, open_: bool) -> CubePrimitive:
    size = Vector3(x=0.9, y=0.1, z=0.3) if horizontal else Vector3(x=0.1, y=0.9, z=0.3)
    return CubePrimitive(pose=fg_pose(Pose(x, y, 0.0)), size=size,
                         color=_color(DOOR_OPEN_COLOR if open_ else DOOR_CLOSED_COLOR))


def waypoints_scene(waypoints: Waypoints, t: float = 0.0) -> SceneUpdate:
    """Stations and intermediate points as labelled spheres, the edges as a line list."""
    spheres, texts = [], []
    for n, p in sorted(waypoints.points.items()):
        rgba = STATION_COLOR if p.is_station or p.is_start else POINT_COLOR
        d = 0.25 if p.is_station or p.is_start else 0.15
        spheres.append(SpherePrimitive(pose=fg_pose(Pose(p.x, p.y, 0.0)),
                                       size=Vector3(x=d, y=d, z=d), color=_color(rgba)))
        texts.append(_text(p.x, p.y, str(n), rgba))
    segs = [(waypoints.points[e.a].x, waypoints.points[e.a].y,
             waypoints.points[e.b].x, waypoints.points[e.b].y)
            for e in waypoints.edges if e.a in waypoints.points and e.b in waypoints.points]
    entities = [_entity(t, "points", spheres=spheres, texts=texts)]
    if segs:
        entities.append(_entity(t, "edges", lines=[_lines(np.asarray(segs, dtype=float),
                                                          EDGE_COLOR, 1.0)]))
    return SceneUpdate(deletions=[], entities=entities)


def doors_scene(waypoints: Waypoints, states: dict[tuple[float, float], bool],
                t: float) -> SceneUpdate:
    """The doors of the waypoint graph as boxes, blue when open, red when closed.

    ``states`` maps a DOOR centre (m) to open; doors it does not name are drawn open.
    """
    cubes, seen = [], set()
    for e in waypoints.edges:
        if e.door is None or (e.door.x, e.door.y) in seen:
            continue
        seen.add((e.door.x, e.door.y))
        open_ = bool(states.get((e.door.x, e.door.y), True))
        cubes.append(_door_cube(e.door.x, e.door.y, e.door.orientation.value == "HORIZONTAL",
                                open_))
    return SceneUpdate(deletions=[], entities=[_entity(t, "doors", cubes=cubes)])


def log(t: float, level: int, name: str, message: str) -> Log:
    return Log(timestamp=timestamp(t), level=level, message=message, name=name, file="", line=0)


_WARN_KINDS = ("blocked", "closed", "lost", "missing", "bump", "error", "stuck", "invalid")


def event_log(t: float, e: Event) -> Log:
    level = Log.Level.WARNING if any(w in e.kind.lower() for w in _WARN_KINDS) \
        else Log.Level.INFO
    return log(t, level, "navigator", f"[{e.kind}] {e.text}")


def fix_log(t: float, fix: LocalizationFix) -> Log:
    return log(t, Log.Level.INFO, "localization",
               f"fix at point {fix.point} by {fix.method}: corrected {fix.correction_m:.3f} m")


def outcome_log(t: float, o: Outcome) -> Log:
    level = Log.Level.INFO if o.ok else Log.Level.ERROR
    return log(t, level, "navigator",
               f"{o.result.value} {o.reason.value} (station {o.station}): {o.message}")


def short(value: object) -> str:
    """A command argument in a few words: a loaded file by its number of lines."""
    if isinstance(value, str) and "\n" in value:
        return f"({value.count(chr(10)) + 1} lines)"
    return str(value)


def args_text(args: dict) -> str:
    """A command's arguments as ``key=value`` words, each value :func:`short`."""
    return " ".join(f"{k}={short(v)}" for k, v in args.items())


def command_log(t: float, cmd: Command) -> Log:
    """A command as a log line, named for who sent it (``operator``, ``guide``)."""
    return log(t, Log.Level.INFO, cmd.source, f"{cmd.kind} {args_text(cmd.args)}".strip())
