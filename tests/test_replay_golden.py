"""The golden recordings in recordings/ still replay identically with today's navigator.

When behaviour changes on purpose, regenerate them: ``python benchmarks/make_golden.py``
(docs/recordings.md).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from robias_console.recording.check import check
from robias_console.recording.golden import GOLDEN
from robias_console.recording.reader import read_recording

RECORDINGS = Path(__file__).resolve().parent.parent / "recordings"
FILES = sorted(RECORDINGS.glob("*.mcap"))


def test_every_golden_run_has_its_recording_and_scenario():
    for g in GOLDEN:
        assert (RECORDINGS / f"{g.name}.mcap").is_file(), g.name
        assert (RECORDINGS / f"{g.name}.toml").is_file(), g.name


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_golden_recording_replays_identically(path):
    rec = read_recording(path)
    assert rec.complete, rec.problem
    result = check(rec)
    assert result.difference is None, (
        f"{path.name}: {result.difference.describe()}\n"
        "if this change of behaviour is intended, run `python benchmarks/make_golden.py`")
    assert result.cycles == len(rec.cycles) > 0


@pytest.mark.parametrize("g", GOLDEN, ids=[g.name for g in GOLDEN])
def test_golden_recording_ends_with_its_expected_outcomes(g):
    rec = read_recording(RECORDINGS / f"{g.name}.mcap")
    assert tuple(o.reason for o in rec.outcomes) == g.expected


def test_golden_scenario_text_travels_in_its_recording():
    for g in GOLDEN:
        rec = read_recording(RECORDINGS / f"{g.name}.mcap")
        assert rec.scenario_text == (RECORDINGS / f"{g.name}.toml").read_text(encoding="utf-8")


def test_a_golden_run_with_a_world_change_resimulates_identically():
    """way_blocked_resume removes an obstacle: re-simulation must apply it at the same cycle."""
    from robias_console.recording.check import resimulate

    rec = read_recording(RECORDINGS / "way_blocked_resume.mcap")
    assert "remove_obstacle" in [c.kind for cy in rec.cycles for c in cy.commands]
    result = resimulate(rec)
    assert result.difference is None, result.difference.describe()
