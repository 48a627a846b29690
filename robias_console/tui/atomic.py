"""Atomic saving of text files, with detection of changes made behind our back.

A save writes a temporary file in the same folder, flushes and ``fsync``s it, then
``os.replace``s it over the target (atomic on POSIX and Windows), so a crash at any moment
leaves either the old file or the new one, never half of one. Before replacing, the file on
disk is compared with the :class:`FileStamp` taken when it was loaded; if someone else changed
it meanwhile, :class:`ExternalChangeError` is raised instead of silently overwriting.

Examples
--------
>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "interpoints.txt"
>>> s0 = atomic_write_text(p, "1 0 0\\n", expected=None)
>>> text, s1 = read_text_stamped(p)
>>> s1 == s0, text
(True, '1 0 0\\n')
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from robias_console.textfile import decode


@dataclass(frozen=True, slots=True)
class FileStamp:
    """What a file looked like: modification time (ns), size (bytes) and SHA-256 of its bytes."""

    mtime_ns: int
    size: int
    sha256: str

    @classmethod
    def of_bytes(cls, data: bytes, st: os.stat_result) -> FileStamp:
        return cls(st.st_mtime_ns, st.st_size, hashlib.sha256(data).hexdigest())

    @classmethod
    def of(cls, path: Path) -> FileStamp | None:
        """The stamp of the file at ``path`` now, or ``None`` when there is no such file."""
        try:
            with open(path, "rb") as fh:
                st = os.fstat(fh.fileno())
                data = fh.read()
        except FileNotFoundError:
            return None
        return cls.of_bytes(data, st)

    def same_content(self, other: FileStamp | None) -> bool:
        return other is not None and self.size == other.size and self.sha256 == other.sha256


class ExternalChangeError(RuntimeError):
    """The file on disk is no longer the one that was loaded."""

    def __init__(self, path: Path, expected: FileStamp | None, found: FileStamp | None):
        self.path = Path(path)
        self.expected = expected
        self.found = found
        if found is None:
            what = "was deleted"
        elif expected is None:
            what = "was created"
        else:
            what = "was changed"
        super().__init__(f"{path}: the file {what} by someone else since it was loaded")


def read_text_stamped(path: Path) -> tuple[str, FileStamp]:
    """Read a text file (UTF-8, or Latin-1 like :func:`robias_console.textfile.read_text`)
    and its stamp from the same bytes (newlines kept as they are)."""
    with open(path, "rb") as fh:
        st = os.fstat(fh.fileno())
        data = fh.read()
    return decode(data), FileStamp.of_bytes(data, st)


def changed_on_disk(path: Path, expected: FileStamp | None) -> bool:
    """True when the file's content is no longer the one ``expected`` describes.

    ``expected=None`` means "there was no file". A file only touched (same bytes, new mtime)
    does not count as changed.
    """
    found = FileStamp.of(Path(path))
    if found is None or expected is None:
        return (found is None) != (expected is None)
    return not found.same_content(expected)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # e.g. Windows: directories cannot be opened
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write_text(path: Path, text: str, expected: FileStamp | None,
                      *, force: bool = False) -> FileStamp:
    """Replace ``path`` by ``text`` atomically and return the new stamp.

    Parameters
    ----------
    path : Path
        The file to write; its folder must exist.
    text : str
        The whole new content, written as UTF-8 exactly (no newline translation).
    expected : FileStamp | None
        The stamp of the file when it was loaded (``None``: it did not exist). If the file
        on disk differs from it, nothing is written and :class:`ExternalChangeError` is raised.
    force : bool
        Overwrite even if the file was changed externally.

    Raises
    ------
    ExternalChangeError
        The file was changed, created or deleted by someone else since ``expected``.
    OSError
        Writing failed; the original file is untouched and no temporary file is left.
    """
    path = Path(path)
    if not force:
        if changed_on_disk(path, expected):
            raise ExternalChangeError(path, expected, FileStamp.of(path))
    folder = path.parent if str(path.parent) else Path(".")
    data = text.encode("utf-8")
    try:
        mode = os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        mode = None
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    tmp = Path(tmp_name)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(folder)
    st = os.stat(path)
    return FileStamp.of_bytes(data, st)
