"""The replay check compares the recorded messages as bytes and decodes them only to name a
difference: one byte changed in a compact message is still the first difference, the same
values written with other spacing are no difference, a message that does not decode is a
clear error (exit 2), and reading lazily gives the very same cycles.

Each test tampers with a golden recording (``recordings/nominal_leg.mcap``, 318 cycles).
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from robias_console.cli import app
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording.check import ReplayError, check, resimulate
from robias_console.recording.reader import RecordingError, read_recording
from tests.recordinghelpers import rewrite

GOLDEN = Path(__file__).resolve().parent.parent / "recordings" / "nominal_leg.mcap"


def _next_digit(data: bytes, key: bytes) -> tuple[bytes, int]:
    """``data`` with the first decimal digit after ``key`` (e.g. ``b'"x":'``) changed to
    another digit, and the position changed."""
    at = data.index(key) + len(key)
    i = data.index(b".", at) + 1
    digit = data[i] - ord("0")
    assert 0 <= digit <= 9, data
    return data[:i] + bytes([ord("0") + (digit + 1) % 10]) + data[i + 1:], i


def _golden_cycle(pred):
    return next(s for s in read_recording(GOLDEN, lazy=True).stored if pred(s))


def test_one_byte_changed_in_a_compact_output_is_the_first_difference(tmp_path):
    recorded = {}

    def one_byte(topic, seq, data):
        if topic == ch.TOPIC_OUTPUT and seq == 150:
            recorded["bytes"], _ = _next_digit(data, b'"estimate":{"x":')
            return recorded["bytes"]
        return data

    rec = read_recording(rewrite(GOLDEN, tmp_path / "bad.mcap", message=one_byte), lazy=True)
    d = check(rec).difference
    assert (d.cycle, d.channel, d.field) == (150, ch.TOPIC_OUTPUT, "estimate.x")
    assert d.recorded == json.loads(recorded["bytes"])["estimate"]["x"] != d.now


def test_one_byte_changed_in_a_fix_is_the_first_difference(tmp_path):
    fix_cycle = _golden_cycle(lambda s: s.fix_bytes is not None).cycle

    def one_byte(topic, seq, data):
        if topic == ch.TOPIC_FIX and seq == fix_cycle:
            return _next_digit(data, b'"after":{"x":')[0]
        return data

    d = check(read_recording(rewrite(GOLDEN, tmp_path / "bad.mcap", message=one_byte),
                             lazy=True)).difference
    assert (d.cycle, d.channel, d.field) == (fix_cycle, ch.TOPIC_FIX, "after.x")


def test_an_event_missing_from_a_cycle_is_the_first_difference(tmp_path):
    def drop_last_of_cycle_0(topic, seq, data):
        if topic == ch.TOPIC_EVENT and seq == 0 and json.loads(data)["index"] == 4:
            return None
        return data

    d = check(read_recording(rewrite(GOLDEN, tmp_path / "bad.mcap",
                                     message=drop_last_of_cycle_0), lazy=True)).difference
    assert (d.cycle, d.channel, d.field, d.recorded) == (0, ch.TOPIC_EVENT, "[4]", "<absent>")


def test_the_same_values_written_with_other_spacing_are_no_difference(tmp_path):
    def spaced(topic, seq, data):
        if topic in (ch.TOPIC_OUTPUT, ch.TOPIC_EVENT, ch.TOPIC_FIX):
            return json.dumps(json.loads(data), indent=1).encode()
        return data

    rec = read_recording(rewrite(GOLDEN, tmp_path / "spaced.mcap", message=spaced), lazy=True)
    assert rec.stored[0].output_bytes != read_recording(GOLDEN, lazy=True).stored[0].output_bytes
    result = check(rec)
    assert result.ok and result.cycles == len(rec.inputs)


@pytest.fixture(scope="module")
def broken_output(tmp_path_factory):
    """The golden recording with the output of cycle 40 cut in the middle of its JSON."""

    def cut(topic, seq, data):
        return data[: len(data) // 2] if topic == ch.TOPIC_OUTPUT and seq == 40 else data

    return rewrite(GOLDEN, tmp_path_factory.mktemp("broken") / "broken.mcap", message=cut)


def test_a_check_of_an_output_that_does_not_decode_exits_2_naming_cycle_and_channel(
        broken_output):
    result = CliRunner().invoke(app, ["replay", str(broken_output), "--check"])
    assert result.exit_code == 2, result.output
    assert "malformed recording" in result.output
    assert f"cycle 40, {ch.TOPIC_OUTPUT}" in result.output


def test_the_check_raises_a_replay_error_for_an_output_that_does_not_decode(broken_output):
    with pytest.raises(ReplayError, match=f"cycle 40, {ch.TOPIC_OUTPUT}"):
        check(read_recording(broken_output, lazy=True))


def test_reading_whole_refuses_an_output_that_does_not_decode(broken_output):
    with pytest.raises(RecordingError, match=f"malformed recording: cycle 40, {ch.TOPIC_OUTPUT}"):
        read_recording(broken_output)
    result = CliRunner().invoke(app, ["replay", str(broken_output)])
    assert result.exit_code == 2 and "malformed recording" in result.output


def test_a_lazily_read_recording_gives_the_same_cycles_and_messages():
    lazy, whole = read_recording(GOLDEN, lazy=True), read_recording(GOLDEN)
    for a, b in zip(lazy.cycles, whole.cycles, strict=True):
        assert (a.cycle, a.commands, a.output, a.truth) == (b.cycle, b.commands, b.output, b.truth)
        assert codec.encode_frame(a.frame) == codec.encode_frame(b.frame)
        assert (a.frame.laser is None) == (b.frame.laser is None)
        assert a.frame.laser is None or np.array_equal(a.frame.laser.ranges, b.frame.laser.ranges)
    assert lazy.stored == whole.stored and lazy.outcomes == whole.outcomes
    assert [s.outputs for s in lazy.stored] == [s.outputs for s in whole.stored]
    assert lazy.channel_counts == whole.channel_counts


def test_resimulation_finds_one_byte_changed_in_the_truth(tmp_path):
    def one_byte(topic, seq, data):
        if topic == ch.TOPIC_TRUTH and seq == 30:
            return _next_digit(data, b'"pose":{"x":')[0]
        return data

    d = resimulate(read_recording(rewrite(GOLDEN, tmp_path / "bad.mcap", message=one_byte),
                                  lazy=True)).difference
    assert (d.cycle, d.channel, d.field) == (30, ch.TOPIC_TRUTH, "pose.x")


def test_resimulation_finds_one_byte_changed_in_a_frame(tmp_path):
    def one_byte(topic, seq, data):
        if topic == ch.TOPIC_FRAME and seq == 20:
            return _next_digit(data, b'"velocity":[')[0]
        return data

    d = resimulate(read_recording(rewrite(GOLDEN, tmp_path / "bad.mcap", message=one_byte),
                                  lazy=True)).difference
    assert (d.cycle, d.channel, d.field) == (20, ch.TOPIC_FRAME, "velocity[0]")


def test_a_damaged_message_index_fails_mcaps_data_section_crc(tmp_path):
    """The reader steps over the index records without parsing them; their bytes still
    count in the data-section CRC that mcap checks."""
    from robias_console.recording.integrity import _walk

    blob = bytearray(GOLDEN.read_bytes())
    at = next(pos for opcode, pos, end in _walk(bytes(blob)) if opcode == 0x07)
    (length,) = struct.unpack_from("<Q", blob, at + 1)
    blob[at + 9 + length - 1] ^= 0xFF  # the last byte of its last message offset
    path = tmp_path / "index.mcap"
    path.write_bytes(bytes(blob))
    rec = read_recording(path, lazy=True)
    assert not rec.complete
    assert "crc validation failed in DataEnd" in rec.problem
    assert len(rec.inputs) == len(read_recording(GOLDEN, lazy=True).inputs)


def test_every_channel_is_counted_as_the_files_own_statistics_count_it():
    """The Foxglove channels' messages are counted without being kept."""
    from mcap.reader import make_reader

    with open(GOLDEN, "rb") as f:
        summary = make_reader(f).get_summary()
    want = {summary.channels[cid].topic: n
            for cid, n in summary.statistics.channel_message_counts.items()}
    rec = read_recording(GOLDEN, lazy=True)
    assert want[ch.TOPIC_TF] == len(rec.inputs) > 0
    assert {t: n for t, n in rec.channel_counts.items() if n} == want
