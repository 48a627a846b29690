"""Recording: every channel round-trips exactly, and every message conforms to its schema.

The recording is made by the real session loop (simulator + navigator) on the IAS map.
Conformance is checked independently of our reader: protobuf messages are decoded with the
FileDescriptorSet stored in the file's Schema record (a fresh descriptor pool, not the
generated classes), JSON messages are validated against the JSON Schema stored in the file.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from hypothesis import given
from hypothesis import strategies as st
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

from core.frames import LaserScan, SensorFrame
from core.geometry import Pose
from robias_console.paths import default_map_dir
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording.codec import decode_truth
from robias_console.recording.reader import read_recording
from robias_console.recording.writer import Recorder
from robias_console.session import Session

MAX_CYCLES = 400


def record_session(path, scenario=None, seed=None, station=5, door=None):
    """Run the real session loop with a recorder; return (records, session)."""
    session = Session(scenario_path=scenario, seed=seed)
    records = []
    session.add_listener(records.append)
    recorder = Recorder(path, session.meta, world=session.world, waypoints=session.waypoints)
    session.add_listener(recorder.write)
    session.goto(station)
    for _ in range(MAX_CYCLES):
        if session.cycle == 3 and door is not None:
            session.set_door(door, False)
        rec = session.step()
        if rec.output.outcome is not None:
            break
    session.resume(False, source="guide")  # as the tour-guide socket sends it
    for _ in range(5):
        session.step()
    recorder.close(session.outcomes)
    return records, session


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    # a scenario with obstacles, people and a door that changes, so every field has content
    records, session = record_session(path, scenario=default_map_dir() / "scenarios" /
                                      "tour_mix.toml", door=(1.8, 8.35))
    assert records[-1].truth.obstacles and records[-1].truth.people
    return path, records, session


def raw_messages(path):
    """(schemas by id, channels by id, messages) read with mcap's plain stream reader."""
    schemas, chans, msgs = {}, {}, []
    for r in StreamReader(open(path, "rb"), validate_crcs=True).records:
        if isinstance(r, Schema):
            schemas[r.id] = r
        elif isinstance(r, Channel):
            chans[r.id] = r
        elif isinstance(r, Message):
            msgs.append(r)
    return schemas, chans, msgs


# --- a small JSON Schema validator (the subset of draft 2020-12 our schemas use) -----------
def validate(value, schema, root, path="$"):
    if "$ref" in schema:
        ref = schema["$ref"]
        assert ref.startswith("#/$defs/"), ref
        return validate(value, root["$defs"][ref.split("/")[-1]], root, path)
    if "anyOf" in schema:
        errs = [validate(value, s, root, path) for s in schema["anyOf"]]
        return None if any(e is None for e in errs) else f"{path}: matches no anyOf: {errs}"
    if "oneOf" in schema:
        errs = [validate(value, s, root, path) for s in schema["oneOf"]]
        n = sum(e is None for e in errs)
        return None if n == 1 else f"{path}: matches {n} of oneOf: {errs}"
    if "enum" in schema and value not in schema["enum"]:
        return f"{path}: {value!r} not in {schema['enum']}"
    if "type" in schema:
        types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        checks = {"object": lambda v: isinstance(v, dict),
                  "array": lambda v: isinstance(v, list),
                  "string": lambda v: isinstance(v, str),
                  "boolean": lambda v: isinstance(v, bool),
                  "null": lambda v: v is None,
                  "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
                  "number": lambda v: isinstance(v, int | float) and not isinstance(v, bool)}
        if not any(checks[t](value) for t in types):
            return f"{path}: {value!r} is not {types}"
    if isinstance(value, int | float) and "minimum" in schema and value < schema["minimum"]:
        return f"{path}: {value} < {schema['minimum']}"
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                return f"{path}: missing {key}"
        for key, v in value.items():
            if key in props:
                err = validate(v, props[key], root, f"{path}.{key}")
                if err:
                    return err
            elif schema.get("additionalProperties", True) is False:
                return f"{path}: unexpected {key}"
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0) or len(value) > schema.get("maxItems", 1e9):
            return f"{path}: {len(value)} items"
        for i, v in enumerate(value):
            if i < len(schema.get("prefixItems", [])):
                err = validate(v, schema["prefixItems"][i], root, f"{path}[{i}]")
                if err:
                    return err
            elif "items" in schema:
                err = validate(v, schema["items"], root, f"{path}[{i}]")
                if err:
                    return err
    return None


