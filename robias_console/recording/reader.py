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
from robias_console.record import CycleRecord, SessionMeta
from robias_console.recording import channels as ch
from robias_console.recording import codec

_MAGIC = b"\x89MCAP0\r\n"


class RecordingError(Exception):
    """A file that is not a recording we can read: the message says which and why."""


@dataclass(frozen=True, slots=True)
class StoredCycle:
    """One cycle's exact channels as stored, for the replay check.

    The JSON messages decoded (non-finite floats restored; events in their index order,
    ``fix`` and ``truth`` None when the cycle has none) and the output channels' bytes.
    """

    frame: dict
    output: dict
    events: list[dict]
    fix: dict | None
    truth: dict | None
    output_bytes: bytes
    event_bytes: tuple[bytes, ...]
    fix_bytes: bytes | None

    @property
    def outputs(self) -> dict[str, dict | list[dict] | None]:
        """The output channels by topic, as :func:`codec.encode_outputs` gives them."""
        return {ch.TOPIC_OUTPUT: self.output, ch.TOPIC_EVENT: self.events,
                ch.TOPIC_FIX: self.fix}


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
    cycles: list[CycleRecord]
    stored: list[StoredCycle]
    """``stored[i]`` holds what ``cycles[i]`` was read from, exactly."""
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

    @property
    def duration_s(self) -> float:
        """Simulated time covered by the recorded cycles (s)."""
        return (self.end_ns - self.start_ns) / 1e9 if self.cycles else 0.0

    def session_meta(self) -> SessionMeta:
        """What the run was made of (``Session.from_meta`` runs it again)."""
        return SessionMeta(world_text=self.world_text, interpoints_text=self.interpoints_text,
                           scenario_text=self.scenario_text, scenario_name=self.scenario_name,
                           seed=self.seed if self.seed is not None else 0,
                           nav_config=dict(self.nav_config), version=self.software_version,
                           map_dir=self.map_dir)


def _records(path: Path, state: dict, data_only: bool = False):
    """The file's records in order; stops quietly (noting the problem) where the file breaks.

    With ``data_only`` it stops after the data section (its ``DataEnd`` record), noting
    ``state["data_only"]``: for a file whose summary is damaged."""
    with open(path, "rb") as f:
        head = f.read(len(_MAGIC))
        if head != _MAGIC:
            raise RecordingError(f"{path}: not an MCAP file (it does not start with the MCAP "
                                 "magic bytes)")
        f.seek(0)
        reader = StreamReader(f, validate_crcs=True, record_size_limit=1 << 30,
                              emit_chunks=True)
        try:
            for record in reader.records:
                if isinstance(record, Chunk):
                    yield from _chunk_records(record)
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


def _chunk_records(chunk: Chunk) -> list:
    """The records in ``chunk``, as mcap's ``breakup_chunk`` gives them (CRC checked).

    Messages, nearly every record of a recording, are cut out of the decompressed bytes
    directly (mcap reads them field by field through a stream); channels and schemas are
    read by mcap; other records are skipped, as mcap skips them.
    """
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
            records.append(Message(channel_id=channel_id, log_time=log_time,
                                   data=data[start + 22:end], publish_time=publish_time,
                                   sequence=sequence))
        elif opcode in (Opcode.CHANNEL, Opcode.SCHEMA):
            sub = ReadDataStream(BytesIO(data[start:end]))
            records.append(Channel.read(sub) if opcode == Opcode.CHANNEL else Schema.read(sub))
        i = end
    return records


