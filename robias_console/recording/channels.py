"""What a RobIAS recording holds: topic names, schema names and the JSON Schemas.

A recording is one MCAP file per session (DESIGN 7). Two kinds of channels:

* **Foxglove channels** (protobuf, Foxglove's well-known schemas) so that the file opens in
  Foxglove as a robot session: ``/laser``, ``/tf``, ``/pose/estimate``, ``/pose/truth``,
  ``/plan``, ``/map``, ``/waypoints``, ``/doors``, ``/log``.
* **Exact channels** (JSON with a JSON Schema) that replay needs bit for bit:
  ``/robias/frame``, ``/robias/command``, ``/robias/output``, ``/robias/event``,
  ``/robias/fix``, ``/robias/truth``. Floats are written with Python's shortest round-trip
  ``repr``, so decoding gives back the very same ``float``; non-finite values are the
  strings ``"inf"``, ``"-inf"``, ``"nan"`` (JSON has no literal for them).

The laser ranges are stored once, exactly, in ``/laser`` (``foxglove.LaserScan.ranges`` is a
protobuf ``double``); ``/robias/frame`` says whether the frame carried a scan and gives its
exact stamp and pose. Every per-cycle message carries the cycle number as its MCAP
``sequence``, which is how the reader joins channels.

>>> TOPIC_FRAME, JSON_SCHEMAS[TOPIC_FRAME]["title"]
('/robias/frame', 'robias.SensorFrame')
"""

from __future__ import annotations

FORMAT_VERSION = 1
"""Integer version of the recording layout; a reader refuses versions it does not know."""

PROFILE = ""
"""MCAP header profile: none of the well-known ones (ros1/ros2) applies."""

META_SESSION = "robias.session"
"""Metadata record written at the start: format version, software version, seed, ..."""

META_END = "robias.end"
"""Metadata record written by ``Recorder.close``: its absence means the file is incomplete."""

ATTACH_WORLD = "world.wld"
ATTACH_INTERPOINTS = "interpoints.txt"
ATTACH_SCENARIO = "scenario.toml"
ATTACH_NAV_CONFIG = "nav_config.json"

# Foxglove (protobuf) channels
TOPIC_LASER = "/laser"
TOPIC_TF = "/tf"
TOPIC_ESTIMATE = "/pose/estimate"
TOPIC_TRUTH_POSE = "/pose/truth"
TOPIC_PLAN = "/plan"
TOPIC_MAP = "/map"
TOPIC_WAYPOINTS = "/waypoints"
TOPIC_DOORS = "/doors"
TOPIC_LOG = "/log"

# Exact (JSON) channels
TOPIC_FRAME = "/robias/frame"
TOPIC_COMMAND = "/robias/command"
TOPIC_OUTPUT = "/robias/output"
TOPIC_EVENT = "/robias/event"
TOPIC_FIX = "/robias/fix"
TOPIC_TRUTH = "/robias/truth"

FRAME_MAP = "map"
FRAME_ODOM = "odom"
FRAME_BASE = "base_link"
FRAME_TRUE_BASE = "true_base_link"

PROTOBUF_TOPICS = {
    TOPIC_LASER: "foxglove.LaserScan",
    TOPIC_TF: "foxglove.FrameTransforms",
    TOPIC_ESTIMATE: "foxglove.PoseInFrame",
    TOPIC_TRUTH_POSE: "foxglove.PoseInFrame",
    TOPIC_PLAN: "foxglove.PosesInFrame",
    TOPIC_MAP: "foxglove.SceneUpdate",
    TOPIC_WAYPOINTS: "foxglove.SceneUpdate",
    TOPIC_DOORS: "foxglove.SceneUpdate",
    TOPIC_LOG: "foxglove.Log",
}
"""Foxglove topic -> protobuf full name of its schema."""

OUTPUT_TOPICS = (TOPIC_OUTPUT, TOPIC_EVENT, TOPIC_FIX)
"""The channels the replay check compares, in the order differences are reported."""

_SCHEMA_URI = "https://json-schema.org/draft/2020-12/schema"

_REAL = {
    "description": "a float; non-finite values as the strings inf, -inf, nan",
    "anyOf": [{"type": "number"}, {"enum": ["inf", "-inf", "nan"]}],
}
_POSE = {
    "type": "object",
    "description": "planar pose: x, y in metres, theta in radians",
    "properties": {"x": {"$ref": "#/$defs/real"}, "y": {"$ref": "#/$defs/real"},
                   "theta": {"$ref": "#/$defs/real"}},
    "required": ["x", "y", "theta"],
    "additionalProperties": False,
}
_ANY = {"description": "any JSON value (event data, simulator objects)"}
_DEFS = {"real": _REAL, "pose": _POSE}


def _schema(title: str, description: str, properties: dict, required: list[str]) -> dict:
    return {
        "$schema": _SCHEMA_URI,
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
        "additionalProperties": False,
        "$defs": _DEFS,
    }