def test_every_json_channel_has_messages(recorded):
    rec = read_recording(recorded[0])
    for topic in ch.JSON_SCHEMAS:
        assert rec.channel_counts[topic] > 0, topic


def test_frames_round_trip_bit_exact(recorded):
    path, records, _ = recorded
    rec = read_recording(path)
    assert [c.cycle for c in rec.cycles] == [r.cycle for r in records]
    for got, want in zip(rec.cycles, records, strict=True):
        a, b = got.frame, want.frame
        assert (a.cycle, a.time, a.odometry, a.velocity, a.laser_ok, a.bumpers) == \
            (b.cycle, b.time, b.odometry, b.velocity, b.laser_ok, b.bumpers)
        assert (a.sonar is None) == (b.sonar is None)
        if b.sonar is not None:
            assert a.sonar.tobytes() == np.asarray(b.sonar, dtype=float).tobytes()
        assert (a.laser is None) == (b.laser is None)
        if b.laser is not None:
            assert (a.laser.stamp, a.laser.pose) == (b.laser.stamp, b.laser.pose)
            assert a.laser.ranges.tobytes() == np.asarray(b.laser.ranges, dtype=float).tobytes()


def test_outputs_events_and_fixes_round_trip_exactly(recorded):
    path, records, _ = recorded
    rec = read_recording(path)
    for got, want in zip(rec.cycles, records, strict=True):
        g, w = got.output, want.output
        assert (g.command, g.state, g.estimate, g.target, g.waypoint, g.sequence, g.outcome,
                g.fix) == (w.command, w.state, w.estimate, w.target, w.waypoint, w.sequence,
                           w.outcome, w.fix)
        assert [(e.cycle, e.kind, e.text, codec.plain(e.data)) for e in g.events] == \
            [(e.cycle, e.kind, e.text, codec.plain(e.data)) for e in w.events]


def test_commands_round_trip_with_their_cycle(recorded):
    path, records, _ = recorded
    rec = read_recording(path)
    got = [(cy.cycle, c.kind, c.args) for cy in rec.cycles for c in cy.commands]
    want = [(r.cycle, c.kind, codec.plain(c.args)) for r in records for c in r.commands]
    assert got == want
    assert [c for cy in rec.cycles for c in cy.commands] == \
        [c for r in records for c in r.commands]
    assert {k for _, k, _ in got} >= {"goto", "door", "resume"}


def test_a_command_keeps_who_sent_it(recorded):
    rec = read_recording(recorded[0])
    sources = {(c.kind, c.source) for cy in rec.cycles for c in cy.commands}
    assert ("goto", "operator") in sources and ("resume", "guide") in sources


def test_truth_round_trips_as_json(recorded):
    path, records, _ = recorded
    rec = read_recording(path)
    for got, want in zip(rec.stored, records, strict=True):
        assert got.truth == codec.encode_truth(want.truth)


def test_truth_decodes_back_to_the_simulator_type(recorded):
    path, records, _ = recorded
    rec = read_recording(path)
    for got, stored, want in zip(rec.cycles, rec.stored, records, strict=True):
        assert got.truth == want.truth
        assert decode_truth(stored.truth) == want.truth


def test_session_meta_travels_in_the_file(recorded):
    path, _, session = recorded
    rec = read_recording(path)
    assert rec.session_meta() == session.meta
    assert rec.format_version == ch.FORMAT_VERSION
    assert rec.complete and rec.problem is None
    assert rec.outcomes == session.outcomes


