"""Atomic save of the editor: temp file + fsync + rename, external changes noticed."""

from __future__ import annotations

import os

import pytest

from robias_console.tui import atomic
from robias_console.tui.atomic import (
    ExternalChangeError,
    FileStamp,
    atomic_write_text,
    changed_on_disk,
    read_text_stamped,
)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_save_replaces_the_file_and_returns_its_new_stamp(tmp_path):
    p = tmp_path / "interpoints.txt"
    p.write_text("1 0 0\n")
    _, stamp = read_text_stamped(p)
    new = atomic_write_text(p, "1 1000 1000\n", stamp)
    assert p.read_text() == "1 1000 1000\n"
    assert new == FileStamp.of(p)
    assert _leftovers(tmp_path) == []


def test_save_keeps_the_file_mode(tmp_path):
    p = tmp_path / "interpoints.txt"
    p.write_text("a\n")
    os.chmod(p, 0o640)
    _, stamp = read_text_stamped(p)
    atomic_write_text(p, "b\n", stamp)
    assert os.stat(p).st_mode & 0o777 == 0o640


def test_a_crash_before_the_rename_leaves_the_old_file_whole(tmp_path, monkeypatch):
    p = tmp_path / "interpoints.txt"
    p.write_text("old content\n")
    _, stamp = read_text_stamped(p)

    def crash(src, dst):
        raise KeyboardInterrupt("killed between write and rename")

    monkeypatch.setattr(atomic.os, "replace", crash)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_text(p, "new content that never lands\n" * 1000, stamp)
    assert p.read_text() == "old content\n"
    assert _leftovers(tmp_path) == []


def test_a_failing_disk_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    p = tmp_path / "interpoints.txt"
    p.write_text("old\n")
    _, stamp = read_text_stamped(p)

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", full)
    with pytest.raises(OSError):
        atomic_write_text(p, "new\n", stamp)
    assert p.read_text() == "old\n"
    assert _leftovers(tmp_path) == []


def test_an_external_change_is_noticed_before_overwriting(tmp_path):
    p = tmp_path / "interpoints.txt"
    p.write_text("mine\n")
    _, stamp = read_text_stamped(p)
    p.write_text("theirs\n")
    with pytest.raises(ExternalChangeError, match="changed by someone else"):
        atomic_write_text(p, "mine, edited\n", stamp)
    assert p.read_text() == "theirs\n"


def test_force_overwrites_an_external_change(tmp_path):
    p = tmp_path / "interpoints.txt"
    p.write_text("mine\n")
    _, stamp = read_text_stamped(p)
    p.write_text("theirs\n")
    atomic_write_text(p, "mine, edited\n", stamp, force=True)
    assert p.read_text() == "mine, edited\n"


def test_touching_the_file_is_not_a_change(tmp_path):
    p = tmp_path / "interpoints.txt"
    p.write_text("same\n")
    _, stamp = read_text_stamped(p)
    os.utime(p, ns=(stamp.mtime_ns + 5_000_000_000, stamp.mtime_ns + 5_000_000_000))
    assert not changed_on_disk(p, stamp)


def test_a_file_created_or_deleted_meanwhile_is_a_change(tmp_path):
    p = tmp_path / "new.txt"
    assert not changed_on_disk(p, None)
    p.write_text("x")
    assert changed_on_disk(p, None)
    stamp = FileStamp.of(p)
    p.unlink()
    with pytest.raises(ExternalChangeError, match="deleted"):
        atomic_write_text(p, "y", stamp)


def test_text_is_written_byte_exact(tmp_path):
    p = tmp_path / "crlf.txt"
    atomic_write_text(p, "1 0 0\r\nEDGE 1 32 ; ümlaut\r\n", None)
    assert p.read_bytes() == "1 0 0\r\nEDGE 1 32 ; ümlaut\r\n".encode()
