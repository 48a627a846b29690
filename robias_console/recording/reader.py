"""Read a recording back into our types, tolerating a file cut short by a kill.

The file is read front to back with mcap's non-seeking stream reader, so a file without
its summary and footer (the writer was killed) still yields everything up to its last
complete chunk; such a recording is reported *incomplete* (``Recording.complete`` is False and
``Recording.problem`` says why) instead of failing.

The cycles come back as the session made them (:class:`robias_console.record.CycleRecord`),
and beside them (``Recording.stored``) the exact messages the replay check compares.

>>> from robias_console.recording.golden import RECORDINGS
>>> rec = read_recording(RECORDINGS / "nominal_leg.mcap")
>>> rec.complete, rec.cycles[0].cycle, rec.cycles[0].commands, rec.outcomes[-1].reason.value
(True, 0, (GoTo(source='operator', station=2),), 'reached')
"""

from __future__ import annotations

import hashlib
import json
import struct
import zlib
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan as FgLaserScan
from google.protobuf.message import DecodeError
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    Message,
    Metadata,
    Schema,
)
from mcap.stream_reader import CRCValidationError, StreamReader, get_chunk_data_stream

from core.events import Outcome
from core.frames import SensorFrame
from robias_console.record import Command, CycleRecord, SessionMeta
from robias_console.recording import channels as ch
from robias_console.recording import codec

_MAGIC = b"\x89MCAP0\r\n"


class RecordingError(Exception):
    """A file that is not a recording we can read: the message says which and why."""


class MalformedMessage(ValueError):
    """A recorded message that does not decode: the message says its cycle, channel and why."""


@dataclass(frozen=True, slots=True)
class StoredCycle:
    """One cycle's exact channels as stored, for the replay check.

    The messages' bytes, exactly as read (events in their index order; ``fix_bytes`` and
    ``truth_bytes`` None when the cycle has none), and their JSON decoded on first use
    (non-finite floats restored): the replay check compares bytes and decodes a message
    only to name the field where it differs.

    Raises
    ------
    MalformedMessage
        From the decoded views (``frame``, ``output``, ``events``, ``fix``, ``truth``), for a
        message that is not the JSON object its channel carries.
    """

    cycle: int
    frame_bytes: bytes
    output_bytes: bytes
    event_bytes: tuple[bytes, ...]
    fix_bytes: bytes | None
    truth_bytes: bytes | None
    _decoded: dict = field(default_factory=dict, compare=False, repr=False)

    def _message(self, topic: str, data: bytes) -> dict:
        try:
            return self._decoded[topic]
        except KeyError:
            pass
        try:
            msg = codec.loads_message(data)
        except (ValueError, UnicodeDecodeError, KeyError, IndexError, TypeError) as exc:
            raise MalformedMessage(f"cycle {self.cycle}, {topic}: {type(exc).__name__}: "
                                   f"{exc}") from None
        self._decoded[topic] = msg
        return msg

    @property
    def frame(self) -> dict:
        return self._message(ch.TOPIC_FRAME, self.frame_bytes)

    @property
    def output(self) -> dict:
        return self._message(ch.TOPIC_OUTPUT, self.output_bytes)

    @property
    def events(self) -> list[dict]:
        events = self._decoded.get(ch.TOPIC_EVENT)
        if events is None:
            events = [self._message(f"{ch.TOPIC_EVENT}[{i}]", b)
                      for i, b in enumerate(self.event_bytes)]
            self._decoded[ch.TOPIC_EVENT] = events
        return events

    @property
    def fix(self) -> dict | None:
        return None if self.fix_bytes is None else self._message(ch.TOPIC_FIX, self.fix_bytes)

    @property
    def truth(self) -> dict | None:
        if self.truth_bytes is None:
            return None
        msg = self._message(ch.TOPIC_TRUTH, self.truth_bytes)
        if not isinstance(msg.get("truth"), dict):
            raise MalformedMessage(f"cycle {self.cycle}, {ch.TOPIC_TRUTH}: no `truth` object")
        return msg["truth"]

    @property
    def outputs(self) -> dict[str, dict | list[dict] | None]:
        """The output channels by topic, as :func:`codec.encode_outputs` gives them."""
        return {ch.TOPIC_OUTPUT: self.output, ch.TOPIC_EVENT: self.events,
                ch.TOPIC_FIX: self.fix}


@dataclass(frozen=True, slots=True)
class CycleInput:
    """What the navigator was handed in one cycle: the commands applied at its start and the
    frame (what the replay check feeds today's navigator)."""

    cycle: int
    frame: SensorFrame
    commands: tuple[Command, ...]


