"""Mutators of map files, scenarios and recordings, shared by the fuzz tests and the campaign
(``tests/fuzz_campaign.py``). Each takes a ``random.Random`` so that a run is reproducible
from its seed (hypothesis hands one in with ``st.randoms()``).

>>> import random
>>> mutate_text("width 2000\\nheight 1000\\n", random.Random(1)) != "width 2000\\nheight 1000\\n"
True
"""

from __future__ import annotations

import random
import tomllib

HOSTILE = [
    "9" * 5000, "-" + "7" * 4400, "1" + "0" * 400, "1e308", "-1e308", "1e309", "1e-320",
    "nan", "-nan", "inf", "-inf", "0", "-0", "+0", "00000000001", "1,5", "0x10", "1_000",
    "", " ", "\t", "\x00", "\ufeff", "\u202e", "ü", "€", "😀", "\r", ";", "; comment",
    "a" * 300, "EDGE", "DOOR", "CORNER", "CORRIDOR", "WALL", "push", "pop", "width",
    "height", "position", "HORIZONTAL", "VERTICAL", "CONCAVE", "CONVEX", "1", "2", "31",
    "32", "99", "-1", "360", "361", "-360", "21600", "9600", "0.0001", "12.5e3", "4294967296",
    "18446744073709551616",
]
KEYWORD_LINES = [
    "push 1000 1000 90", "pop", "push 0 0 1e308", "width 1e308", "height -5",
    "position 1000 1000 0", "EDGE 1 2", "EDGE 1 1", "EDGE 2 3 1.0 DOOR 100 100 HORIZONTAL",
    "CORNER 1000 1000 0 CONCAVE", "40 1000 1000 0 CORRIDOR 2000 HORIZONTAL",
    "41 1e300 1e300 0", "EDGE " + "9" * 5000 + " 2", "9" * 5000 + " 1 1 0",
    "0 0 37200 0", "laser", "sonar", "all", "push " + "1" * 5000 + " 0 0",
]


def _lines(text: str) -> list[str]:
    return text.split("\n")


def mutate_text(text: str, rng: random.Random, edits: int | None = None) -> str:
    """``text`` after 1..6 edits: lines deleted, duplicated, swapped, inserted, tokens
    replaced by hostile ones, bytes flipped, the text cut."""
    lines = _lines(text)
    for _ in range(edits if edits is not None else rng.randint(1, 6)):
        if not lines:
            lines = [""]
        i = rng.randrange(len(lines))
        op = rng.choice(["delete", "duplicate", "swap", "insert", "token", "token", "token",
                         "chars", "truncate", "join"])
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "insert":
            lines.insert(i, rng.choice(KEYWORD_LINES))
        elif op == "token":
            toks = lines[i].split(" ") or [""]
            k = rng.randrange(len(toks))
            toks[k] = rng.choice(HOSTILE)
            lines[i] = " ".join(toks)
        elif op == "chars":
            s = lines[i]
            k = rng.randrange(len(s) + 1)
            lines[i] = s[:k] + "".join(chr(rng.choice([0, 9, 10, 13, 32, 45, 46, 48, 57, 101,
                                                      0xFEFF, 0xFC, 0x7F, 0x2028]))
                                       for _ in range(rng.randint(1, 4))) + s[k + 1:]
        elif op == "truncate":
            lines[i] = lines[i][:rng.randrange(len(lines[i]) + 1)]
        elif op == "join" and i + 1 < len(lines):
            lines[i] = lines[i] + " " + lines.pop(i + 1)
    out = "\n".join(lines)
    if rng.random() < 0.05:
        out = "\ufeff" + out
    return out


# -- scenarios --------------------------------------------------------------------------