def test_every_protobuf_message_decodes_with_the_schema_in_the_file(recorded):
    schemas, chans, msgs = raw_messages(recorded[0])
    pool = descriptor_pool.DescriptorPool()
    classes = {}
    for s in schemas.values():
        if s.encoding == "protobuf":
            fds = descriptor_pb2.FileDescriptorSet.FromString(s.data)
            for f in fds.file:
                try:
                    pool.Add(f)
                except TypeError:  # already added (shared dependency)
                    pass
            classes[s.id] = message_factory.GetMessageClass(pool.FindMessageTypeByName(s.name))
    seen = set()
    for m in msgs:
        c = chans[m.channel_id]
        if c.message_encoding != "protobuf":
            continue
        msg = classes[c.schema_id].FromString(m.data)
        seen.add(schemas[c.schema_id].name)
        name = schemas[c.schema_id].name
        if name == "foxglove.LaserScan":
            assert msg.HasField("timestamp") and msg.HasField("pose")
            assert msg.pose.HasField("position") and msg.pose.HasField("orientation")
            assert msg.pose.orientation.w == 1.0 and msg.pose.position.x == 0.0
            assert len(msg.ranges) == 361 and msg.frame_id == ch.FRAME_BASE
            assert msg.start_angle == pytest.approx(-math.pi / 2)
        elif name in ("foxglove.PoseInFrame",):
            assert msg.HasField("timestamp") and msg.HasField("pose") and msg.frame_id
            q = msg.pose.orientation
            assert q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2 == pytest.approx(1.0)
        elif name == "foxglove.PosesInFrame":
            assert msg.HasField("timestamp") and msg.frame_id == ch.FRAME_MAP
            assert all(p.HasField("position") and p.HasField("orientation") for p in msg.poses)
        elif name == "foxglove.FrameTransforms":
            assert len(msg.transforms) >= 2
            for t in msg.transforms:
                assert t.HasField("timestamp") and t.HasField("translation")
                assert t.HasField("rotation") and t.parent_frame_id and t.child_frame_id
        elif name == "foxglove.SceneUpdate":
            assert msg.entities
            for e in msg.entities:
                assert e.HasField("timestamp") and e.HasField("lifetime") and e.frame_id
                for prim in list(e.lines) + list(e.spheres) + list(e.cubes) + list(e.texts):
                    assert prim.HasField("pose") and prim.HasField("color")
                    assert prim.pose.HasField("orientation")
        elif name == "foxglove.Log":
            assert msg.HasField("timestamp") and msg.message and msg.name and msg.level > 0
    assert seen == set(ch.PROTOBUF_TOPICS.values())


def test_every_json_message_validates_against_the_schema_in_the_file(recorded):
    schemas, chans, msgs = raw_messages(recorded[0])
    for s in schemas.values():
        if s.encoding == "jsonschema":
            assert json.loads(s.data) == ch.JSON_SCHEMAS[
                next(c.topic for c in chans.values() if c.schema_id == s.id)]
    n = 0
    for m in msgs:
        c = chans[m.channel_id]
        if c.message_encoding != "json":
            continue
        schema = json.loads(schemas[c.schema_id].data)
        err = validate(json.loads(m.data), schema, schema)
        assert err is None, f"{c.topic}: {err}"
        n += 1
    assert n > 0


def test_validator_rejects_a_non_conforming_message():
    schema = ch.JSON_SCHEMAS[ch.TOPIC_OUTPUT]
    good = {"cycle": 1, "command": {"v": 0.25, "w": 0.0}, "state": "ready",
            "estimate": {"x": 0.0, "y": 0.0, "theta": 0.0}, "sequence": []}
    assert validate(good, schema, schema) is None
    bad = good | {"command": {"v": "fast", "w": 0.0}}
    assert validate(bad, schema, schema) is not None
    assert validate(good | {"target": None}, schema, schema) is not None