@dataclass(slots=True)
class Recording:
    """A whole recording. ``complete`` is False for a file its writer never closed."""

    path: Path
    format_version: int
    software_version: str
    seed: int | None
    scenario_name: str
    map_dir: str
    world_text: str
    interpoints_text: str
    scenario_text: str
    nav_config: dict
    inputs: list[CycleInput]
    """Each cycle's frame and commands, decoded (what a replay feeds the navigator)."""
    stored: list[StoredCycle]
    """``stored[i]`` holds the exact messages of ``inputs[i]``'s cycle."""
    outcomes: list[Outcome]
    complete: bool
    problem: str | None
    channel_counts: dict[str, int]
    schema_names: dict[str, str]
    start_ns: int
    end_ns: int
    file_size: int
    library: str = ""
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    damage: str | None = None
    """Damage after an intact data section (summary, index, bytes appended): the recording
    was read whole from its data section, but the file is not as written."""
    _cycles: list[CycleRecord] | None = field(default=None, repr=False, compare=False)

    @property
    def cycles(self) -> list[CycleRecord]:
        """The cycles as the session made them (outputs and truth decoded on first use:
        the replay check needs only ``inputs`` and ``stored``).

        Raises
        ------
        RecordingError
            A recorded output, event, fix or truth message that does not decode.
        """
        if self._cycles is None:
            try:
                self._cycles = [_cycle_record(i, s) for i, s in zip(self.inputs, self.stored,
                                                                     strict=True)]
            except MalformedMessage as exc:
                raise RecordingError(f"{self.path}: malformed recording: {exc}") from None
            except (KeyError, ValueError, TypeError, IndexError, AttributeError) as exc:
                raise RecordingError(f"{self.path}: malformed recording: "
                                     f"{type(exc).__name__}: {exc}") from None
        return self._cycles

    @property
    def duration_s(self) -> float:
        """Simulated time covered by the recorded cycles (s)."""
        return (self.end_ns - self.start_ns) / 1e9 if self.inputs else 0.0

    def session_meta(self) -> SessionMeta:
        """What the run was made of (``Session.from_meta`` runs it again)."""
        return SessionMeta(world_text=self.world_text, interpoints_text=self.interpoints_text,
                           scenario_text=self.scenario_text, scenario_name=self.scenario_name,
                           seed=self.seed if self.seed is not None else 0,
                           nav_config=dict(self.nav_config), version=self.software_version,
                           map_dir=self.map_dir)


class _DataReader(StreamReader):
    """mcap's stream reader, its CRC checks included, stepping over the index records.

    Message, chunk, attachment and metadata indexes, statistics and summary offsets only
    point into the records this reader reads in order anyway; mcap parses them field by
    field (a message index per channel after each chunk), which was a fifth of reading a
    recording. Their bytes are still read through mcap's stream, so the data-section CRC
    covers them as before.
    """

    _STEPPED_OVER = frozenset((Opcode.MESSAGE_INDEX, Opcode.CHUNK_INDEX,
                               Opcode.ATTACHMENT_INDEX, Opcode.METADATA_INDEX,
                               Opcode.STATISTICS, Opcode.SUMMARY_OFFSET))

    def _read_record(self, opcode: int, length: int):
        if opcode in self._STEPPED_OVER:
            self._stream.read(length)
            return None
        return super()._read_record(opcode, length)


class _Skip:
    """The channels whose messages are counted, not kept (their topic is not in ``_KEPT``):
    filled as the channel records are read, before any message on them."""

    def __init__(self) -> None:
        self.ids: set[int] = set()
        self.counts: Counter[int] = Counter()

    def channel(self, record: Channel) -> None:
        if record.topic not in _KEPT:
            self.ids.add(record.id)


