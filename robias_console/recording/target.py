"""Where a recording is written: never over a user's file unless asked, never over the map.

A recording to ``run.mcap`` is written to ``run.mcap.partial`` (or ``run.mcap.2.partial``
when that name is taken: nothing existing is ever opened for writing) and renamed to
``run.mcap`` when the recorder is closed. So a run that dies early leaves the partial file
beside whatever ``run.mcap`` was, and a killed recording stays readable under its partial
name (``robias info run.mcap.partial``).

Rules, checked before the first byte is written:

* an existing target is replaced only with ``force`` (``--force``);
* a file of the map the session runs on (its world file, ``interpoints.txt``, a scenario in
  its ``scenarios/`` folder) or of the scenario it runs is never replaced, even with
  ``force``;
* a target that is not a regular file (a folder, FIFO, device) is refused.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> t = RecordingTarget.open(folder / "run.mcap")
>>> t.partial.name
'run.mcap.partial'
>>> _ = t.file.write(b"data"); t.commit()
>>> (folder / "run.mcap").read_bytes(), t.partial.exists()
(b'data', False)
>>> try:
...     RecordingTarget.open(folder / "run.mcap")
... except RecordTargetError as exc:
...     print(str(exc).split(":", 1)[1].strip()[:20])
the file exists; giv
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from robias_console.paths import interpoints_file, world_file

PARTIAL_SUFFIX = ".partial"
MAX_PARTIAL_TRIES = 100


class RecordTargetError(OSError):
    """A recording cannot (or must not) be written to the file asked for; the message says
    which file and why."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "cannot write the recording"


def partial_path(path: Path, n: int = 1) -> Path:
    """The ``n``-th temporary name of a recording to ``path`` (``run.mcap.partial``,
    ``run.mcap.2.partial``, ...)."""
    path = Path(path)
    middle = "" if n == 1 else f".{n}"
    return path.with_name(f"{path.name}{middle}{PARTIAL_SUFFIX}")


def map_files(map_dir: str | Path | None) -> list[Path]:
    """The files of a map folder a recording must never replace: its world file,
    ``interpoints.txt`` and the scenarios in ``scenarios/``."""
    if not map_dir:
        return []
    md = Path(map_dir)
    files = [world_file(md), interpoints_file(md)]
    try:
        files += sorted(md.glob("*.wld")) + sorted((md / "scenarios").glob("*.toml"))
    except OSError:
        pass
    return files


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_target(path: Path, *, force: bool = False, protect: Iterable[Path] = ()) -> None:
    """Raise :class:`RecordTargetError` when a recording must not be written to ``path``."""
    path = Path(path)
    for p in protect:
        if _same(path, Path(p)):
            raise RecordTargetError(f"{path}: is {Path(p)}, a file of the map or scenario "
                                    "this session runs on: record to another file")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise RecordTargetError(f"{path}: cannot write the recording: "
                                f"{exc.strerror or exc}") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise RecordTargetError(f"{path}: is a folder: give a file name for the recording")
        if not stat.S_ISREG(st.st_mode):
            from robias_console.textfile import kind_of

            raise RecordTargetError(f"{path}: is {kind_of(st.st_mode)}, not a regular file: "
                                    "record to a file")
        if not force:
            raise RecordTargetError(f"{path}: the file exists; give --force to replace it, "
                                    "or record to another name")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise RecordTargetError(f"{path}: no such folder {parent}")


@dataclass
class RecordingTarget:
    """An open temporary file for a recording to ``path``; :meth:`commit` renames it."""

    path: Path
    partial: Path
    file: BinaryIO
    force: bool = False
    committed: bool = False

    @classmethod
    def open(cls, path: Path, *, force: bool = False,
             protect: Iterable[Path] = ()) -> RecordingTarget:
        """Check ``path`` (see :func:`check_target`) and create its temporary file."""
        path = Path(path)
        protect = list(protect)
        check_target(path, force=force, protect=protect)
        flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
        for n in range(1, MAX_PARTIAL_TRIES + 1):
            partial = partial_path(path, n)
            try:
                fd = os.open(partial, flags, 0o644)
            except FileExistsError:
                continue
            except OSError as exc:
                raise RecordTargetError(f"{partial}: cannot write the recording: "
                                        f"{exc.strerror or exc}") from None
            return cls(path, partial, os.fdopen(fd, "wb"), force)
        raise RecordTargetError(f"{path}: {MAX_PARTIAL_TRIES} unfinished recordings "
                                f"{partial_path(path)} ... exist beside it: remove them")

    def commit(self) -> None:
        """Close the temporary file and give it its name (replacing an existing file only
        with ``force``; then the file that appeared meanwhile is kept and this is an error)."""
        if self.committed:
            return
        self.committed = True
        self.file.flush()
        try:
            os.fsync(self.file.fileno())
        except OSError:
            pass
        self.file.close()
        if self.force:
            os.replace(self.partial, self.path)
            return
        try:
            os.link(self.partial, self.path)  # fails instead of replacing a file
        except FileExistsError:
            raise RecordTargetError(f"{self.path}: a file of that name appeared while "
                                    f"recording; the recording is kept as {self.partial}"
                                    ) from None
        except OSError as exc:
            if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EXDEV,
                                 errno.EMLINK):
                raise
            if self.path.exists():  # a file system without hard links
                raise RecordTargetError(f"{self.path}: a file of that name appeared while "
                                        f"recording; the recording is kept as "
                                        f"{self.partial}") from None
            os.rename(self.partial, self.path)
            return
        os.unlink(self.partial)
