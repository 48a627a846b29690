"""The recorded bytes of a JSON message: one encoding, the same bytes as before it."""

from __future__ import annotations

import json
import math

from hypothesis import given
from hypothesis import strategies as st

from robias_console.recording import codec


def _reference(msg: dict) -> bytes:
    """The recording's definition: strict JSON, or strict JSON of the finite copy."""
    try:
        return codec.dumps(msg)
    except ValueError:
        return codec.dumps(codec.finite(msg))


_words = st.sampled_from(["NaN", "Infinity", "-Infinity", "inf", "x/y~z", "é", ""])
_scalars = (st.none() | st.booleans() | st.integers(-10**6, 10**6)
            | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=8) | _words)
_values = st.recursive(_scalars, lambda kids: st.lists(kids, max_size=5)
                       | st.dictionaries(st.text(max_size=4) | _words, kids, max_size=5),
                       max_leaves=30)


@given(st.dictionaries(st.text(max_size=5) | _words, _values, max_size=6))
def test_message_bytes_are_the_strict_encoding_or_its_finite_copy(msg):
    assert codec.message_bytes(msg) == _reference(msg)


def test_a_text_naming_nan_is_kept_as_it_is():
    msg = {"text": "NaN and Infinity", "v": 1.5}
    assert json.loads(codec.message_bytes(msg)) == msg


def test_non_finite_floats_are_marked_and_restored():
    msg = {"sonar": [1.5, math.inf, 2.0], "deep": {"a/b": [-math.inf]}}
    out = codec.loads_message(codec.message_bytes(msg))
    assert out["sonar"][1] == math.inf and out["deep"]["a/b"][0] == -math.inf
    assert out["sonar"][0] == 1.5


_STANDARD = json.JSONEncoder(separators=(",", ":"), allow_nan=True, ensure_ascii=False)


@given(st.dictionaries(st.text(max_size=5) | _words | st.integers(-5, 5), _values, max_size=6))
def test_the_prebuilt_encoder_writes_what_the_standard_encoder_writes(msg):
    assert codec._encode(msg) == _STANDARD.encode(msg)


def test_the_prebuilt_encoder_refuses_what_json_cannot_hold():
    import pytest

    with pytest.raises(TypeError, match="not JSON serializable"):
        codec.message_bytes({"points": {1, 2}})


def _nav_outputs():
    from core.events import NavOutput, NavState, Outcome, Reason
    from core.frames import VelocityCommand
    from core.geometry import Pose

    floats = st.floats(allow_nan=True, allow_infinity=True)
    ints = st.integers(-10**6, 10**6)
    outcome = st.none() | st.builds(Outcome.of, st.sampled_from(list(Reason)),
                                    st.integers(0, 99))
    return st.builds(NavOutput, command=st.builds(VelocityCommand, floats, floats),
                     state=st.sampled_from(list(NavState)), estimate=st.builds(Pose, floats,
                                                                               floats, floats),
                     target=st.none() | ints, waypoint=st.none() | ints,
                     sequence=st.lists(ints, max_size=6).map(tuple), outcome=outcome)


@given(st.integers(0, 10**7), _nav_outputs())
def test_the_output_message_made_directly_is_the_encoded_one_byte_for_byte(cycle, out):
    assert codec.output_bytes(cycle, out) == codec.message_bytes(codec.encode_output(cycle, out))


def test_the_golden_outputs_made_directly_are_the_recorded_bytes():
    from robias_console.recording.golden import RECORDINGS
    from robias_console.recording.reader import read_recording

    rec = read_recording(RECORDINGS / "nominal_leg.mcap")
    for stored in rec.stored:
        out = codec.decode_output(stored.output, [], None)
        assert codec.output_bytes(stored.cycle, out) == stored.output_bytes