def test_messages_carry_the_cycle_as_sequence_and_simulated_log_time(recorded):
    _, chans, msgs = raw_messages(recorded[0])
    frames = [m for m in msgs if chans[m.channel_id].topic == ch.TOPIC_FRAME]
    for m in frames:
        d = json.loads(m.data)
        assert m.sequence == d["cycle"]
        assert m.log_time == round(d["time"] * 1e9)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_any_float_survives_the_json_codec_bit_for_bit(x):
    y = codec.unreal(codec.loads_message(codec.message_bytes({"a": [{"x": x}]}))["a"][0]["x"])
    assert (math.isnan(x) and math.isnan(y)) or \
        np.float64(x).tobytes() == np.float64(y).tobytes()


@given(st.recursive(st.none() | st.booleans() | st.integers() | st.text() |
                    st.floats(allow_nan=False),
                    lambda kids: st.lists(kids, max_size=4) |
                    st.tuples(kids, kids) |
                    st.dictionaries(st.text(max_size=5), kids, max_size=4), max_leaves=20))
def test_plain_data_survives_a_json_message_with_its_infinities(value):
    p = {"data": codec.plain(value)}
    data = codec.message_bytes(p)
    json.loads(data, parse_constant=_no_constants)  # strict JSON: no Infinity/NaN literals
    assert codec.loads_message(data) == p


def _no_constants(name):
    raise AssertionError(f"non-standard JSON literal {name}")


def foxglove_schema_errors(schema, path="$"):
    """What Foxglove's JSON Schema -> datatypes conversion (mcap-support) would refuse:
    it needs an object with "properties" whose every field has one plain "type" (boolean,
    string, number, integer, object with properties, or array whose items have such a type)
    and no $ref/anyOf/oneOf (oneOf only for numeric constants)."""
    errors = []
    if schema.get("type") != "object" or not isinstance(schema.get("properties"), dict):
        return [f"{path}: not an object with properties"]
    for name, field in schema["properties"].items():
        where = f"{path}.{name}"
        if any(k in field for k in ("$ref", "anyOf", "oneOf", "allOf")):
            errors.append(f"{where}: $ref/anyOf/oneOf/allOf")
            continue
        t = field.get("type")
        if t == "object":
            errors += foxglove_schema_errors(field, where)
        elif t == "array":
            items = field.get("items", {})
            if items.get("type") == "object":
                errors += foxglove_schema_errors(items, f"{where}[]")
            elif items.get("type") not in ("boolean", "string", "number", "integer"):
                errors.append(f"{where}[]: item type {items.get('type')!r}")
        elif t not in ("boolean", "string", "number", "integer"):
            errors.append(f"{where}: type {t!r}")
    return errors


@pytest.mark.parametrize("topic", list(ch.JSON_SCHEMAS))
def test_json_schemas_are_in_the_subset_foxglove_reads(topic):
    assert foxglove_schema_errors(ch.JSON_SCHEMAS[topic]) == []


def test_the_foxglove_subset_check_finds_a_nullable_field():
    schema = {"type": "object", "properties": {"t": {"type": ["integer", "null"]}}}
    assert foxglove_schema_errors(schema) != []


