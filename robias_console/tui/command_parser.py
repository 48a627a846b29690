"""The console's command line (``:``): text in, a :class:`ConsoleCommand` or an error out.

Grammar (case-insensitive, words may be abbreviated to their first letter where shown)::

    goto N | g N                    GoTo station N
    resume continue|abort | r c|a   Resume (also yes/no, 1/0, true/false)
    stop | s                        stop the robot: the running GoTo ends with an ERROR
    pause | run | toggle            pause or run the simulation
    speed N | speed max | speed +|- simulation speed factor
    door open|close|toggle [X Y]    a door (X Y in mm; default: the door nearest the cursor)
    obstacle [X Y] | drop [X Y]     drop a box (X Y in mm; default: at the cursor)
    remove [X Y]                    remove the obstacle there (default: at the cursor)
    record [on|off] | rec [on|off]  recording (no word: toggle)
    open FILE                       replay a recording
    seek SECONDS | step [N]         replay only
    zoom in|out|fit | follow | braille   the map
    layer NAME [on|off]             show or hide a map layer (laser sonar path circles labels truth)
    legend                          what the map's characters and the keys mean
    edit | quit | help

Examples
--------
>>> parse_command("g 5")
ConsoleCommand(name='goto', args={'station': 5})
>>> parse_command("resume abort")
ConsoleCommand(name='resume', args={'proceed': False})
>>> parse_command("door close 12600 8350")
ConsoleCommand(name='door', args={'open': False, 'at': (12.6, 8.35)})

:func:`command_action` names the screen action a command runs: the same action a key runs,
with the arguments typed.

>>> command_action(parse_command("door close 12600 8350"))
'door(False, (12.6, 8.35))'
"""

from __future__ import annotations

import math
import shlex
from dataclasses import dataclass, field

MM = 0.001


@dataclass(frozen=True, slots=True)
class ConsoleCommand:
    """A parsed command: ``name`` and its arguments (SI units: metres, seconds)."""

    name: str
    args: dict = field(default_factory=dict)


class CommandError(ValueError):
    """A command line that does not parse; the message says what was expected."""


_YES = {"c", "continue", "y", "yes", "1", "true", "on", "proceed"}
_NO = {"a", "abort", "n", "no", "0", "false", "off", "stop"}

HELP = (
    "goto N | resume continue|abort | stop | pause | run | speed N|max|+|- | "
    "door open|close|toggle [X Y] | obstacle [X Y] | remove [X Y] | record [on|off] | "
    "open FILE | seek S | step [N] | "
    "zoom in|out|fit | follow | braille | layer NAME [on|off] | legend | edit | quit"
)


def _int(word: str, what: str) -> int:
    try:
        return int(word)
    except ValueError:
        raise CommandError(f"{what}: expected a whole number, got `{word}`") from None


def _float(word: str, what: str) -> float:
    try:
        v = float(word)
    except ValueError:
        raise CommandError(f"{what}: expected a number, got `{word}`") from None
    if not math.isfinite(v):
        raise CommandError(f"{what}: `{word}` is not a finite number")
    return v


def _at(words: list[str], cmd: str) -> dict:
    if not words:
        return {}
    if len(words) != 2:
        raise CommandError(f"`{cmd}` takes a position `X Y` in mm, or nothing for the cursor")
    return {"at": (_float(words[0], cmd) * MM, _float(words[1], cmd) * MM)}


