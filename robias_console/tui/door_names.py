"""Names of the doors, as the waypoint file's own comments give them.

``interpoints.txt`` has no name field, but its authors write a comment above each group of
edges ("; ; Edges: Prozesslabor 2, east door"); the console calls a DOOR edge's door by the
comment closest above it, so that an operator reads "Prozesslabor 2, east door" rather than
"12.60, 8.35 m".

Examples
--------
>>> text = "; ; Edges: PC-Labor 2, through its only door\\nEDGE 33 43 1.0 DOOR 16200 8350 H\\n"
>>> door_names(text)
{(16.2, 8.35): 'PC-Labor 2, through its only door'}
"""

from __future__ import annotations

import re

_DOOR = re.compile(r"^\s*EDGE\s+\S+\s+\S+\s+\S+\s+DOOR\s+(-?[\d.]+)\s+(-?[\d.]+)", re.I)
_PREFIX = re.compile(r"^(edges?|doors?)\s*:\s*", re.I)


def door_names(text: str) -> dict[tuple[float, float], str]:
    """``{(x, y) m: name}`` for every DOOR edge that has a comment line above it (the closest
    one, ``;`` and an ``Edges:`` prefix removed, the part in brackets left out)."""
    names: dict[tuple[float, float], str] = {}
    comment = ""
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith(";"):
            words = _PREFIX.sub("", stripped.lstrip("; ").strip())
            comment = re.sub(r"\s*\(.*?\)\s*$", "", words).strip()
            continue
        m = _DOOR.match(line)
        if m and comment:
            try:
                at = (round(float(m[1]) / 1000, 4), round(float(m[2]) / 1000, 4))
            except ValueError:
                continue
            names.setdefault(at, comment)
    return names


def door_name(names: dict[tuple[float, float], str], at: tuple[float, float]) -> str | None:
    """The name of the door at ``at`` (within 2 mm), or ``None``."""
    for (x, y), name in names.items():
        if abs(x - at[0]) < 2e-3 and abs(y - at[1]) < 2e-3:
            return name
    return None