def test_indexed_readers_see_every_message_through_the_summary(recorded):
    """What Foxglove does: seek to the summary, use chunk and message indexes, decode."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    rec = read_recording(recorded[0])
    with open(recorded[0], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes
        counts = summary.statistics.channel_message_counts
        by_topic = {c.topic: counts.get(cid, 0) for cid, c in summary.channels.items()}
        assert by_topic == rec.channel_counts
        n = 0
        for _schema, channel, _message, decoded in reader.iter_decoded_messages(
                topics=list(ch.PROTOBUF_TOPICS)):
            assert type(decoded).DESCRIPTOR.full_name == ch.PROTOBUF_TOPICS[channel.topic]
            n += 1
        assert n == sum(rec.channel_counts[t] for t in ch.PROTOBUF_TOPICS)
        names = {a.name for a in reader.iter_attachments()}
        assert names == {ch.ATTACH_WORLD, ch.ATTACH_INTERPOINTS, ch.ATTACH_SCENARIO,
                         ch.ATTACH_NAV_CONFIG}


def test_json_messages_pass_a_full_json_schema_validator(recorded):
    """With ``jsonschema`` installed (not in the venv by default), the real validator too."""
    jsonschema = pytest.importorskip("jsonschema")
    schemas, chans, msgs = raw_messages(recorded[0])
    for m in msgs:
        c = chans[m.channel_id]
        if c.message_encoding == "json":
            schema = json.loads(schemas[c.schema_id].data)
            jsonschema.Draft202012Validator.check_schema(schema)
            jsonschema.validate(json.loads(m.data), schema,
                                cls=jsonschema.Draft202012Validator)


_floats = st.floats(allow_nan=False, allow_infinity=True, width=64)
_poses = st.builds(Pose, _floats, _floats, _floats)


@given(cycle=st.integers(0, 10**6), time=_floats, odo=_poses,
       vel=st.tuples(_floats, _floats), laser_ok=st.booleans(),
       ranges=st.none() | st.lists(_floats, min_size=1, max_size=361),
       stamp=_floats, scan_pose=_poses, sonar=st.none() | st.lists(_floats, min_size=16,
                                                                     max_size=16),
       bumpers=st.lists(st.booleans(), min_size=10, max_size=10))
def test_any_sensor_frame_survives_the_frame_codec(cycle, time, odo, vel, laser_ok, ranges,
                                                   stamp, scan_pose, sonar, bumpers):
    laser = None if ranges is None else LaserScan(np.array(ranges), stamp, scan_pose)
    f = SensorFrame(cycle, time, odo, vel, laser, laser_ok,
                    None if sonar is None else np.array(sonar), tuple(bumpers))
    d = codec.loads_message(codec.message_bytes(codec.encode_frame(f)))
    g = codec.decode_frame(d, None if laser is None else np.array(ranges))
    assert (g.cycle, g.time, g.odometry, g.velocity, g.laser_ok, g.bumpers) == \
        (f.cycle, f.time, f.odometry, f.velocity, f.laser_ok, f.bumpers)
    assert (g.sonar is None and f.sonar is None) or g.sonar.tobytes() == f.sonar.tobytes()
    assert (g.laser is None and f.laser is None) or \
        (g.laser.stamp, g.laser.pose, g.laser.ranges.tobytes()) == \
        (f.laser.stamp, f.laser.pose, f.laser.ranges.tobytes())


def test_foxglove_views_agree_with_the_exact_channels(recorded):
    """/tf map->odom->base_link lands on the estimate; /pose/estimate is the estimate."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame

    rec = read_recording(recorded[0])
    est = {c.cycle: c.output.estimate for c in rec.cycles}
    _, chans, msgs = raw_messages(recorded[0])
    n = 0
    for m in msgs:
        topic = chans[m.channel_id].topic
        if topic == ch.TOPIC_TF:
            tfs = {t.child_frame_id: t for t in FrameTransforms.FromString(m.data).transforms}
            a, b = tfs[ch.FRAME_ODOM], tfs[ch.FRAME_BASE]
            ta = 2 * math.atan2(a.rotation.z, a.rotation.w)
            x = a.translation.x + math.cos(ta) * b.translation.x - math.sin(ta) * b.translation.y
            y = a.translation.y + math.sin(ta) * b.translation.x + math.cos(ta) * b.translation.y
            e = est[m.sequence]
            assert (x, y) == pytest.approx((e.x, e.y), abs=1e-9)
            n += 1
        elif topic == ch.TOPIC_ESTIMATE:
            p = PoseInFrame.FromString(m.data).pose
            e = est[m.sequence]
            assert (p.position.x, p.position.y) == (e.x, e.y)
            d = 2 * math.atan2(p.orientation.z, p.orientation.w) - e.theta
            assert abs(math.atan2(math.sin(d), math.cos(d))) < 1e-9
    assert n == len(rec.cycles)
