"""Is an MCAP file whole? The checks MCAP itself provides, on the raw bytes.

An MCAP file is: magic, records (the *data section*, closed by a ``DataEnd`` record holding
the CRC-32 of everything before it), the *summary section* (schemas, channels, statistics,
chunk/attachment/metadata indexes, summary offsets), a ``Footer`` (where the summary starts,
and the CRC-32 of the summary plus the footer's first fields) and the magic again.

:func:`check_integrity` walks the records by their lengths only (nothing is decompressed),
and verifies

* the data-section CRC of ``DataEnd``;
* the summary CRC of the footer, and that the footer points where the summary really starts;
* that nothing follows the closing magic (junk appended, two files joined, a file doubled).

The recording's contents live in the data section; the summary only indexes it. So damage
found only *after* the data section (``Integrity.data_intact`` true, ``Integrity.damage``
set) still lets the whole recording be read, from its data section; damage inside the data
section makes it incomplete. A file that simply stops (a killed writer) is not "damaged":
``Integrity.ended`` is False and the reader reports it truncated.

Example
-------
>>> from robias_console.recording.golden import RECORDINGS
>>> i = check_integrity(RECORDINGS / "nominal_leg.mcap")
>>> i.ended, i.data_intact, i.damage
(True, True, None)
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

MAGIC = b"\x89MCAP0\r\n"
OP_FOOTER = 0x02
OP_DATA_END = 0x0F
_FOOTER_LEN = 8 + 8 + 4
_FOOTER_SIZE = 1 + 8 + _FOOTER_LEN


@dataclass
class Integrity:
    """What :func:`check_integrity` found.

    Attributes
    ----------
    ended : bool
        The file has a footer and the closing magic (its writer finished it).
    data_end : int or None
        Offset (bytes) just after the ``DataEnd`` record: where the data section stops.
    data_intact : bool or None
        The data-section CRC matches (None: there is no ``DataEnd`` or it holds no CRC).
    summary_intact : bool or None
        The summary CRC matches and the footer points at the summary (None: no footer, or
        no summary CRC written).
    trailing : int
        Bytes after the closing magic.
    problems : list of str
        Each finding in words, the damaged part first.
    """

    size: int
    ended: bool = False
    data_end: int | None = None
    data_intact: bool | None = None
    summary_intact: bool | None = None
    trailing: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def damage(self) -> str | None:
        """The damage found, in one line, or None when the file checks."""
        return "; ".join(self.problems) if self.problems else None

    @property
    def only_after_data(self) -> bool:
        """The damage is all after an intact data section: the recording reads whole from it."""
        return bool(self.problems) and self.data_intact is True


def _walk(data: bytes, start: int = len(MAGIC)):
    """``(opcode, offset, end)`` of each record from ``start`` until the footer; stops
    quietly where a length runs past the end of ``data``."""
    pos, n = start, len(data)
    while pos + 9 <= n:
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        end = pos + 9 + length
        if end > n:
            return
        yield opcode, pos, end
        if opcode == OP_FOOTER:
            return
        pos = end


def check_integrity_bytes(data: bytes) -> Integrity:
    """:func:`check_integrity` on the bytes of a file."""
    out = Integrity(size=len(data))
    if not data.startswith(MAGIC):
        out.problems.append("not an MCAP file (no magic at its start)")
        return out
    footer_at = None
    summary_seen = None
    for opcode, pos, end in _walk(data):
        if opcode == OP_DATA_END:
            out.data_end = end
            if end - pos >= 13:
                (crc,) = struct.unpack_from("<I", data, pos + 9)
                if crc:
                    actual = zlib.crc32(data[:pos])
                    out.data_intact = actual == crc
                    if not out.data_intact:
                        out.problems.append(f"the data section (bytes 0..{pos}) is damaged: "
                                            f"its CRC is {actual:08x}, DataEnd says {crc:08x}")
        elif out.data_end is not None and summary_seen is None:
            summary_seen = pos
        if opcode == OP_FOOTER and end - pos == _FOOTER_SIZE:
            footer_at = pos
    if footer_at is None and out.data_end is not None:
        # the summary's own lengths may be damaged: look for the footer at the file's end,
        # then anywhere after the data section (junk may follow it)
        cand = len(data) - len(MAGIC) - _FOOTER_SIZE
        tail = data.rfind(MAGIC, out.data_end)
        for at in (cand, tail - _FOOTER_SIZE if tail >= 0 else -1):
            if at >= out.data_end and data[at] == OP_FOOTER and \
                    struct.unpack_from("<Q", data, at + 1)[0] == _FOOTER_LEN:
                footer_at = at
                out.problems.append("the summary section is damaged (its records do not "
                                    "line up with the footer)")
                break
    if footer_at is None:
        return out  # the file stops before its footer: truncated, not damaged
    closing = footer_at + _FOOTER_SIZE
    if data[closing:closing + len(MAGIC)] != MAGIC:
        out.problems.append(f"the closing magic after the footer (byte {closing}) is damaged")
        return out
    out.ended = True
    end = closing + len(MAGIC)
    out.trailing = len(data) - end
    summary_start, summary_offset_start, summary_crc = struct.unpack_from(
        "<QQI", data, footer_at + 9)
    expected_start = summary_seen if summary_seen is not None and summary_seen < footer_at \
        else 0
    pointed = summary_start if summary_start else 0
    if pointed != expected_start or summary_offset_start > footer_at:
        out.summary_intact = False
        out.problems.append(f"the footer is damaged: it says the summary starts at byte "
                            f"{summary_start}, it starts at byte {expected_start}")
    elif summary_crc:
        actual = zlib.crc32(data[summary_start or footer_at:footer_at + 1 + 8 + 8 + 8])
        out.summary_intact = actual == summary_crc
        if not out.summary_intact:
            out.problems.append(f"the summary section (the index, bytes {summary_start}.."
                                f"{closing}) is damaged: its CRC is {actual:08x}, the footer "
                                f"says {summary_crc:08x}")
    if out.trailing:
        what = "another MCAP file (the file was doubled or two files joined)" \
            if data[end:end + len(MAGIC)] == MAGIC else "junk"
        out.problems.append(f"{out.trailing} bytes follow the end of the recording at byte "
                            f"{end}: {what}")
    return out


def check_integrity(path: Path) -> Integrity:
    """Check the MCAP file ``path`` (see the module's text). Reads the whole file."""
    with open(path, "rb") as f:
        return check_integrity_bytes(f.read())