def _records(path: Path, state: dict, data_only: bool = False, skip: _Skip | None = None):
    """The file's records in order; stops quietly (noting the problem) where the file breaks.

    With ``data_only`` it stops after the data section (its ``DataEnd`` record), noting
    ``state["data_only"]``: for a file whose summary is damaged. With ``skip``, the messages
    of its channels inside chunks are only counted (``skip.counts``), not yielded."""
    skip = skip if skip is not None else _Skip()
    with open(path, "rb") as f:
        head = f.read(len(_MAGIC))
        if head != _MAGIC:
            raise RecordingError(f"{path}: not an MCAP file (it does not start with the MCAP "
                                 "magic bytes)")
        f.seek(0)
        reader = _DataReader(f, validate_crcs=True, record_size_limit=1 << 30,
                             emit_chunks=True)
        try:
            for record in reader.records:
                if isinstance(record, Chunk):
                    yield from _chunk_records(record, skip)
                    continue
                yield record
                if data_only and isinstance(record, DataEnd):
                    state["data_only"] = True
                    return
        except CRCValidationError as exc:
            state["problem"] = f"damaged after byte {f.tell()}: {exc}"
        except (McapError, struct.error, zlib.error, EOFError, ValueError, KeyError,
                UnicodeDecodeError) as exc:
            # EndOfFile and short reads: the writer stopped mid-record (killed).
            what = type(exc).__name__ if not str(exc) else f"{type(exc).__name__}: {exc}"
            state["problem"] = f"truncated: the file ends inside a record ({what})"
        except Exception as exc:  # zstandard.ZstdError and other decompressor errors
            state["problem"] = f"truncated or damaged chunk: {type(exc).__name__}: {exc}"


_RECORD_HEAD = struct.Struct("<BQ")
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time


def _chunk_records(chunk: Chunk, skip: _Skip) -> list:
    """The records in ``chunk``, as mcap's ``breakup_chunk`` gives them (CRC checked), but
    for the messages on ``skip``'s channels, which are only counted.

    Messages, nearly every record of a recording, are cut out of the decompressed bytes
    directly (mcap reads them field by field through a stream); channels and schemas are
    read by mcap; other records are skipped, as mcap skips them.
    """
    skip_ids, skipped = skip.ids, skip.counts
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    data = stream.read(size)
    records: list = []
    i = 0
    head, msg_head = _RECORD_HEAD.unpack_from, _MESSAGE_HEAD.unpack_from
    while i < size:
        opcode, length = head(data, i)
        start, end = i + 9, i + 9 + length
        if end > size:
            raise EOFError(f"a chunk record of {length} bytes runs past the chunk's end")
        if opcode == Opcode.MESSAGE:
            if length < 22:
                raise ValueError(f"a message record of {length} bytes (at least 22 expected)")
            channel_id, sequence, log_time, publish_time = msg_head(data, start)
            if channel_id in skip_ids:
                skipped[channel_id] += 1
                i = end
                continue
            records.append(Message(channel_id=channel_id, log_time=log_time,
                                   data=data[start + 22:end], publish_time=publish_time,
                                   sequence=sequence))
        elif opcode == Opcode.CHANNEL:
            channel = Channel.read(ReadDataStream(BytesIO(data[start:end])))
            skip.channel(channel)
            records.append(channel)
        elif opcode == Opcode.SCHEMA:
            records.append(Schema.read(ReadDataStream(BytesIO(data[start:end]))))
        i = end
    return records


_KEPT = frozenset((ch.TOPIC_FRAME, ch.TOPIC_LASER, ch.TOPIC_COMMAND, ch.TOPIC_OUTPUT,
                   ch.TOPIC_EVENT, ch.TOPIC_FIX, ch.TOPIC_TRUTH))
"""The channels a recording is read back from; the others (Foxglove's views of the same
cycles) are counted, not kept."""


