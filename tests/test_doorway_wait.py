"""No free path through a door is waited for before rule c cuts the door (issue 11): what
stands in a doorway's mouth is most often someone, who steps aside -- as for an occupied
door point without a displaced position. The navigator on the real map with the real
simulator, its scenario in ``tests/data/doorway/``.
"""

from __future__ import annotations

from pathlib import Path

from core.events import Event
from robias_console.legs import run_leg
from robias_console.paths import default_map_dir
from robias_console.record import CycleRecord
from robias_console.session import Session

DATA = Path(__file__).parent / "data" / "doorway"


def test_someone_standing_in_the_doorways_mouth_is_waited_for_and_station_2_reached():
    session = Session(default_map_dir(), DATA / "standing_in_door_mouth.toml")
    events: list[Event] = []

    def watch(rec: CycleRecord) -> None:
        events.extend(rec.output.events)

    result = run_leg(session, 2, max_time_s=300.0, on_cycle=watch)
    assert result.ok, [e.text for e in events[-5:]]
    (wait,) = [e for e in events if e.kind == "passerby" and "through the door" in e.text]
    assert wait.text.startswith("no free path towards 43 through the door between 33 and 43")
    assert wait.data["wait_s"] == 60.0
    assert [e for e in events if e.kind == "passed"]
    assert not [e for e in events if e.kind == "alternative"]   # rule c would cut the door
    assert result.forward_contacts == 0
