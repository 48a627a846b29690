"""Property tests with hostile mutations (see ``tests/fuzzhelpers.py``): the world, waypoint
and scenario parsers and the recording reader answer every input with a result or their own
error -- never another exception, never a numpy warning. Each run is bounded (a few dozen
examples) so that the suite stays fast; ``tests/fuzz_campaign.py`` runs the long campaign.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.interpoints import parse_interpoints
from core.world import parse_world
from robias_console.recording.integrity import check_integrity_bytes
from robias_console.recording.reader import RecordingError, read_recording
from robias_console.recording.writer import Recorder
from robias_console.session import Session
from sim.scenario import ScenarioError, parse_scenario
from tests.fuzzhelpers import damage_recording, mutate_scenario, mutate_text

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "maps" / "ias"
WORLD_TEXT = (MAP / "Ias.wld").read_text()
POINTS_TEXT = (MAP / "interpoints.txt").read_text()
WORLD = parse_world(WORLD_TEXT)
WAYPOINTS = parse_interpoints(POINTS_TEXT, WORLD)
SCENARIOS = sorted((MAP / "scenarios").glob("*.toml"))
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(st.randoms(use_true_random=False))
def test_a_mutated_world_file_gives_diagnostics_never_an_exception(rng):
    text = mutate_text(WORLD_TEXT, rng)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        world = parse_world(text)
        parse_interpoints(POINTS_TEXT, world)  # the checks against a strange world
    assert all(d.line >= 1 and d.message for d in world.diagnostics)


@FAST
@given(st.randoms(use_true_random=False))
def test_a_mutated_waypoint_file_gives_diagnostics_never_an_exception(rng):
    text = mutate_text(POINTS_TEXT, rng)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        wp = parse_interpoints(text, WORLD)
    assert all(d.line >= 1 and d.message for d in wp.diagnostics)


@FAST
@given(st.randoms(use_true_random=False), st.sampled_from(SCENARIOS))
def test_a_mutated_scenario_is_a_scenario_or_a_scenario_error(rng, base):
    text = mutate_scenario(base.read_text(), rng)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            s = parse_scenario(text, WAYPOINTS, source="fuzz.toml", world=WORLD)
        except ScenarioError as exc:
            assert str(exc).startswith("fuzz.toml: ")
            return
    assert s.sensors.laser_period >= 0.1


@pytest.fixture(scope="module")
def small_recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzzrec") / "small.mcap"
    s = Session()
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(2)
    s.run_for(2.0)
    r.close(s.outcomes)
    return path.read_bytes()


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.randoms(use_true_random=False))
def test_a_damaged_recording_reads_or_is_a_recording_error(small_recording, tmp_path, rng):
    blob = damage_recording(small_recording, rng)
    check_integrity_bytes(blob)  # never raises, whatever the bytes
    path = tmp_path / "damaged.mcap"
    path.write_bytes(blob)
    try:
        rec = read_recording(path)
    except RecordingError as exc:
        assert str(exc).startswith(str(path))
        return
    assert rec.complete == (rec.problem is None)
    if blob != small_recording and rec.complete and rec.damage is None:
        # undetected only when the damage did not change what a reader needs: every cycle
        assert len(rec.cycles) == 20