def read_recording(path: Path) -> Recording:
    """Read ``path`` completely.

    Raises
    ------
    RecordingError
        The file is missing, not MCAP, not a RobIAS recording, or of an unknown format
        version. A truncated file is *not* an error: see ``Recording.complete``.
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
    for record in _records(path, state, data_only=integrity.only_after_data):
        if isinstance(record, Message):
            topic = chans[record.channel_id].topic if record.channel_id in chans else None
            if topic is None:
                state["problem"] = f"message on unknown channel {record.channel_id}"
                break
            counts[topic] += 1
            by_topic[topic][record.sequence].append(record.data)
            if topic == ch.TOPIC_FRAME:
                start_ns = record.log_time if start_ns is None else start_ns
                end_ns = record.log_time
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            chans[record.id] = record
        elif isinstance(record, Attachment):
            attachments[record.name] = record.data
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Header):
            header = record
        elif isinstance(record, Footer):
            footer_seen = True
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
    except (KeyError, ValueError, TypeError, IndexError, AttributeError, UnicodeDecodeError,
            DecodeError) as exc:
        raise RecordingError(f"{path}: malformed recording: {type(exc).__name__}: {exc}") from None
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
    cycles, stored = _cycles(by_topic)
    if end is not None:
        outcomes = [codec.decode_outcome(o) for o in json.loads(end.get("outcomes", "[]"))]
    else:
        outcomes = [c.output.outcome for c in cycles if c.output.outcome is not None]
    seed_text = session.get("seed", "")
    return Recording(
        path=path, format_version=version, software_version=session.get("software_version", ""),
        seed=int(seed_text) if seed_text else None,
        scenario_name=session.get("scenario_name", ""), map_dir=session.get("map_dir", ""),
        world_text=attachments.get(ch.ATTACH_WORLD, b"").decode("utf-8"),
        interpoints_text=attachments.get(ch.ATTACH_INTERPOINTS, b"").decode("utf-8"),
        scenario_text=attachments.get(ch.ATTACH_SCENARIO, b"").decode("utf-8"),
        nav_config=json.loads(attachments.get(ch.ATTACH_NAV_CONFIG, b"{}") or b"{}"),
        cycles=cycles, stored=stored, outcomes=outcomes, complete=problem is None, problem=problem,
        channel_counts={c.topic: counts.get(c.topic, 0) for c in chans.values()},
        schema_names={c.topic: schemas[c.schema_id].name if c.schema_id in schemas else ""
                      for c in chans.values()},
        start_ns=start_ns or 0, end_ns=end_ns or 0, file_size=path.stat().st_size,
        library=header.library, metadata=metadata,
    )


def _cycles(by_topic: dict[str, dict[int, list[bytes]]]
            ) -> tuple[list[CycleRecord], list[StoredCycle]]:
    """Join the per-cycle channels on the message sequence (= cycle number)."""
    frames, outputs = by_topic.get(ch.TOPIC_FRAME, {}), by_topic.get(ch.TOPIC_OUTPUT, {})
    lasers, commands = by_topic.get(ch.TOPIC_LASER, {}), by_topic.get(ch.TOPIC_COMMAND, {})
    events, fixes = by_topic.get(ch.TOPIC_EVENT, {}), by_topic.get(ch.TOPIC_FIX, {})
    truths = by_topic.get(ch.TOPIC_TRUTH, {})
    out: list[CycleRecord] = []
    stored: list[StoredCycle] = []
    for cycle in sorted(frames):
        if cycle not in outputs:  # the last cycle of a killed recording may be partial
            break
        fd = codec.loads_message(frames[cycle][0])
        ranges = None
        if cycle in lasers:
            msg = FgLaserScan()
            msg.ParseFromString(lasers[cycle][0])
            ranges = np.array(msg.ranges, dtype=float)
        od = codec.loads_message(outputs[cycle][0])
        ev = sorted(((codec.loads_message(e), bytes(e)) for e in events.get(cycle, [])),
                    key=lambda pair: pair[0]["index"])
        fx = codec.loads_message(fixes[cycle][0]) if cycle in fixes else None
        try:
            cmds = tuple(codec.decode_command(codec.loads_message(c))
                         for c in commands.get(cycle, []))
        except ValueError as exc:
            raise ValueError(f"cycle {cycle}, {ch.TOPIC_COMMAND}: {exc}") from None
        td = codec.loads_message(truths[cycle][0])["truth"] if cycle in truths else None
        out.append(CycleRecord(
            cycle=cycle, frame=codec.decode_frame(fd, ranges), commands=cmds,
            output=codec.decode_output(od, [e for e, _ in ev], fx),
            truth=None if td is None else codec.decode_truth(td)))
        stored.append(StoredCycle(
            frame=fd, output=od, events=[e for e, _ in ev], fix=fx, truth=td,
            output_bytes=bytes(outputs[cycle][0]), event_bytes=tuple(b for _, b in ev),
            fix_bytes=bytes(fixes[cycle][0]) if cycle in fixes else None))
    return out, stored
