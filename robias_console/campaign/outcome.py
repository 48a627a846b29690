"""Whether a run met its family's expectation (pure functions over plain dictionaries).

A run's ``expect`` is a list of ``[outcome, reason]`` pairs (reason ``None``: any reason);
every leg that ran must end in one of them, and every station must have been driven to,
unless the tour stopped (``on_error = "stop"`` or ``"resume"``) at a leg that ended as
expected.

Examples
--------
>>> task = {"stations": [2, 3], "expect": [["OK", None]], "tour": True, "on_error": "skip"}
>>> met([{"outcome": "OK", "reason": "reached"}] * 2, task)
True
>>> met([{"outcome": "OK", "reason": "reached"}], task)
False
"""

from __future__ import annotations


def leg_accepted(leg: dict, expect: list) -> bool:
    """Whether ``leg`` ended in one of the ``expect`` pairs."""
    return any(leg.get("outcome") == o and (r is None or leg.get("reason") == r)
               for o, r in expect)


def met(legs: list[dict], task: dict) -> bool:
    """Whether the legs of a run met the task's expectation."""
    if not legs or not all(leg_accepted(leg, task["expect"]) for leg in legs):
        return False
    if len(legs) == len(task["stations"]):
        return True
    return legs[-1].get("outcome") == "ERROR"  # the tour stopped at an expected ERROR


def first_miss(legs: list[dict], task: dict) -> str:
    """What made a run miss its expectation, in a few words."""
    for leg in legs:
        if not leg_accepted(leg, task["expect"]):
            return f"GoTo({leg['station']}) {leg['outcome']} ({leg['reason']})"
    if len(legs) < len(task["stations"]):
        return f"{len(legs)} of {len(task['stations'])} legs driven"
    return "no leg driven"
