"""The log lines cycle records bring, in words for an operator.

The navigator's events are written for developers ("rule b: remove the door edge 38-37",
"corrected 0.005 m, 0.3 deg") and some say what another line says too (the ``error`` event and
the outcome). :class:`Narrator` turns each record into the operator's lines: metres with two
decimals, degrees with one, no float reprs, one line per happening, the alternative rules
said in words, a detour announced with its new route. Events it does not know keep their text.
It remembers what it needs between records (the last route, a pending alternative), so one
narrator reads one stream (the live session, or a recording from its start).
"""

from __future__ import annotations

import math
import re

from robias_console.record import OPERATOR
from robias_console.tui.door_names import door_name

_RULE = re.compile(r"(?P<letter>[a-d]): remove (?:all edges of the occupied door point "
                   r"(?P<point>\d+)|the door edge (?P<da>\d+)-(?P<db>\d+)|"
                   r"the edge (?P<ea>\d+)-(?P<eb>\d+))")


_DEG = re.compile(r"(\d) deg\b")  # the core says "2.2 deg"; the console says "2.2°"


def metres(x: float) -> str:
    """``"12.36"``: metres with two decimals (no ``-0.00``).

    >>> metres(12.35974896665092), metres(-0.001)
    ('12.36', '0.00')
    """
    text = f"{x:.2f}"
    return "0.00" if text == "-0.00" else text


def point_text(x: float, y: float) -> str:
    """``"16.20, 8.35 m"``."""
    return f"{metres(x)}, {metres(y)} m"


def door_text(x: float, y: float, names: dict | None = None) -> str:
    """``"door at 16.20, 8.35 m"``, with the door's name from the map when it has one."""
    name = door_name(names, (x, y)) if names else None
    return f"door at {point_text(x, y)}" + (f" ({name})" if name else "")


def command_text(kind: str, args: dict, names: dict | None = None) -> str:
    """An operator command in words, from its recorded ``kind`` and ``args`` (SI units);
    ``names`` are the doors' names (:func:`~robias_console.tui.door_names.door_names`).

    >>> command_text("obstacle", {"box": [12.35974896665092, 9.1, 12.85974896665092, 9.6]})
    'box dropped at 12.61, 9.35 m'
    >>> command_text("door", {"x": 16.2, "y": 8.35, "open": False})
    'door at 16.20, 8.35 m closed'
    """
    a = args
    if kind == "goto":
        return f"GoTo {a.get('station')}"
    if kind == "resume":
        return "Resume: continue" if a.get("proceed") else "Resume: abort"
    if kind == "stop":
        return "Stop"
    if kind == "door":
        return f"{door_text(a['x'], a['y'], names)} {'opened' if a.get('open') else 'closed'}"
    if kind == "obstacle":
        if "box" in a:
            x1, y1, x2, y2 = a["box"]
            return f"box dropped at {point_text((x1 + x2) / 2, (y1 + y2) / 2)}"
        x, y, r = a["circle"]
        return f"round obstacle ({metres(r)} m) dropped at {point_text(x, y)}"
    if kind == "remove_obstacle":
        return f"obstacle {a.get('id')} removed"
    if kind == "waypoints":
        return "new waypoint file loaded"
    return kind


def _alternative_text(text: str) -> str:
    """The alternative rule of ``text`` in words (``text`` itself when it is not one)."""
    m = _RULE.search(text)
    if m is None:
        return text
    if m["da"]:
        return f"trying another way than through the door between {m['da']} and {m['db']}"
    if m["point"]:
        return f"point {m['point']} at a door is occupied: looking for another way"
    return f"the way from {m['ea']} to {m['eb']} is blocked: looking for another way"


class Narrator:
    """Reads cycle records one by one and says what happened, as ``(text, kind)`` lines.

    Parameters
    ----------
    echo_commands : bool
        Also say the operator's own commands of the records (a replay does; the live console
        has said them itself when they were given). Commands from another source (the tour
        guide) are always said.
    door_names : dict, optional
        The doors' names from the waypoint file (``{(x, y): name}``).

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> ev = NS(kind="plan", text="sequence 1 32 5", data={"sequence": [1, 32, 5]})
    >>> rec = NS(commands=(), output=NS(events=(ev,), outcome=None, fix=None))
    >>> Narrator().lines(rec)
    [('route 1 32 5', 'event')]
    """

    def __init__(self, echo_commands: bool = True, door_names: dict | None = None):
        self.echo_commands = echo_commands
        self.door_names = door_names or {}
        self._detour = False

    def lines(self, rec) -> list[tuple[str, str]]:
        """The messages of one cycle record, in the order they happened."""
        out: list[tuple[str, str]] = []
        for c in rec.commands:  # the live console said its own already; not the guide's
            if self.echo_commands or c.source != OPERATOR:
                out.append((f"{c.source}: {command_text(c.kind, c.args, self.door_names)}",
                            "console"))
        for e in rec.output.events:
            line = self._event(e, rec)
            if line is not None:
                out.append(line)
        o = rec.output.outcome
        if o is not None:
            self._detour = False
            if o.ok:
                out.append((f'station {o.station} reached: "{o.message}"', "visitor"))
            else:
                out.append((f'ERROR, {o.reason.value} (station {o.station}): "{o.message}"',
                            "error"))
        return out

    def _event(self, e, rec) -> tuple[str, str] | None:
        kind, data = e.kind, e.data
        if kind in ("goto", "resume", "stop", "error", "reached"):
            return None  # said by the operator's command and by the outcome line
        if kind == "state":
            return None  # the status panel shows the state; its changes are for recordings
        if kind == "fix" and "moved_m" in data:  # each fix of a cycle says its own
            return (f"localized at {data['point']} ({data['method']}): corrected by "
                    f"{metres(data['moved_m'])} m, {data['turned_deg']:.1f}°", "fix")
        if kind == "fix" or kind == "localized":
            fix = rec.output.fix
            if fix is None:
                return e.text, "fix"
            moved = math.hypot(fix.after.x - fix.before.x, fix.after.y - fix.before.y)
            turned = abs(math.degrees(math.remainder(fix.after.theta - fix.before.theta,
                                                     2 * math.pi)))
            return (f"localized at {fix.point} ({fix.method}): corrected by {metres(moved)} m, "
                    f"{turned:.1f}°", "fix")
        if kind == "alternative":
            self._detour = True
            return _alternative_text(e.text), "warning"
        if kind == "plan" and "sequence" in data:
            route = " ".join(map(str, data["sequence"]))
            if self._detour:
                self._detour = False
                return f"detour: new route {route}", "warning"
            return f"route {route}", "event"
        if kind == "doorclosed" and "door" in data:
            x, y = data["door"]
            return f"{door_text(x, y, self.door_names)} is closed", "warning"
        return _DEG.sub("\\1°", e.text), "event"


