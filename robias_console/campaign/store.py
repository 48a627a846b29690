"""``results.jsonl``: one JSON object per finished run, appended and synced at once.

A campaign that is killed loses nothing it finished: each line is written, flushed and
``fsync``-ed as its run comes back. A line cut short by the kill (no newline yet) is cut off
when the file is opened again, so the next line starts clean.

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> with ResultsFile(d / "results.jsonl") as f:
...     f.append({"family": "n", "seed": 1})
>>> [r["seed"] for r in read_results(d / "results.jsonl")]
[1]
"""

from __future__ import annotations

import json
import os
from pathlib import Path


def read_results(path: Path) -> list[dict]:
    """The complete lines of ``path`` (none when it does not exist); a last line without
    its newline, or a line that is not a JSON object, is left out."""
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        return []
    out = []
    for line in data.split(b"\n")[:-1]:  # the part after the last newline is unfinished
        try:
            obj = json.loads(line)
        except ValueError:
            continue
        if isinstance(obj, dict):
            out.append(obj)
    return out


class ResultsFile:
    """Appends results to ``path``, each one durable before :meth:`append` returns."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._f = open(self.path, "ab+")  # noqa: SIM115 - closed by close()
        self._f.seek(0, os.SEEK_END)
        size = self._f.tell()
        if size:
            self._f.seek(0)
            data = self._f.read()
            keep = data.rfind(b"\n") + 1
            if keep != size:  # an unfinished last line, from a kill during a write
                self._f.truncate(keep)
        self._f.seek(0, os.SEEK_END)

    def append(self, result: dict) -> None:
        self._f.write(json.dumps(result, sort_keys=True, allow_nan=False).encode() + b"\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def close(self) -> None:
        self._f.close()

    def __enter__(self) -> ResultsFile:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def write_json_atomic(path: Path, obj: object) -> None:
    """Write ``obj`` as indented JSON to ``path`` through a temporary file and a rename."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2, sort_keys=True, allow_nan=False) + "\n",
                   encoding="utf-8")
    os.replace(tmp, path)
