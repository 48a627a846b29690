"""Copying a recording record by record with some of its messages changed, for the tests
that tamper with recordings and expect the replay check to notice."""

from __future__ import annotations

from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer


def rewrite(src, dst, message=None, metadata=None):
    """Copy an MCAP file record by record, letting ``message(topic, seq, data)`` and
    ``metadata(name, dict)`` change what they return (``message`` returning None drops the
    message)."""
    w = None
    schema_ids, channel_ids, topics = {}, {}, {}
    with open(dst, "wb") as out, open(src, "rb") as f:
        for r in StreamReader(f).records:
            if isinstance(r, Header):
                w = Writer(out)
                w.start(profile=r.profile, library=r.library)
            elif isinstance(r, Schema):
                schema_ids[r.id] = w.register_schema(r.name, r.encoding, r.data)
            elif isinstance(r, Channel):
                channel_ids[r.id] = w.register_channel(r.topic, r.message_encoding,
                                                       schema_ids[r.schema_id], r.metadata)
                topics[r.id] = r.topic
            elif isinstance(r, Attachment):
                w.add_attachment(r.create_time, r.log_time, r.name, r.media_type, r.data)
            elif isinstance(r, Metadata):
                w.add_metadata(r.name, metadata(r.name, dict(r.metadata)) if metadata
                               else r.metadata)
            elif isinstance(r, Message):
                data = message(topics[r.channel_id], r.sequence, r.data) if message else r.data
                if data is not None:
                    w.add_message(channel_ids[r.channel_id], r.log_time, data,
                                  r.publish_time, r.sequence)
        w.finish()
    return dst
