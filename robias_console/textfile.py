"""Reading the map's text files, with one-line errors that name the file.

Only regular files are read, and only up to :data:`MAX_TEXT_BYTES`: a FIFO would block the
command forever and ``/dev/zero`` would fill the memory, so both are refused before anything
is read, with a message that says what the path really is.

Examples
--------
>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
>>> _ = p.write_bytes(b"\\xef\\xbb\\xbfwidth 1000\\n")
>>> read_text(p)
'width 1000\\n'
>>> try:
...     read_text(pathlib.Path("/dev/null"))
... except FileProblem as exc:
...     print(exc)
/dev/null: is a character device, not a regular file
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

MAX_TEXT_BYTES = 1_000_000
"""The largest map, waypoint or scenario file read (bytes); the IAS files are about 5 kB."""

_BOM = "\ufeff"


class FileProblem(Exception):
    """A file that cannot be read at all (missing, a folder, no permission, not a regular
    file, too large)."""


def kind_of(mode: int) -> str:
    """What a non-regular file is, in words (``a FIFO``, ``a character device``, ...)."""
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def size_text(n: int) -> str:
    """``n`` bytes in a few characters (``10.5 MB``, ``3.0 kB``, ``12 B``)."""
    for unit, k in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= k:
            return f"{n / k:.1f} {unit}"
    return f"{n} B"


def regular_file(path: Path, max_bytes: int | None = MAX_TEXT_BYTES,
                 what: str = "a map, waypoint or scenario file") -> os.stat_result:
    """``os.stat(path)`` after checking that ``path`` is a regular file of at most
    ``max_bytes`` bytes (no limit with None); never opens the file.

    Raises
    ------
    FileProblem
        Naming the file and what it really is.
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise FileProblem(f"{path}: no such file") from None
    except PermissionError:
        raise FileProblem(f"{path}: permission denied") from None
    except OSError as exc:
        raise FileProblem(f"{path}: cannot read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileProblem(f"{path}: is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise FileProblem(f"{path}: is {kind_of(st.st_mode)}, not a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise FileProblem(f"{path}: is {size_text(st.st_size)}; {what} is at most "
                          f"{size_text(max_bytes)}")
    return st


def read_bytes(path: Path, max_bytes: int | None = MAX_TEXT_BYTES,
               what: str = "a map, waypoint or scenario file") -> bytes:
    """The bytes of the regular file ``path`` (at most ``max_bytes``; see
    :func:`regular_file`). A file that grows past the limit while read is refused too."""
    regular_file(path, max_bytes, what)
    try:
        # O_NONBLOCK: should the path have become a FIFO since the check, open() returns
        # at once instead of waiting for a writer.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except PermissionError:
        raise FileProblem(f"{path}: permission denied") from None
    except OSError as exc:
        raise FileProblem(f"{path}: cannot read: {exc.strerror or exc}") from None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
            raise FileProblem(f"{path}: is {kind_of(os.fstat(f.fileno()).st_mode)}, "
                              "not a regular file")
        try:
            data = f.read() if max_bytes is None else f.read(max_bytes + 1)
        except OSError as exc:
            raise FileProblem(f"{path}: cannot read: {exc.strerror or exc}") from None
    if max_bytes is not None and len(data) > max_bytes:
        raise FileProblem(f"{path}: is more than {size_text(max_bytes)}; {what} is at most "
                          f"{size_text(max_bytes)}")
    return data


def read_text(path: Path) -> str:
    """The text of ``path``: UTF-8 (a leading byte order mark dropped), or Latin-1 for old
    files with umlauts in comments.

    Raises
    ------
    FileProblem
        With a one-line message naming the file: missing, a folder, a FIFO or device, no
        permission, or larger than :data:`MAX_TEXT_BYTES`.
    """
    return decode(read_bytes(Path(path)))


def decode(data: bytes) -> str:
    """``data`` as UTF-8 (without a leading byte order mark), or as Latin-1 when it is not
    UTF-8 (old files with umlauts)."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")
    return text[1:] if text.startswith(_BOM) else text
