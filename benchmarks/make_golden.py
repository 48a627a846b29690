"""Regenerate the golden recordings in ``recordings/`` (see docs/recordings.md).

    python benchmarks/make_golden.py            # all of them
    python benchmarks/make_golden.py NAME ...   # some of them

Each run is scripted in :mod:`robias_console.recording.golden` with its scenario file
``recordings/NAME.toml``; a recording is replaced only when its run ends with the expected
outcomes. Prints size, simulated time and outcomes of each.
"""

from __future__ import annotations

import sys
from pathlib import Path

from robias_console.recording.golden import GOLDEN, GoldenError, record_golden
from robias_console.recording.reader import read_recording

ROOT = Path(__file__).resolve().parent.parent / "recordings"


def main(names: list[str]) -> int:
    known = {g.name: g for g in GOLDEN}
    unknown = [n for n in names if n not in known]
    if unknown:
        print(f"unknown golden recording(s) {unknown}; known: {sorted(known)}", file=sys.stderr)
        return 2
    failed = 0
    for g in GOLDEN:
        if names and g.name not in names:
            continue
        try:
            path, outcomes = record_golden(g, ROOT)
        except GoldenError as exc:
            print(f"{g.name}: NOT WRITTEN: {exc}", file=sys.stderr)
            failed += 1
            continue
        rec = read_recording(path)
        print(f"{path.name:32s} {rec.file_size / 1e3:7.1f} kB  {rec.duration_s:6.1f} s  "
              f"{len(rec.cycles):5d} cycles  "
              + ", ".join(f"{o.result.value} {o.reason.value}" for o in outcomes))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
