"""Reading the map's text files, with one-line errors that name the file."""

from __future__ import annotations

from pathlib import Path


class FileProblem(Exception):
    """A file that cannot be read at all (missing, a folder, no permission)."""


def read_text(path: Path) -> str:
    """The text of ``path``: UTF-8, or Latin-1 for old files with umlauts in comments.

    Raises
    ------
    FileProblem
        With a one-line message naming the file.
    """
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise FileProblem(f"{path}: no such file") from None
    except IsADirectoryError:
        raise FileProblem(f"{path}: is a folder, not a file") from None
    except PermissionError:
        raise FileProblem(f"{path}: permission denied") from None
    except OSError as exc:
        raise FileProblem(f"{path}: cannot read: {exc.strerror or exc}") from None
    return decode(data)


def decode(data: bytes) -> str:
    """``data`` as UTF-8, or as Latin-1 when it is not UTF-8 (old files with umlauts)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")
