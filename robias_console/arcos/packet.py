"""Pioneer (ARCOS/P2OS) packet framing: header, byte count, checksum.

Every packet, in both directions, is::

    0xFA 0xFB  N  ID  data...  CHK_HI CHK_LO

``N`` counts the bytes after it (ID, data and the two checksum bytes), at most 249 here so
that a packet fits the controller's 200-odd byte buffer. The checksum is the 16-bit sum of
the bytes from ``ID`` on taken as big-endian pairs, an odd last byte XORed in, sent high
byte first. Data fields themselves are little-endian (:mod:`robias_console.arcos.sip`).

Examples
--------
>>> frame(0)                    # SYNC0
b'\\xfa\\xfb\\x03\\x00\\x00\\x00'
>>> reader = PacketReader()
>>> [(p.id, p.data) for p in reader.feed(b'junk' + frame(1) + frame(11, b';d\\x00'))]
[(1, b''), (11, b';d\\x00')]
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

HEADER = b"\xfa\xfb"
MAX_COUNT = 249
"""Largest byte count ``N`` accepted (ID + data + checksum)."""


def checksum(body: bytes) -> int:
    """The 16-bit checksum of ``body`` (ID and data bytes).

    >>> hex(checksum(bytes([0x01, 0x02, 0x03])))
    '0x101'
    """
    total = 0
    n = len(body)
    for i in range(0, n - 1, 2):
        total = (total + (body[i] << 8 | body[i + 1])) & 0xFFFF
    if n % 2:
        total ^= body[-1]
    return total


def frame(packet_id: int, data: bytes = b"") -> bytes:
    """The bytes on the wire for packet ``packet_id`` (0..255) carrying ``data``."""
    if not 0 <= packet_id <= 255:
        raise ValueError(f"packet id must be 0..255, got {packet_id}")
    body = bytes([packet_id]) + bytes(data)
    count = len(body) + 2
    if count > MAX_COUNT:
        raise ValueError(f"packet too long: {len(data)} data bytes (at most {MAX_COUNT - 3})")
    c = checksum(body)
    return HEADER + bytes([count]) + body + bytes([c >> 8, c & 0xFF])


@dataclass(frozen=True, slots=True)
class Packet:
    """One packet read off the link: its ``id`` and ``data`` (checksum already verified)."""

    id: int
    data: bytes


class PacketReader:
    """Splits a byte stream into packets; resynchronises on the header after garbage.

    ``dropped`` counts bytes thrown away (noise before a header, packets whose checksum
    or byte count was wrong). A packet split over several reads is kept until complete.
    """

    def __init__(self) -> None:
        self._buf = bytearray()
        self.dropped = 0

    def feed(self, data: bytes) -> Iterator[Packet]:
        """Add ``data`` and yield every complete, valid packet now in the buffer."""
        self._buf += data
        buf = self._buf
        while True:
            start = buf.find(HEADER)
            if start < 0:
                keep = 1 if buf[-1:] == HEADER[:1] else 0  # a header may be split in two
                self.dropped += len(buf) - keep
                del buf[:len(buf) - keep]
                return
            if start:
                self.dropped += start
                del buf[:start]
            if len(buf) < 3:
                return
            count = buf[2]
            if count < 3 or count > MAX_COUNT:
                self.dropped += 1
                del buf[:1]  # not a packet: look for the next header
                continue
            if len(buf) < 3 + count:
                return
            body = bytes(buf[3:1 + count])
            chk = buf[1 + count] << 8 | buf[2 + count]
            if checksum(body) != chk:
                self.dropped += 1
                del buf[:1]
                continue
            del buf[:3 + count]
            yield Packet(body[0], body[1:])
