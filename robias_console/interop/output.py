"""Writing exported files: whole or not at all, and a line saying what was written.

Examples
--------
>>> import tempfile
>>> path = Path(tempfile.mkdtemp()) / "ias.yaml"
>>> describe(path, write_atomic(path, b"image: ias.pgm\\n")).endswith("ias.yaml (15 B)")
True
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path


class OutputProblem(Exception):
    """A file that cannot be written (no such folder, no permission, disk full)."""


def write_atomic(path: Path, data: bytes) -> int:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename,
    so that a reader never sees half a file; returns the size in bytes.

    Raises
    ------
    OutputProblem
        With a one-line message naming the file.
    """
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputProblem(f"{folder}: no such folder")
    if path.is_dir():
        raise OutputProblem(f"{path}: is a folder, not a file")
    # not tempfile.mkstemp: its files are private (0600); this one gets the umask's mode
    tmp = folder / f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp"
    try:
        try:
            with open(tmp, "xb") as fh:
                fh.write(data)
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    except OSError as exc:
        raise OutputProblem(f"{path}: cannot write: {exc.strerror or exc}") from None
    return len(data)


def describe(path: Path, size: int) -> str:
    """``wrote PATH (12.3 kB)``."""
    return f"wrote {path} ({size / 1000:.1f} kB)" if size >= 1000 else f"wrote {path} ({size} B)"