HOSTILE_VALUES = [
    1e308, -1e308, float("inf"), float("-inf"), float("nan"), 0, -1, 10**30, -(10**30),
    2**63, 2**64, 0.05, 0.1, 0.15, 1e-300, True, False, "", "closed", "open", "laser",
    "x" * 200, [], [1], [1, 2], [1, 2, 3], [1, 2, 3, 4], [1e308] * 4, [[1, 2]], {},
    {"a": 1}, [21600, 9600, 180], [-4000, 9600, 0], [0, 0, 37200, 30000],
    [21400, 9400, 21800, 9800], [15000, 50, 90], [[5000, 9600], [15000, 9600]],
]
KEYS = ["name", "seed", "start", "start_offset", "odometry", "sensors", "doors", "obstacles",
        "people", "faults", "scale_error", "heading_drift_deg_per_m", "noise", "laser_period",
        "laser_range_sigma", "laser_angle_sigma", "sonar_range_sigma", "at", "state",
        "at_time", "box", "circle", "visible_to", "sonar_rows", "path", "speed", "loop",
        "start_time", "radius", "laser_off_at", "sonar_off_at", "unknown"]


def toml_value(v) -> str:
    """``v`` written as TOML (floats in repr form; inf and nan in TOML's spelling)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def toml_dumps(data: dict) -> str:
    """A scenario dict as TOML text (tables and arrays of tables as inline values)."""
    return "\n".join(f"{k} = {toml_value(v)}" for k, v in data.items()) + "\n"


def _mutate_value(data, rng: random.Random, depth: int = 0):
    if isinstance(data, dict) and data and depth < 4 and rng.random() < 0.7:
        k = rng.choice(list(data))
        data[k] = _mutate_value(data[k], rng, depth + 1)
        return data
    if isinstance(data, list) and data and depth < 4 and rng.random() < 0.7:
        i = rng.randrange(len(data))
        data[i] = _mutate_value(data[i], rng, depth + 1)
        return data
    return rng.choice(HOSTILE_VALUES)


def mutate_scenario(text: str, rng: random.Random) -> str:
    """A mutation of scenario ``text``: its values replaced by hostile ones, keys added,
    deep nesting, or a mutation of the text itself."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return mutate_text(text, rng)
    op = rng.random()
    if op < 0.25:
        return mutate_text(text, rng)
    if op < 0.3:
        depth = rng.choice([50, 500, 5000])
        return text + f"\nnested = {'[' * depth}{']' * depth}\n"
    for _ in range(rng.randint(1, 3)):
        if data and rng.random() < 0.8:
            _mutate_value(data, rng)
        else:
            data[rng.choice(KEYS)] = rng.choice(HOSTILE_VALUES)
    return toml_dumps(data)


# -- recordings ---------------------------------------------------------------------------

def damage_recording(data: bytes, rng: random.Random, other: bytes | None = None) -> bytes:
    """``data`` (an MCAP file) damaged: bits flipped, bytes overwritten or zeroed, cut,
    junk appended, doubled, or spliced with ``other``."""
    blob = bytearray(data)
    op = rng.choice(["flip", "flip", "overwrite", "zero", "cut", "append", "double",
                     "splice", "tail_flip", "header_flip"])
    n = len(blob)
    if op == "flip":
        for _ in range(rng.randint(1, 8)):
            blob[rng.randrange(n)] ^= 1 << rng.randrange(8)
    elif op == "overwrite":
        for _ in range(rng.randint(1, 16)):
            blob[rng.randrange(n)] = rng.randrange(256)
    elif op == "zero":
        a = rng.randrange(n)
        blob[a:a + rng.randint(1, 4096)] = bytes(min(n - a, rng.randint(1, 4096)))
    elif op == "cut":
        del blob[rng.randrange(n):]
    elif op == "append":
        blob += bytes(rng.randrange(256) for _ in range(rng.randint(1, 512)))
    elif op == "double":
        blob += data
    elif op == "splice" and other:
        a = rng.randrange(n)
        b = rng.randrange(len(other))
        blob[a:] = other[b:]
    elif op == "tail_flip":  # the summary, index and footer
        for _ in range(rng.randint(1, 4)):
            blob[n - 1 - rng.randrange(min(n, 30_000))] ^= 1 << rng.randrange(8)
    else:  # header and session record
        for _ in range(rng.randint(1, 4)):
            blob[rng.randrange(min(n, 4096))] ^= 1 << rng.randrange(8)
    return bytes(blob)
