"""Write a session to one MCAP file, cycle by cycle, so that a kill loses little.

The file holds (see :mod:`robias_console.recording.channels`): the world file, waypoint file,
scenario and navigator configuration as attachments; a ``robias.session`` metadata record
(format and software version, seed, scenario name); per cycle the exact inputs and outputs
as JSON and their Foxglove views as protobuf; and, written by :meth:`Recorder.close`, a
``robias.end`` metadata record with the outcomes. Without that record the file is
*incomplete* -- still readable up to its last complete chunk.

Flush policy: chunks are ZSTD-compressed and closed at a cycle boundary every
``flush_cycles`` cycles (default 20 = 2 s simulated) or when ``flush_bytes`` of message data
are pending, whichever comes first, and the file is flushed to the operating system then.
A killed process therefore loses at most the last ``flush_cycles`` cycles.

Example
-------
>>> import tempfile
>>> from robias_console.session import Session
>>> session = Session()
>>> path = Path(tempfile.mkdtemp()) / "leg.mcap"
>>> rec = Recorder(path, session.meta, world=session.world, waypoints=session.waypoints)
>>> session.add_listener(rec.write)
>>> session.goto(2)
>>> session.run_for(1.0)
>>> rec.close(session.outcomes)
>>> rec.cycles, rec.counts["/robias/command"]
(10, 1)
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path

from google.protobuf.message import Message as ProtoMessage
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, IndexType, Writer

from core.events import Outcome
from core.interpoints import Waypoints, parse_interpoints
from core.world import World, parse_world
from robias_console import __version__
from robias_console.record import CycleRecord, SessionMeta
from robias_console.recording import channels as ch
from robias_console.recording import codec
from robias_console.recording.stream import CycleMessages, message_bytes, proto_schema
from robias_console.recording.target import (  # noqa: F401 - RecordTargetError re-exported
    RecordingTarget,
    RecordTargetError,
    map_files,
)

FLUSH_CYCLES = 20
FLUSH_BYTES = 256 * 1024
_NEVER = 1 << 40  # chunk size for mcap's own finalisation: we close chunks ourselves


class RecordingClosedError(RuntimeError):
    """Writing to a recorder that was closed."""


def attachment_texts(meta: SessionMeta) -> list[tuple[str, str, str]]:
    """``(name, media type, text)`` of the attachments a recording of ``meta`` carries."""
    return [(ch.ATTACH_WORLD, "text/plain", meta.world_text),
            (ch.ATTACH_INTERPOINTS, "text/plain", meta.interpoints_text),
            (ch.ATTACH_SCENARIO, "application/toml", meta.scenario_text or ""),
            (ch.ATTACH_NAV_CONFIG, "application/json",
             codec.message_bytes(codec.plain(dict(meta.nav_config or {}))).decode())]


def sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def session_metadata(meta: SessionMeta) -> dict[str, str]:
    """The ``robias.session`` metadata record of a :class:`SessionMeta` (all values strings).

    Besides versions, seed and names it holds the SHA-256 of every attachment
    (``sha256:NAME``), so that a reader can tell a damaged attachment even in a file whose
    end (and data CRC) was lost.
    """
    return {
        "format_version": str(ch.FORMAT_VERSION),
        "software_version": str(meta.version or __version__),
        "recorder_version": __version__,
        "seed": "" if meta.seed is None else str(int(meta.seed)),
        "scenario_name": str(meta.scenario_name or ""),
        "map_dir": str(meta.map_dir or ""),
        "cycle_s": "0.1",
    } | {f"sha256:{name}": sha256(text) for name, _, text in attachment_texts(meta)}


class Recorder:
    """Records a session to ``path`` (an MCAP file), one :class:`CycleRecord` at a time.

    Parameters
    ----------
    path : Path
        The file to write. It is written as ``path.partial`` and renamed when closed (see
        :mod:`robias_console.recording.target`); an existing file is replaced only with
        ``force``, a file of the session's map or scenario never.
    meta : SessionMeta
        What the session was made of: its texts become attachments, the rest the
        ``robias.session`` metadata record.
    world, waypoints : optional
        The parsed map, when the caller has it (else parsed from ``meta``'s texts); only used
        to draw the map, waypoints and plan for Foxglove.
    flush_cycles, flush_bytes : int
        Close a chunk and flush the file after this many cycles or pending message bytes.
    force : bool
        Replace ``path`` if it exists.
    protect : iterable of Path
        Files never to replace besides the map's (e.g. the scenario file the session runs).

    Raises
    ------
    RecordTargetError
        (an ``OSError``) When ``path`` must not or cannot be written.
    """

    def __init__(self, path: Path, meta: SessionMeta, *, world: World | None = None,
                 waypoints: Waypoints | None = None, flush_cycles: int = FLUSH_CYCLES,
                 flush_bytes: int = FLUSH_BYTES, force: bool = False,
                 protect: Iterable[Path] = ()) -> None:
        self.path = Path(path)
        self._world = world if world is not None else parse_world(meta.world_text)
        self._waypoints = waypoints if waypoints is not None else \
            parse_interpoints(meta.interpoints_text, self._world)
        self._flush_cycles = max(1, int(flush_cycles))
        self._flush_bytes = int(flush_bytes)
        self._target = RecordingTarget.open(
            self.path, force=force,
            protect=[*map_files(meta.map_dir), *protect])
        self.partial_path = self._target.partial
        self._file = self._target.file  # closed (and renamed) in close()
        self._mcap = Writer(self._file, chunk_size=_NEVER, compression=CompressionType.ZSTD,
                            index_types=IndexType.ALL, enable_crcs=True, enable_data_crcs=True)
        self._mcap.start(profile=ch.PROFILE, library=f"robias-console/{__version__}")
        self._channels: dict[str, int] = {}
        self._register_channels()
        self._write_meta(meta)
        self._pending_bytes = 0
        self._pending_cycles = 0
        self._cycles = 0
        self._messages = CycleMessages(self._world, self._waypoints)
        self._closed = False
        self.counts: dict[str, int] = dict.fromkeys(self._channels, 0)
        for m in self._messages.opening():
            self._add(*m)
        self.flush()

    # -- set-up ---------------------------------------------------------------------------
    def _register_channels(self) -> None:
        schema_ids: dict[str, int] = {}
        for topic, name in ch.PROTOBUF_TOPICS.items():
            if name not in schema_ids:
                schema_ids[name] = self._mcap.register_schema(
                    name=name, encoding=SchemaEncoding.Protobuf, data=proto_schema(name))
            self._channels[topic] = self._mcap.register_channel(
                topic=topic, message_encoding=MessageEncoding.Protobuf,
                schema_id=schema_ids[name])
        for topic, schema in ch.JSON_SCHEMAS.items():
            sid = self._mcap.register_schema(name=schema["title"],
                                             encoding=SchemaEncoding.JSONSchema,
                                             data=codec.dumps(schema))
            self._channels[topic] = self._mcap.register_channel(
                topic=topic, message_encoding=MessageEncoding.JSON, schema_id=sid)

    def _write_meta(self, meta: SessionMeta) -> None:
        texts = attachment_texts(meta)
        self._mcap.add_metadata(ch.META_SESSION, session_metadata(meta))
        for name, media, text in texts:
            self._mcap.add_attachment(create_time=0, log_time=0, name=name, media_type=media,
                                      data=text.encode("utf-8"))

    # -- writing --------------------------------------------------------------------------
    def _add(self, topic: str, t_ns: int, cycle: int, message: dict | ProtoMessage) -> None:
        data = message_bytes(message)
        self._mcap.add_message(channel_id=self._channels[topic], log_time=t_ns, data=data,
                               publish_time=t_ns, sequence=cycle)
        self._pending_bytes += len(data)
        self.counts[topic] += 1

    def write(self, rec: CycleRecord) -> None:
        """Record one cycle. Usable directly as a session listener."""
        if self._closed:
            raise RecordingClosedError(f"{self.path}: the recording is closed")
        for m in self._messages.cycle(rec):
            self._add(*m)

        self._cycles += 1
        self._pending_cycles += 1
        if self._pending_cycles >= self._flush_cycles or self._pending_bytes >= self._flush_bytes:
            self.flush()

    def flush(self) -> None:
        """Close the current chunk (if it has messages) and hand the bytes to the OS."""
        self._mcap.flush()
        self._file.flush()
        self._pending_bytes = 0
        self._pending_cycles = 0

    @property
    def cycles(self) -> int:
        """Cycles written so far."""
        return self._cycles

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self, outcomes: list[Outcome] | None = None) -> None:
        """Finish the file: the outcomes (default: those seen in the outputs), then the index.

        Safe to call twice; the second call does nothing.
        """
        if self._closed:
            return
        self._closed = True
        final = list(self._messages.outcomes if outcomes is None else outcomes)
        self._mcap.flush()
        self._mcap.add_metadata(ch.META_END, {
            "complete": "true",
            "cycles": str(self._cycles),
            "outcomes": codec.dumps([codec.encode_outcome(o) for o in final]).decode(),
        })
        self._mcap.finish()
        self._target.commit()

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
