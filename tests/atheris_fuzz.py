"""Coverage-guided fuzzing (atheris, libFuzzer) of one parser; not collected by pytest.

    python tests/atheris_fuzz.py world -runs=20000        # or waypoints, scenario, recording

The target turns libFuzzer's bytes into a file of its kind, starting from the shipped IAS
files (seed corpus) with a dictionary of the languages' words and hostile tokens
(``tests/fuzzhelpers.py``), and letting libFuzzer mutate towards new coverage of ``core``, ``sim``
and ``robias_console.recording``. A target fails (a crash report, exit code 1) on any exception
other than the parser's own error, and on any Python warning; ``-runs=N`` bounds a run,
``-max_total_time=S`` its time.
"""

from __future__ import annotations

import sys
import tempfile
import warnings
from pathlib import Path

import atheris

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

with atheris.instrument_imports(include=["core", "sim", "robias_console", "tomllib"]):
    from core.interpoints import parse_interpoints
    from core.world import parse_world
    from robias_console.recording.integrity import check_integrity_bytes
    from robias_console.recording.reader import RecordingError, read_recording
    from robias_console.textfile import decode
    from sim.scenario import ScenarioError, parse_scenario

MAP = ROOT / "maps" / "ias"
WORLD = parse_world((MAP / "Ias.wld").read_text())
WAYPOINTS = parse_interpoints((MAP / "interpoints.txt").read_text(), WORLD)
_TMP = Path(tempfile.mkdtemp(prefix="robias-atheris-")) / "input.mcap"


def world(data: bytes) -> None:
    w = parse_world(decode(data))
    parse_interpoints((MAP / "interpoints.txt").read_text(), w)


def waypoints(data: bytes) -> None:
    parse_interpoints(decode(data), WORLD)


def scenario(data: bytes) -> None:
    try:
        parse_scenario(decode(data), WAYPOINTS, source="fuzz.toml", world=WORLD)
    except ScenarioError:
        pass


def recording(data: bytes) -> None:
    check_integrity_bytes(data)
    _TMP.write_bytes(data)
    try:
        read_recording(_TMP)
    except RecordingError:
        pass


TARGETS = {"world": world, "waypoints": waypoints, "scenario": scenario,
           "recording": recording}
SEEDS = {"world": [MAP / "Ias.wld"], "waypoints": [MAP / "interpoints.txt"],
         "scenario": sorted((MAP / "scenarios").glob("*.toml")),
         "recording": [ROOT / "recordings" / "nominal_leg.mcap"]}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: {sys.argv[0]} {{{','.join(TARGETS)}}} [libFuzzer options]")
    kind = sys.argv.pop(1)
    target = TARGETS[kind]
    corpus = Path(tempfile.mkdtemp(prefix=f"robias-atheris-{kind}-"))
    for i, seed in enumerate(SEEDS[kind]):
        (corpus / f"seed{i}").write_bytes(seed.read_bytes())

    def one(data: bytes) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            target(data)

    from tests.fuzzhelpers import HOSTILE, KEYS, KEYWORD_LINES

    words = {*HOSTILE, *KEYWORD_LINES, *KEYS, "=", "[", "]", "[[", "]]", "{", "}", ",", "\n",
             '"', "true", "false", "nan", "inf", "-inf", "1e308", "0.05", "[sensors]",
             "[odometry]", "[faults]", "[[doors]]", "[[obstacles]]", "[[people]]"}
    dictionary = corpus.parent / f"{corpus.name}.dict"
    dictionary.write_text("".join(
        '"' + "".join(f"\\x{b:02x}" for b in w.encode("utf-8")) + '"\n'
        for w in sorted(words) if 0 < len(w.encode("utf-8")) <= 64))
    max_len = max(p.stat().st_size for p in SEEDS[kind]) * 2
    atheris.Setup([sys.argv[0], *sys.argv[1:], f"-max_len={max_len}",
                   f"-dict={dictionary}", str(corpus)], one)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