def read_recording(path: Path, *, lazy: bool = False) -> Recording:
    """Read ``path`` completely.

    Every record is read and its CRCs checked (by mcap); the frames and commands are
    decoded. With ``lazy`` the outputs, events, fixes and truth are decoded only when
    ``Recording.cycles`` (or a ``StoredCycle`` view) is first used, which the replay check
    does not need (it compares their bytes): a malformed one is then reported there.

    Raises
    ------
    RecordingError
        The file is missing, not MCAP, not a RobIAS recording, or of an unknown format
        version, or a message does not decode. A truncated file is *not* an error: see
        ``Recording.complete``.
    """
    path = Path(path)
    integrity = _integrity(path)
    state: dict[str, str | bool | None] = {"problem": None}
    schemas: dict[int, Schema] = {}
    chans: dict[int, Channel] = {}
    attachments: dict[str, bytes] = {}
    metadata: dict[str, dict[str, str]] = {}
    by_topic: dict[str, dict[int, list[bytes]]] = defaultdict(lambda: defaultdict(list))
    counts: Counter[str] = Counter()
    header: Header | None = None
    footer_seen = False
    start_ns = end_ns = None
    skip = _Skip()
    for record in _records(path, state, data_only=integrity.only_after_data, skip=skip):
        if isinstance(record, Message):
            topic = chans[record.channel_id].topic if record.channel_id in chans else None
            if topic is None:
                state["problem"] = f"message on unknown channel {record.channel_id}"
                break
            counts[topic] += 1
            if topic in _KEPT:
                by_topic[topic][record.sequence].append(record.data)
            if topic == ch.TOPIC_FRAME:
                start_ns = record.log_time if start_ns is None else start_ns
                end_ns = record.log_time
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            chans[record.id] = record
            skip.channel(record)
        elif isinstance(record, Attachment):
            attachments[record.name] = record.data
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Header):
            header = record
        elif isinstance(record, Footer):
            footer_seen = True
    for channel_id, n in skip.counts.items():
        counts[chans[channel_id].topic] += n
    if integrity.data_intact is False:  # the CRC says which part: say it first
        state["problem"] = integrity.problems[0] + (
            f" (reading stopped at: {state['problem']})" if state["problem"] else "")
    if header is None:
        raise RecordingError(f"{path}: truncated before the MCAP header: nothing to read")
    session = metadata.get(ch.META_SESSION)
    if session is None:
        if state["problem"]:
            raise RecordingError(f"{path}: {state['problem']}, before the session record: "
                                 "nothing to read")
        raise RecordingError(f"{path}: an MCAP file, but not a RobIAS recording (no "
                             f"`{ch.META_SESSION}` metadata)")
    version = _format_version(path, session.get("format_version", ""))
    if version != ch.FORMAT_VERSION:
        raise RecordingError(f"{path}: recording format version {version}; this robias "
                             f"reads version {ch.FORMAT_VERSION} only (re-record it, or use "
                             f"the robias release that wrote it: "
                             f"{session.get('software_version', '?')})")
    problem = state["problem"]
    end = metadata.get(ch.META_END)
    if problem is None and not footer_seen and not state.get("data_only"):
        problem = "truncated: no footer"
    if problem is None and end is None:
        problem = "the recorder was not closed (no end record)"
    for name, data in attachments.items():
        want = session.get(f"sha256:{name}")
        if want is not None and hashlib.sha256(data).hexdigest() != want:
            raise RecordingError(f"{path}: the attachment {name} is damaged (its SHA-256 "
                                 "differs from the one in the session record)")
    missing = [n for n in (ch.ATTACH_WORLD, ch.ATTACH_INTERPOINTS) if n not in attachments]
    if missing and not problem:
        raise RecordingError(f"{path}: the attachment(s) {', '.join(missing)} are missing")
    try:
        rec = _assemble(path, version, session, end, problem, attachments, metadata, by_topic,
                        counts, chans, schemas, header, start_ns, end_ns)
    except MalformedMessage as exc:
        raise RecordingError(f"{path}: malformed recording: {exc}") from None
    except (KeyError, ValueError, TypeError, IndexError, AttributeError, UnicodeDecodeError,
            DecodeError) as exc:
        raise RecordingError(f"{path}: malformed recording: {type(exc).__name__}: {exc}") from None
    if not lazy:
        rec.cycles  # noqa: B018 -- decoded now: a malformed message is refused here
    rec.damage = integrity.damage if integrity.only_after_data else None
    return rec


def _integrity(path: Path):
    """The file's :class:`~robias_console.recording.integrity.Integrity`, after checking it is
    a regular file (a FIFO, device or folder is named for what it is)."""
    from robias_console.recording.integrity import check_integrity
    from robias_console.recording.target import partial_path
    from robias_console.textfile import FileProblem, regular_file

    try:
        regular_file(path, max_bytes=None, what="a recording")
    except FileProblem as exc:
        text = str(exc)
        if text.endswith("no such file") and partial_path(path).is_file():
            text += (f" (an unfinished recording of it is {partial_path(path)}: its recorder "
                     "was not closed; it reads as it is)")
        raise RecordingError(text + ("" if "regular file" not in text else
                                     ": expected an MCAP recording")) from None
    return check_integrity(path)


def _format_version(path: Path, text: str) -> int:
    """The recording format version of the session record, or a RecordingError saying what
    the text is."""
    if not (text.isascii() and text.isdigit()):
        raise RecordingError(f"{path}: format version {text[:24]!r} is not a whole number; "
                             f"this robias reads version {ch.FORMAT_VERSION}")
    if len(text) > 9:
        raise RecordingError(f"{path}: format version is a number of {len(text)} digits; "
                             f"this robias reads version {ch.FORMAT_VERSION}")
    return int(text)


