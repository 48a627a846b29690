"""Exported files are written whole (a temporary file and a rename) with the usual mode."""

from __future__ import annotations

import os
import stat

from robias_console.interop.output import write_atomic


def test_write_atomic_leaves_the_whole_file_and_no_temporary_one(tmp_path):
    path = tmp_path / "ias.map"
    path.write_bytes(b"old")
    assert write_atomic(path, b"new contents") == 12
    assert path.read_bytes() == b"new contents"
    assert [p.name for p in tmp_path.iterdir()] == ["ias.map"]


def test_write_atomic_gives_the_file_the_mode_the_umask_allows(tmp_path):
    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "ias.yaml", b"image: ias.pgm\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "ias.yaml").stat().st_mode) == 0o644
