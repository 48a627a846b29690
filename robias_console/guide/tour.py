"""The thesis' tour guide, played over a guide client: GoTo each station, say what went wrong,
Resume as told.

After an ERROR the policy decides: ``resume`` waits ``resume_after_s`` (wall seconds: the
guide's own clock, while it asks the visitors for help) and sends Resume(continue), at most
``max_resumes`` times, then Resume(abort) and the tour ends; ``skip`` sends Resume(abort)
and goes on with the next station; ``stop`` sends Resume(abort) and ends the tour. A station
the navigator does not know (``invalid target``) leaves nothing to resume; a navigation the
operator stopped (``stopped by operator``) ends the tour whatever the policy.

Examples
--------
>>> class Scripted:  # a stand-in for GuideClient that answers from a list
...     def __init__(self, answers): self.answers, self.sent = list(answers), []
...     def goto(self, n): self.sent.append(("goto", n)); return self.answers.pop(0)
...     def resume(self, p): self.sent.append(("resume", p)); return self.answers.pop(0)
>>> ok = {"outcome": "OK", "reason": "reached", "message": "Here we are.", "station": 2}
>>> shut = {"outcome": "ERROR", "reason": "door closed", "message": "Door closed", "station": 3}
>>> end = {**shut, "reason": "aborted", "message": "Tour stopped"}
>>> guide = Scripted([ok, shut, end])
>>> [leg.reason for leg in run_tour(guide, [2, 3, 4], on_error="stop")]
['reached', 'door closed']
>>> guide.sent
[('goto', 2), ('goto', 3), ('resume', False)]
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

ON_ERROR = ("stop", "resume", "skip")
FINAL = frozenset({"invalid target", "stopped by operator", "aborted"})
"""Reasons after which the navigator waits for no Resume."""
STOPPED = "stopped by operator"


@dataclass
class Leg:
    """One station of the tour: how its GoTo ended (after any Resume), and the answers."""

    station: int
    outcome: str
    reason: str
    message: str
    resumes: int
    answers: list[dict]

    @property
    def ok(self) -> bool:
        return self.outcome == "OK"

    def to_dict(self) -> dict:
        return asdict(self)


def run_tour(guide, stations: Sequence[int], *, on_error: str = "stop",
             resume_after_s: float = 0.0, max_resumes: int = 3,
             say: Callable[[str], None] = lambda text: None,
             on_leg: Callable[[Leg], None] = lambda leg: None,
             sleep: Callable[[float], None] = time.sleep) -> list[Leg]:
    """Visit ``stations`` in order through ``guide`` (a GuideClient); the legs that were run.

    ``say`` is told each visitor message after an ERROR, as the guide would say it;
    ``on_leg`` each leg as it ends.
    """
    if on_error not in ON_ERROR:
        raise ValueError(f"on_error must be one of {', '.join(ON_ERROR)}, not {on_error!r}")
    legs: list[Leg] = []
    for station in stations:
        answer = guide.goto(station)
        answers, resumes = [answer], 0
        while answer["outcome"] != "OK" and answer["reason"] not in FINAL:
            say(answer["message"])
            if on_error == "resume" and resumes < max_resumes:
                sleep(resume_after_s)
                resumes += 1
                answer = guide.resume(True)
                answers.append(answer)
                continue
            answers.append(guide.resume(False))  # end this GoTo; the leg keeps its ERROR
            break
        legs.append(Leg(station, answer["outcome"], answer["reason"], answer["message"],
                        resumes, answers))
        on_leg(legs[-1])
        if not legs[-1].ok and (on_error != "skip" or answer["reason"] == STOPPED):
            break
    return legs