_REF_REAL = {"$ref": "#/$defs/real"}
_REF_POSE = {"$ref": "#/$defs/pose"}
_NULLABLE_INT = {"type": ["integer", "null"]}
_OUTCOME = {
    "type": "object",
    "properties": {"result": {"enum": ["OK", "ERROR"]}, "reason": {"type": "string"},
                   "station": {"type": "integer"}, "message": {"type": "string"}},
    "required": ["result", "reason", "station", "message"],
    "additionalProperties": False,
}

_XY = {"type": "array", "items": _REF_REAL, "minItems": 2, "maxItems": 2}
_TRUTH = {
    "type": "object",
    "description": "sim.simulator.Truth as plain data; dicts keyed by a door centre are "
                   "lists of [[x, y], value] pairs",
    "properties": {
        "time": _REF_REAL,
        "pose": _REF_POSE,
        "odometry": _REF_POSE,
        "bumpers": {"type": "array", "items": {"type": "boolean"}},
        "contacts": {"type": "integer", "minimum": 0},
        "doors": {"type": "array", "items": {
            "type": "array", "prefixItems": [_XY, {"type": "boolean"}], "minItems": 2,
            "maxItems": 2}},
        "door_boxes": {"type": "array", "items": {"type": "array", "minItems": 2,
                                                  "maxItems": 2}},
        "obstacles": {"type": "array", "items": {"type": "object"}},
        "people": {"type": "array", "items": {"type": "array", "items": _REF_REAL}},
    },
    "required": ["time", "pose"],
}

JSON_SCHEMAS: dict[str, dict] = {
    TOPIC_FRAME: _schema(
        "robias.SensorFrame",
        "What the robot reported in one cycle (SI units). The laser ranges of the scan, when "
        "laser is not null, are the /laser message with the same sequence (cycle).",
        {
            "cycle": {"type": "integer", "minimum": 0},
            "time": _REF_REAL,
            "odometry": _REF_POSE,
            "velocity": {"type": "array", "items": _REF_REAL, "minItems": 2, "maxItems": 2},
            "laser": {
                "oneOf": [
                    {"type": "null"},
                    {"type": "object",
                     "properties": {"stamp": _REF_REAL, "pose": _REF_POSE,
                                    "beams": {"type": "integer", "minimum": 0}},
                     "required": ["stamp", "pose", "beams"], "additionalProperties": False},
                ]
            },
            "laser_ok": {"type": "boolean"},
            "sonar": {"oneOf": [{"type": "null"}, {"type": "array", "items": _REF_REAL}]},
            "bumpers": {"type": "array", "items": {"type": "boolean"}},
        },
        ["cycle", "time", "odometry", "velocity", "laser", "laser_ok", "sonar", "bumpers"],
    ),
    TOPIC_COMMAND: _schema(
        "robias.OperatorCommand",
        "An operator command and the cycle at whose start it was applied.",
        {"cycle": {"type": "integer", "minimum": 0}, "kind": {"type": "string"},
         "args": {"type": "object"}},
        ["cycle", "kind", "args"],
    ),
    TOPIC_OUTPUT: _schema(
        "robias.NavOutput",
        "What the navigator answered to the frame of this cycle (events and fixes are on "
        "their own channels).",
        {
            "cycle": {"type": "integer", "minimum": 0},
            "command": {"type": "object", "properties": {"v": _REF_REAL, "w": _REF_REAL},
                        "required": ["v", "w"], "additionalProperties": False},
            "state": {"type": "string"},
            "estimate": _REF_POSE,
            "target": _NULLABLE_INT,
            "waypoint": _NULLABLE_INT,
            "sequence": {"type": "array", "items": {"type": "integer"}},
            "outcome": {"oneOf": [{"type": "null"}, _OUTCOME]},
        },
        ["cycle", "command", "state", "estimate", "target", "waypoint", "sequence", "outcome"],
    ),
    TOPIC_EVENT: _schema(
        "robias.Event",
        "Something the navigator reported; index is its position among the cycle's events.",
        {"cycle": {"type": "integer", "minimum": 0}, "index": {"type": "integer", "minimum": 0},
         "kind": {"type": "string"}, "text": {"type": "string"}, "data": {"type": "object"},
         "event_cycle": {"type": "integer", "description": "Event.cycle when not the cycle"}},
        ["cycle", "index", "kind", "text", "data"],
    ),
    TOPIC_FIX: _schema(
        "robias.LocalizationFix",
        "A position correction: the estimate before and after, and the feature that gave it.",
        {"cycle": {"type": "integer", "minimum": 0}, "point": {"type": "integer"},
         "method": {"type": "string"}, "before": _REF_POSE, "after": _REF_POSE,
         "fix_cycle": {"type": "integer",
                       "description": "LocalizationFix.cycle when not the cycle"}},
        ["cycle", "point", "method", "before", "after"],
    ),
    TOPIC_TRUTH: _schema(
        "robias.Truth",
        "What the simulator knows and the navigator does not, after this cycle's step.",
        {"cycle": {"type": "integer", "minimum": 0}, "truth": _TRUTH},
        ["cycle", "truth"],
    ),
}
"""JSON channel topic -> its JSON Schema (draft 2020-12); ``title`` is the MCAP schema name."""