def parse_command(text: str) -> ConsoleCommand:
    """Parse one command line; raises :class:`CommandError` with a helpful message."""
    try:
        words = shlex.split(text.strip())
    except ValueError as e:
        raise CommandError(f"cannot read the line: {e}") from None
    if not words:
        raise CommandError("empty command; try `help`")
    head, rest = words[0].lower(), words[1:]
    if head in ("g", "goto", "go"):
        if len(rest) != 1:
            raise CommandError("`goto` takes a station number: `goto 5`")
        return ConsoleCommand("goto", {"station": _int(rest[0], "goto")})
    if head in ("r", "resume"):
        if len(rest) != 1 or rest[0].lower() not in _YES | _NO:
            raise CommandError("`resume` takes `continue` or `abort`")
        return ConsoleCommand("resume", {"proceed": rest[0].lower() in _YES})
    if head in ("pause", "run", "toggle"):
        if rest:
            raise CommandError(f"`{head}` takes no arguments")
        return ConsoleCommand(head)
    if head == "speed":
        if len(rest) != 1:
            raise CommandError("`speed` takes a factor (1, 10, ...), `max`, `+` or `-`")
        w = rest[0].lower()
        if w.endswith("x") and w[:-1].replace(".", "", 1).isdigit():
            w = w[:-1]
        if w in ("+", "-"):
            return ConsoleCommand("speed", {"step": 1 if w == "+" else -1})
        if w in ("max", "inf", "fastest"):
            return ConsoleCommand("speed", {"factor": math.inf})
        f = _float(w, "speed")
        if f < 1:
            raise CommandError("`speed` is at least 1 (real time)")
        return ConsoleCommand("speed", {"factor": f})
    if head in ("door", "d"):
        if not rest or rest[0].lower() not in ("open", "close", "closed", "toggle"):
            raise CommandError("`door` takes `open`, `close` or `toggle`, then X Y in mm")
        state = rest[0].lower()
        args = {"open": None if state == "toggle" else state == "open"}
        args.update(_at(rest[1:], "door"))
        return ConsoleCommand("door", args)
    if head in ("obstacle", "drop", "box", "b"):
        return ConsoleCommand("obstacle", _at(rest, head))
    if head in ("remove", "rm"):
        return ConsoleCommand("remove", _at(rest, head))
    if head in ("record", "rec"):
        if not rest:
            return ConsoleCommand("record", {"on": None})
        if len(rest) != 1 or rest[0].lower() not in ("on", "off"):
            raise CommandError("`record` takes `on` or `off`")
        return ConsoleCommand("record", {"on": rest[0].lower() == "on"})
    if head in ("open", "replay", "o"):
        if len(rest) != 1:
            raise CommandError("`open` takes the path of a recording (.mcap)")
        return ConsoleCommand("open", {"path": rest[0]})
    if head == "seek":
        if len(rest) != 1:
            raise CommandError("`seek` takes a time in seconds")
        t = _float(rest[0], "seek")
        if t < 0:
            raise CommandError("`seek` takes a time of at least 0 s")
        return ConsoleCommand("seek", {"time": t})
    if head == "step":
        if len(rest) > 1:
            raise CommandError("`step` takes an optional number of cycles")
        n = _int(rest[0], "step") if rest else 1
        return ConsoleCommand("step", {"cycles": n})
    if head == "zoom":
        if len(rest) != 1 or rest[0].lower() not in ("in", "out", "fit"):
            raise CommandError("`zoom` takes `in`, `out` or `fit`")
        return ConsoleCommand("zoom", {"how": rest[0].lower()})
    if head == "layer":
        if not 1 <= len(rest) <= 2 or (len(rest) == 2 and rest[1].lower() not in ("on", "off")):
            raise CommandError("`layer` takes a layer name and optionally `on` or `off`: "
                               "`layer laser off`")
        on = None if len(rest) == 1 else rest[1].lower() == "on"
        return ConsoleCommand("layer", {"name": rest[0].lower(), "on": on})
    if head in ("follow", "braille", "edit", "quit", "q", "help", "h", "?", "stop", "s",
                "legend"):
        if rest:
            raise CommandError(f"`{head}` takes no arguments")
        name = {"q": "quit", "h": "help", "?": "help", "s": "stop"}.get(head, head)
        return ConsoleCommand(name)
    raise CommandError(f"unknown command `{words[0]}`; try `help`")


def command_action(cmd: ConsoleCommand) -> str:
    """The Textual action (on the active screen) that carries out ``cmd``.

    >>> command_action(parse_command("goto 5")), command_action(parse_command("speed max"))
    ('goto(5)', "speed('max')")
    >>> command_action(parse_command("obstacle")), command_action(parse_command("remove 1 2"))
    ('obstacle(None, False)', 'obstacle((0.001, 0.002), True)')
    """
    a, n = cmd.args, cmd.name
    if n == "goto":
        return f"goto({a['station']!r})"
    if n == "resume":
        return f"resume({a['proceed']!r})"
    if n in ("pause", "run", "toggle"):
        return f"pause({ {'pause': True, 'run': False}.get(n)!r})"
    if n == "speed":
        if "step" in a:
            return "faster" if a["step"] > 0 else "slower"
        return "speed('max')" if math.isinf(a["factor"]) else f"speed({a['factor']!r})"
    if n == "door":
        return f"door({a['open']!r}, {a.get('at')!r})"
    if n in ("obstacle", "remove"):
        return f"obstacle({a.get('at')!r}, {n == 'remove'!r})"
    if n == "record":
        return f"record({a['on']!r})"
    if n == "open":
        return f"open({a['path']!r})"
    if n == "seek":
        return f"seek_to({a['time']!r})"
    if n == "step":
        return f"step({a['cycles']!r})"
    if n == "zoom":
        return f"zoom_{a['how']}"
    if n == "layer":
        return f"layer({a['name']!r}, {a['on']!r})"
    if n == "quit":
        return "quit_console"
    return n  # follow, braille, edit, help, stop, legend: no arguments