def _assemble(path, version, session, end, problem, attachments, metadata, by_topic, counts,
              chans, schemas, header, start_ns, end_ns) -> Recording:
    inputs, stored = _cycles(by_topic)
    if end is not None:
        outcomes = [codec.decode_outcome(o) for o in json.loads(end.get("outcomes", "[]"))]
    else:  # the outputs that hold one (the key is written only then)
        outcomes = [codec.decode_outcome(s.output["outcome"]) for s in stored
                    if b'"outcome"' in s.output_bytes and "outcome" in s.output]
    seed_text = session.get("seed", "")
    return Recording(
        path=path, format_version=version, software_version=session.get("software_version", ""),
        seed=int(seed_text) if seed_text else None,
        scenario_name=session.get("scenario_name", ""), map_dir=session.get("map_dir", ""),
        world_text=attachments.get(ch.ATTACH_WORLD, b"").decode("utf-8"),
        interpoints_text=attachments.get(ch.ATTACH_INTERPOINTS, b"").decode("utf-8"),
        scenario_text=attachments.get(ch.ATTACH_SCENARIO, b"").decode("utf-8"),
        nav_config=json.loads(attachments.get(ch.ATTACH_NAV_CONFIG, b"{}") or b"{}"),
        inputs=inputs, stored=stored, outcomes=outcomes, complete=problem is None,
        problem=problem,
        channel_counts={c.topic: counts.get(c.topic, 0) for c in chans.values()},
        schema_names={c.topic: schemas[c.schema_id].name if c.schema_id in schemas else ""
                      for c in chans.values()},
        start_ns=start_ns or 0, end_ns=end_ns or 0, file_size=path.stat().st_size,
        library=header.library, metadata=metadata,
    )


def _cycles(by_topic: dict[str, dict[int, list[bytes]]]
            ) -> tuple[list[CycleInput], list[StoredCycle]]:
    """Join the per-cycle channels on the message sequence (= cycle number); decode the
    frames (with their laser ranges) and commands."""
    frames, outputs = by_topic.get(ch.TOPIC_FRAME, {}), by_topic.get(ch.TOPIC_OUTPUT, {})
    lasers, commands = by_topic.get(ch.TOPIC_LASER, {}), by_topic.get(ch.TOPIC_COMMAND, {})
    events, fixes = by_topic.get(ch.TOPIC_EVENT, {}), by_topic.get(ch.TOPIC_FIX, {})
    truths = by_topic.get(ch.TOPIC_TRUTH, {})
    inputs: list[CycleInput] = []
    stored: list[StoredCycle] = []
    scan = FgLaserScan()
    for cycle in sorted(frames):
        if cycle not in outputs:  # the last cycle of a killed recording may be partial
            break
        frame_bytes = bytes(frames[cycle][0])
        fd = codec.loads_message(frame_bytes)
        ranges = None
        if cycle in lasers:
            scan.ParseFromString(lasers[cycle][0])
            ranges = np.array(scan.ranges, dtype=float)
        decoded: dict = {ch.TOPIC_FRAME: fd}
        event_bytes: tuple[bytes, ...] = ()
        if cycle in events:  # few cycles have events: their index orders them
            ev = sorted(((codec.loads_message(e), bytes(e)) for e in events[cycle]),
                        key=lambda pair: pair[0]["index"])
            event_bytes = tuple(b for _, b in ev)
            decoded[ch.TOPIC_EVENT] = [e for e, _ in ev]
        try:
            cmds = tuple(codec.decode_command(codec.loads_message(c))
                         for c in commands.get(cycle, ()))
        except ValueError as exc:
            raise ValueError(f"cycle {cycle}, {ch.TOPIC_COMMAND}: {exc}") from None
        inputs.append(CycleInput(cycle, codec.decode_frame(fd, ranges), cmds))
        stored.append(StoredCycle(
            cycle=cycle, frame_bytes=frame_bytes, output_bytes=bytes(outputs[cycle][0]),
            event_bytes=event_bytes,
            fix_bytes=bytes(fixes[cycle][0]) if cycle in fixes else None,
            truth_bytes=bytes(truths[cycle][0]) if cycle in truths else None,
            _decoded=decoded))
    return inputs, stored


def _cycle_record(c: CycleInput, s: StoredCycle) -> CycleRecord:
    """The full record of one cycle: its input and its decoded outputs and truth."""
    td = s.truth
    return CycleRecord(cycle=c.cycle, frame=c.frame, commands=c.commands,
                       output=codec.decode_output(s.output, s.events, s.fix),
                       truth=None if td is None else codec.decode_truth(td))
