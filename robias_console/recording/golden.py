"""The golden recordings in ``recordings/``: what each one runs, and how to make it again.

Each golden recording is a short scripted session on the IAS map: a scenario file kept beside
the recording (``recordings/NAME.toml``) and a script of operator steps. The tests replay
every ``recordings/*.mcap`` with the replay check; when behaviour changes on purpose,
``python benchmarks/make_golden.py`` regenerates them (docs/recordings.md).

Script steps::

    ("goto", station)          queue GoTo(station)
    ("until_outcome", s)       step until the navigator reports an outcome (at most s seconds)
    ("resume", proceed)        queue Resume(proceed)
    ("wait", s)                step s simulated seconds
    ("remove_obstacle", name)  the operator takes the obstacle of that name out of the world
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from core.events import Outcome, Reason
from robias_console.recording.writer import Recorder

RECORDINGS = Path(__file__).resolve().parents[2] / "recordings"
"""The golden recordings of a source tree (``recordings/`` beside the packages)."""


@dataclass(frozen=True)
class Golden:
    name: str
    description: str
    script: tuple[tuple, ...]
    expected: tuple[Reason, ...]
    """The outcomes the run must end with, in order (checked when making it)."""


GOLDEN: tuple[Golden, ...] = (
    Golden("nominal_leg", "a nominal leg: from the corridor into PC-Labor 2, station 2",
           (("goto", 2), ("until_outcome", 120.0), ("wait", 0.5)),
           (Reason.REACHED,)),
    Golden("door_closed_alternative",
           "the east door of Prozesslabor 2 is closed: the robot finds it closed and takes "
           "the west door to station 7",
           (("goto", 7), ("until_outcome", 240.0), ("wait", 0.5)),
           (Reason.REACHED,)),
    Golden("way_blocked_resume",
           "boxes block the corridor: way blocked; the operator takes them away and says "
           "Resume(continue), and the robot reaches station 2",
           (("goto", 2), ("until_outcome", 60.0), ("wait", 1.0), ("remove_obstacle", "boxes"),
            ("wait", 1.0), ("resume", True), ("until_outcome", 120.0), ("wait", 0.5)),
           (Reason.WAY_BLOCKED, Reason.REACHED)),
)


class GoldenError(Exception):
    """A golden run did not end as specified (the recording is not written)."""


def record_golden(g: Golden, folder: Path) -> tuple[Path, list[Outcome]]:
    """Run ``g`` with its scenario ``folder/NAME.toml`` and record ``folder/NAME.mcap``.

    The recording is written to a temporary name and moved into place only when the run
    ended with the expected outcomes.
    """
    from robias_console.session import Session

    scenario = folder / f"{g.name}.toml"
    session = Session(scenario_path=scenario)
    final = folder / f"{g.name}.mcap"
    tmp = folder / f".{g.name}.mcap.tmp"
    recorder = Recorder(tmp, session.meta, world=session.world, waypoints=session.waypoints,
                        force=True)  # tmp is our own name: a stale one is replaced
    session.add_listener(recorder.write)
    try:
        for step in g.script:
            kind = step[0]
            if kind == "goto":
                session.goto(step[1])
            elif kind == "resume":
                session.resume(step[1])
            elif kind == "wait":
                session.run_for(step[1])
            elif kind == "remove_obstacle":
                ids = [o.id for o in session.sim.truth().obstacles if o.name == step[1]]
                if not ids:
                    raise GoldenError(f"{g.name}: no obstacle named {step[1]!r}")
                for oid in ids:
                    session.remove_obstacle(oid)
            elif kind == "until_outcome":
                if session.run_until_outcome(step[1]) is None:
                    raise GoldenError(f"{g.name}: no outcome within {step[1]} s")
            else:
                raise ValueError(f"{g.name}: unknown script step {step!r}")
    finally:
        recorder.close(session.outcomes)
    got = tuple(o.reason for o in session.outcomes)
    if got != g.expected:
        tmp.unlink()
        raise GoldenError(f"{g.name}: outcomes {[r.value for r in got]}, expected "
                          f"{[r.value for r in g.expected]}")
    tmp.replace(final)
    return final, list(session.outcomes)
