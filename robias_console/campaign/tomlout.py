"""Write scenario dictionaries as TOML text (the subset scenario files use).

Top-level scalars and inline arrays first, then tables, then arrays of tables, in the order
of the dictionary. Strings are basic strings, floats are written so that ``tomllib`` reads
back the same value.

Examples
--------
>>> print(to_toml({"name": "x", "seed": 3, "odometry": {"noise": 0.01},
...                "obstacles": [{"circle": [1000, 2000, 300]}]}), end="")
name = "x"
seed = 3
<BLANKLINE>
[odometry]
noise = 0.01
<BLANKLINE>
[[obstacles]]
circle = [1000, 2000, 300]
"""

from __future__ import annotations

import json
import math
from typing import Any


def value(v: Any) -> str:
    """One TOML value: a string, boolean, integer, float or (nested) array of them."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"TOML scenario values must be finite, got {v!r}")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} as a TOML value")


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def to_toml(data: dict, header: str = "") -> str:
    """``data`` as TOML text, after ``header`` (comment lines, each starting with ``#``)."""
    lines = [header.rstrip("\n")] if header else []
    scalars = [(k, v) for k, v in data.items() if not isinstance(v, dict)
               and not _is_table_array(v)]
    tables = [(k, v) for k, v in data.items() if isinstance(v, dict)]
    arrays = [(k, v) for k, v in data.items() if _is_table_array(v)]
    lines += [f"{_key(k)} = {value(v)}" for k, v in scalars]
    for k, t in tables:
        lines += ["", f"[{_key(k)}]"] + [f"{_key(a)} = {value(b)}" for a, b in t.items()]
    for k, items in arrays:
        for item in items:
            lines += ["", f"[[{_key(k)}]]"] + [f"{_key(a)} = {value(b)}" for a, b in item.items()]
    return "\n".join(lines).lstrip("\n") + "\n"
