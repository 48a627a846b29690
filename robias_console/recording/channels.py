"""What a RobIAS recording holds: topic names, schema names and the JSON Schemas.

A recording is one MCAP file per session (DESIGN 7). Two kinds of channels:

* **Foxglove channels** (protobuf, Foxglove's well-known schemas) so that the file opens in
  Foxglove as a robot session: ``/laser``, ``/tf``, ``/pose/estimate``, ``/pose/truth``,
  ``/plan``, ``/map``, ``/waypoints``, ``/doors``, ``/log``.
* **Exact channels** (JSON with a JSON Schema) that replay needs bit for bit:
  ``/robias/frame``, ``/robias/command``, ``/robias/output``, ``/robias/event``,
  ``/robias/fix``, ``/robias/truth``. Floats are written with Python's shortest round-trip
  ``repr``, so decoding gives back the very same ``float``; JSON has no literal for
  infinities, so a non-finite float is written as 0.0 and named, with its value, in the
  message's ``nonfinite`` object.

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

# The schemas keep to the subset of JSON Schema that Foxglove turns into datatypes: every
# property has exactly one "type"; objects list their "properties"; arrays give "items" with
# a "type"; no $ref, oneOf, anyOf or "null". Absent values (no scan, no target) are left out
# of the message instead of being null; non-finite floats are written as 0.0 and named in the
# message's "nonfinite" object (see robias_console.recording.codec.finite).


def _num(description: str = "") -> dict:
    return {"type": "number", "description": description} if description else {"type": "number"}


def _int(minimum: int | None = None, description: str = "") -> dict:
    d: dict = {"type": "integer"}
    if minimum is not None:
        d["minimum"] = minimum
    if description:
        d["description"] = description
    return d


def _obj(properties: dict, required: list[str], description: str = "",
         additional: bool | dict = False) -> dict:
    d = {"type": "object", "properties": properties, "required": required,
         "additionalProperties": additional}
    if description:
        d["description"] = description
    return d


def _pose(description: str = "planar pose: x, y in metres, theta in radians") -> dict:
    return _obj({"x": _num(), "y": _num(), "theta": _num()}, ["x", "y", "theta"], description)


def _array(items: dict, n: int | None = None, description: str = "") -> dict:
    d: dict = {"type": "array", "items": items}
    if n is not None:
        d["minItems"] = d["maxItems"] = n
    if description:
        d["description"] = description
    return d


def _free(description: str) -> dict:
    """An object whose keys are not fixed (event data, command arguments)."""
    return {"type": "object", "properties": {}, "description": description}


_NONFINITE = {
    "type": "object",
    "properties": {},
    "additionalProperties": {"type": "string", "enum": ["inf", "-inf", "nan"]},
    "description": "the non-finite floats of this message: JSON Pointer of the field (such "
                   "as /sonar/3) -> inf, -inf or nan; the field itself holds 0.0",
}


def _schema(title: str, description: str, properties: dict, required: list[str]) -> dict:
    return {"$schema": _SCHEMA_URI, "title": title, "description": description,
            **_obj(properties | {"nonfinite": _NONFINITE}, required)}


_OUTCOME = _obj({"result": {"type": "string", "enum": ["OK", "ERROR"]},
                 "reason": {"type": "string"}, "station": _int(),
                 "message": {"type": "string"}},
                ["result", "reason", "station", "message"],
                "the answer to GoTo/Resume; absent in the cycles without one")

_TRUTH = _obj(
    {
        "time": _num("simulated time (s)"),
        "pose": _pose("true robot pose"),
        "odometry": _pose("the odometric pose of the frame"),
        "bumpers": _array({"type": "boolean"}),
        "contacts": _int(0, "collisions begun since the start"),
        "doors": _array(_obj({"x": _num(), "y": _num(), "open": {"type": "boolean"}},
                             ["x", "y", "open"]), description="door centre (m) and state"),
        "door_boxes": _array(_obj({"x": _num(), "y": _num(), "box": _array(_num(), 4)},
                                  ["x", "y", "box"]),
                             description="door centre (m) and the gap box it closes"),
        "obstacles": _array(_obj({"id": _int(), "kind": {"type": "string"},
                                  "geometry": _array(_num()), "laser": {"type": "boolean"},
                                  "sonar": {"type": "boolean"}, "name": {"type": "string"}},
                                 ["id", "kind", "geometry", "laser", "sonar", "name"])),
        "people": _array(_obj({"x": _num(), "y": _num(), "r": _num()}, ["x", "y", "r"])),
    },
    ["time", "pose", "odometry", "bumpers", "contacts", "doors", "door_boxes", "obstacles",
     "people"],
    "core.truth.Truth (a later simulator may add fields; readers ignore what they do not know)",
    additional=True,
)

JSON_SCHEMAS: dict[str, dict] = {
    TOPIC_FRAME: _schema(
        "robias.SensorFrame",
        "What the robot reported in one cycle (SI units). When the frame carried a scan, its "
        "ranges are the /laser message with the same sequence (cycle); laser and sonar are "
        "absent when the frame has none.",
        {
            "cycle": _int(0),
            "time": _num("simulated time after the step (s)"),
            "odometry": _pose(),
            "velocity": _array(_num(), 2, "measured v (m/s) and w (rad/s)"),
            "laser": _obj({"stamp": _num(), "pose": _pose("odometric pose of the scan"),
                           "beams": _int(0)}, ["stamp", "pose", "beams"]),
            "laser_ok": {"type": "boolean"},
            "sonar": _array(_num(), description="16 ranges (m); no echo is inf"),
            "bumpers": _array({"type": "boolean"}),
        },
        ["cycle", "time", "odometry", "velocity", "laser_ok", "bumpers"],
    ),
    TOPIC_COMMAND: _schema(
        "robias.OperatorCommand",
        "A command and the cycle at whose start it was applied; source is who sent it "
        "(absent: the operator).",
        {"cycle": _int(0), "kind": {"type": "string"},
         "args": _free("the command's arguments (station, proceed, x/y/open)"),
         "source": {"type": "string", "description": "who sent it: operator (when absent) "
                    "or guide (the tour-guide program)"}},
        ["cycle", "kind", "args"],
    ),
    TOPIC_OUTPUT: _schema(
        "robias.NavOutput",
        "What the navigator answered to the frame of this cycle (events and fixes are on "
        "their own channels); target, waypoint and outcome are absent when None.",
        {
            "cycle": _int(0),
            "command": _obj({"v": _num("m/s"), "w": _num("rad/s")}, ["v", "w"]),
            "state": {"type": "string"},
            "estimate": _pose(),
            "target": _int(),
            "waypoint": _int(),
            "sequence": _array(_int()),
            "outcome": _OUTCOME,
        },
        ["cycle", "command", "state", "estimate", "sequence"],
    ),
    TOPIC_EVENT: _schema(
        "robias.Event",
        "Something the navigator reported; index is its position among the cycle's events.",
        {"cycle": _int(0), "index": _int(0), "kind": {"type": "string"},
         "text": {"type": "string"}, "data": _free("the event's data"),
         "event_cycle": _int(0, "Event.cycle when not the cycle")},
        ["cycle", "index", "kind", "text", "data"],
    ),
    TOPIC_FIX: _schema(
        "robias.LocalizationFix",
        "A position correction: the estimate before and after, and the feature that gave it.",
        {"cycle": _int(0), "point": _int(), "method": {"type": "string"},
         "before": _pose(), "after": _pose(),
         "fix_cycle": _int(0, "LocalizationFix.cycle when not the cycle")},
        ["cycle", "point", "method", "before", "after"],
    ),
    TOPIC_TRUTH: _schema(
        "robias.Truth",
        "What the simulator knows and the navigator does not, after this cycle's step.",
        {"cycle": _int(0), "truth": _TRUTH},
        ["cycle", "truth"],
    ),
}
"""JSON channel topic -> its JSON Schema (draft 2020-12); ``title`` is the MCAP schema name."""
