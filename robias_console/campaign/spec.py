"""Campaign specs (TOML): which runs a campaign makes and what each family randomizes.

Millimetres, degrees, seconds and m/s in the file; metres, radians and seconds in the model.
Every key is checked: an unknown key, a wrong type or a value out of range raises
:class:`SpecError` naming the file, the key and what was expected. A value written as a
range ``[lo, hi]`` is drawn uniformly from the run's seed; a plain number is fixed.

Format (see ``docs/campaigns.md``)::

    name = "nightly"
    seeds = "1..50"                  # inclusive range, or a list [1, 5, 9]
    tour = [2, 3, 4]                 # or: goto = 9
    on_error = "skip"                # tour only: stop | resume | skip (as `robias tour`)
    resume_after = 30.0              # s, with on_error = "resume"
    max_resumes = 3
    max_time = 900.0                 # s of simulated time per leg
    expect = "ok"                    # or {outcome = "ERROR", reason = "door closed"}, or a list

    [[family]]
    name = "chairs"                  # letters, digits, - and _
    scenario = "nominal"             # a scenario of the map, or a path (relative to this file)
    # seeds, goto, tour, on_error, resume_after, max_resumes, max_time, expect: overrides
    [family.chairs]
    count = [1, 2]
    near = "targets"                 # or a list of point numbers
    distance = [650, 1500]           # mm from the point
    radius = [200, 280]              # mm

Examples
--------
>>> from robias_console.mapfiles import load_map
>>> from robias_console.paths import default_map_dir
>>> files = load_map(default_map_dir())
>>> text = 'name = "x"\\nseeds = "1..3"\\ngoto = 2\\n[[family]]\\nname = "n"\\nscenario = "nominal"'
>>> c = parse_spec(text, files, default_map_dir(), source="x.toml")
>>> c.families[0].seeds, c.families[0].stations
((1, 2, 3), (2,))
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from core.events import Reason, Result
from robias_console.mapfiles import MapFiles
from sim.scenario import DOOR_MATCH, ScenarioError, parse_scenario

MM = 0.001
ON_ERROR = ("stop", "resume", "skip")
PATH_KINDS = ("across", "along")
MAX_SEEDS = 100_000
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")

Range = tuple[float, float]
"""A closed interval ``(lo, hi)``; ``lo == hi`` is a fixed value."""


class SpecError(ValueError):
    """A campaign spec is not valid; the message names file, key and what was expected."""


@dataclass(frozen=True)
class Expect:
    """An accepted end of a leg: ``outcome`` ("OK" / "ERROR") and, if given, its ``reason``."""

    outcome: str
    reason: str | None = None

    def accepts(self, outcome: str, reason: str) -> bool:
        return outcome == self.outcome and (self.reason is None or reason == self.reason)

    def __str__(self) -> str:
        return self.outcome if self.reason is None else f"{self.outcome} ({self.reason})"


@dataclass(frozen=True)
class StartOffsetSpec:
    """Start offset ranges: ``x``, ``y`` (m) and ``theta`` (rad), added to the base offset."""

    x: Range = (0.0, 0.0)
    y: Range = (0.0, 0.0)
    theta: Range = (0.0, 0.0)


@dataclass(frozen=True)
class OdometrySpec:
    """Odometry ranges in the scenario's units: ``scale_error`` (fraction),
    ``heading_drift_deg_per_m``, ``noise`` (fraction); keys left out keep the base's."""

    values: tuple[tuple[str, Range], ...] = ()


@dataclass(frozen=True)
class DoorsSpec:
    """``count`` doors (of ``at``, DOOR centres in m; all doors when empty) close at a time
    in ``close_at`` (s) and, with ``reopen_after`` (s), open again that much later."""

    count: tuple[int, int] = (1, 1)
    at: tuple[tuple[float, float], ...] = ()
    close_at: Range = (0.0, 300.0)
    reopen_after: Range | None = None


@dataclass(frozen=True)
class BoxesSpec:
    """``count`` boxes with sides in ``size`` (m) beside the edges of the route ``where``
    (two point numbers; every edge when ``None``), each leaving at least ``free`` (m) free."""

    count: tuple[int, int] = (1, 3)
    size: Range = (0.3, 0.8)
    free: float = 1.1
    where: tuple[int, int] | None = None


@dataclass(frozen=True)
class ChairsSpec:
    """``count`` chairs (circles of ``radius``, m) at ``distance`` (m) from one of the points
    ``near`` (the run's stations when ``None``), in sight of it."""

    count: tuple[int, int] = (1, 1)
    radius: Range = (0.2, 0.28)
    distance: Range = (0.65, 1.5)
    near: tuple[int, ...] | None = None


@dataclass(frozen=True)
class PeopleSpec:
    """``count`` people walking laps ``across`` or ``along`` edges of the route ``where``
    at ``speed`` (m/s) from ``start_time`` (s); ``radius`` in m. ``yields`` is the fraction of
    them that give way to the robot (1: all, the default; 0: none; between: each person's
    draw)."""

    count: tuple[int, int] = (1, 3)
    speed: Range = (0.4, 1.0)
    paths: tuple[str, ...] = PATH_KINDS
    start_time: Range = (0.0, 60.0)
    radius: Range = (0.25, 0.25)
    where: tuple[int, int] | None = None
    yields: float = 1.0


@dataclass(frozen=True)
class Family:
    """One family of runs: a base scenario, what is randomized, the seeds and what each run
    does (GoTo of one station, or a tour)."""

    name: str
    scenario: Path
    seeds: tuple[int, ...]
    stations: tuple[int, ...]
    tour: bool
    on_error: str = "stop"
    resume_after: float = 30.0
    max_resumes: int = 3
    max_time: float = 900.0
    expect: tuple[Expect, ...] = (Expect(Result.OK.value),)
    start_offset: StartOffsetSpec | None = None
    odometry: OdometrySpec | None = None
    doors: DoorsSpec | None = None
    boxes: BoxesSpec | None = None
    chairs: ChairsSpec | None = None
    people: PeopleSpec | None = None

    def accepts(self, outcome: str, reason: str) -> bool:
        """Whether a leg that ended ``outcome`` (``reason``) met this family's expectation."""
        return any(e.accepts(outcome, reason) for e in self.expect)


@dataclass(frozen=True)
class Campaign:
    """A parsed campaign spec."""

    name: str
    source: str
    map_dir: Path
    families: tuple[Family, ...] = field(default_factory=tuple)

    @property
    def runs(self) -> int:
        return sum(len(f.seeds) for f in self.families)

    def with_seeds(self, seeds: tuple[int, ...]) -> Campaign:
        """The same campaign with every family's seeds replaced (``--seeds``)."""
        return replace(self, families=tuple(replace(f, seeds=seeds) for f in self.families))

    def with_families(self, names: list[str] | tuple[str, ...], key: str = "--family"
                      ) -> Campaign:
        """The same campaign with only the families ``names`` (in the spec's order).

        Raises
        ------
        SpecError
            When a name is not a family of the spec; the message lists the spec's families.

        Examples
        --------
        >>> c = Campaign("c", "c.toml", Path("."), (Family("a", Path("a"), (1,), (2,), False),
        ...     Family("b", Path("b"), (1,), (2,), False)))
        >>> [f.name for f in c.with_families(["b"]).families]
        ['b']
        """
        known = [f.name for f in self.families]
        unknown = [n for n in dict.fromkeys(names) if n not in known]
        if unknown:
            listed = ", ".join(known)
            what = ", ".join(repr(n) for n in unknown)
            noun = "is not a family" if len(unknown) == 1 else "are not families"
            raise SpecError(f"{self.source}: {key} {what} {noun} of the campaign "
                            f"(its families: {listed})")
        chosen = set(names)
        return replace(self, families=tuple(f for f in self.families if f.name in chosen))


# ------------------------------------------------------------------------------ checking

def _show(v: Any) -> str:
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v)


class _Ctx:
    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, expected: str, got: Any = None) -> SpecError:
        tail = "" if got is None else f", got {_show(got)}"
        where = f"`{key}`: " if key else ""
        return SpecError(f"{self.source}: {where}expected {expected}{tail}")

    def table(self, value: Any, key: str, allowed: tuple[str, ...]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(key, "a table", value)
        for k in value:
            if k not in allowed:
                full = f"{key}.{k}" if key else k
                raise SpecError(f"{self.source}: unknown key `{full}`; expected one of "
                                + ", ".join(f"`{a}`" for a in allowed))
        return value

    def number(self, value: Any, key: str, what: str, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise self.fail(key, what, value)
        v = float(value)
        if (lo is not None and (v < lo or (lo_open and v == lo))) or (hi is not None and v > hi):
            raise self.fail(key, what, value)
        return v

    def integer(self, value: Any, key: str, what: str, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise self.fail(key, what, value)
        return value

    def range(self, value: Any, key: str, what: str, lo: float | None = None,
              hi: float | None = None, lo_open: bool = False) -> Range:
        """A number or ``[lo, hi]`` with lo <= hi, each within the bounds."""
        full = f"{what}, or a range [lo, hi] of them"
        if isinstance(value, list):
            if len(value) != 2:
                raise self.fail(key, full, value)
            a = self.number(value[0], f"{key}[0]", what, lo, hi, lo_open)
            b = self.number(value[1], f"{key}[1]", what, lo, hi, lo_open)
            if a > b:
                raise self.fail(key, "a range [lo, hi] with lo <= hi", value)
            return (a, b)
        v = self.number(value, key, full if not isinstance(value, (int, float)) else what,
                        lo, hi, lo_open)
        return (v, v)

    def count(self, value: Any, key: str) -> tuple[int, int]:
        what = "a count 0..20, or a range [lo, hi] of counts"
        if isinstance(value, list):
            if len(value) != 2:
                raise self.fail(key, what, value)
            a = self.integer(value[0], f"{key}[0]", "a count 0..20", 0, 20)
            b = self.integer(value[1], f"{key}[1]", "a count 0..20", 0, 20)
            if a > b:
                raise self.fail(key, "a range [lo, hi] with lo <= hi", value)
            return (a, b)
        v = self.integer(value, key, what, 0, 20)
        return (v, v)

    def string(self, value: Any, key: str, what: str = "a string") -> str:
        if not isinstance(value, str):
            raise self.fail(key, what, value)
        return value


def parse_seeds(value: Any, key: str = "seeds", source: str = "<spec>") -> tuple[int, ...]:
    """``"A..B"`` (inclusive) or a list of distinct non-negative integers.

    >>> parse_seeds("3..5")
    (3, 4, 5)
    """
    ctx = _Ctx(source)
    what = 'seeds as "A..B" (0 <= A <= B) or a list of distinct integers >= 0'
    if isinstance(value, str):
        m = re.fullmatch(r"\s*(\d+)\s*\.\.\s*(\d+)\s*", value)
        if not m or int(m.group(1)) > int(m.group(2)):
            raise ctx.fail(key, what, value)
        a, b = int(m.group(1)), int(m.group(2))
        if b - a + 1 > MAX_SEEDS:
            raise ctx.fail(key, f"at most {MAX_SEEDS} seeds", value)
        return tuple(range(a, b + 1))
    if isinstance(value, list) and value:
        seeds = [ctx.integer(s, f"{key}[{i}]", "an integer >= 0", 0, 2**63 - 1)
                 for i, s in enumerate(value)]
        if len(set(seeds)) != len(seeds):
            raise ctx.fail(key, "distinct seeds", value)
        if len(seeds) > MAX_SEEDS:
            raise ctx.fail(key, f"at most {MAX_SEEDS} seeds", f"{len(seeds)} seeds")
        return tuple(seeds)
    raise ctx.fail(key, what, value)


_RUN_KEYS = ("seeds", "goto", "tour", "on_error", "resume_after", "max_resumes", "max_time",
             "expect")
_TOP = ("name", "family", *_RUN_KEYS)
_CONTENT = ("start_offset", "odometry", "doors", "boxes", "chairs", "people")
_FAMILY = ("name", "scenario", *_RUN_KEYS, *_CONTENT)
_REASONS = tuple(r.value for r in Reason)
_RESULTS = tuple(r.value for r in Result)


def _expect(ctx: _Ctx, value: Any, key: str) -> tuple[Expect, ...]:
    what = ('"ok", a table {outcome = "OK" | "ERROR", reason = "..."}, or a list of them')
    items = value if isinstance(value, list) else [value]
    if not items:
        raise ctx.fail(key, what, value)
    out: list[Expect] = []
    for i, item in enumerate(items):
        k = f"{key}[{i}]" if isinstance(value, list) else key
        if isinstance(item, str):
            if item.lower() != "ok":
                raise ctx.fail(k, what, item)
            out.append(Expect(Result.OK.value))
            continue
        t = ctx.table(item, k, ("outcome", "reason"))
        if "outcome" not in t:
            raise ctx.fail(f"{k}.outcome", '"OK" or "ERROR"')
        outcome = ctx.string(t["outcome"], f"{k}.outcome", '"OK" or "ERROR"')
        if outcome not in _RESULTS:
            raise ctx.fail(f"{k}.outcome", '"OK" or "ERROR"', outcome)
        reason = None
        if "reason" in t:
            reason = ctx.string(t["reason"], f"{k}.reason", "a reason")
            if reason not in _REASONS:
                raise ctx.fail(f"{k}.reason", "one of " + ", ".join(f'"{r}"' for r in _REASONS),
                               reason)
        out.append(Expect(outcome, reason))
    return tuple(out)


def _point(ctx: _Ctx, value: Any, key: str, files: MapFiles, what: str = "a point number"
           ) -> int:
    pts = files.waypoints.points
    if isinstance(value, bool) or not isinstance(value, int) or value not in pts:
        known = ", ".join(str(n) for n in sorted(pts))
        raise ctx.fail(key, f"{what} of the waypoints ({known})", value)
    return value


def _where(ctx: _Ctx, value: Any, key: str, files: MapFiles) -> tuple[int, int]:
    if not isinstance(value, list) or len(value) != 2:
        raise ctx.fail(key, "a route [from, to] of two point numbers", value)
    return (_point(ctx, value[0], f"{key}[0]", files), _point(ctx, value[1], f"{key}[1]", files))


def _door_centres(files: MapFiles) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for e in files.waypoints.edges:
        if e.door is not None and (e.door.x, e.door.y) not in out:
            out.append((e.door.x, e.door.y))
    return out


def _content(ctx: _Ctx, fam: dict, key: str, files: MapFiles) -> dict:
    out: dict[str, Any] = {}
    if "start_offset" in fam:
        k = f"{key}.start_offset"
        t = ctx.table(fam["start_offset"], k, ("x", "y", "theta"))
        th = ctx.range(t.get("theta", 0.0), f"{k}.theta", "degrees in -180..180", -180, 180)
        out["start_offset"] = StartOffsetSpec(
            x=_mm(ctx.range(t.get("x", 0.0), f"{k}.x", "mm in -2000..2000", -2000, 2000)),
            y=_mm(ctx.range(t.get("y", 0.0), f"{k}.y", "mm in -2000..2000", -2000, 2000)),
            theta=(math.radians(th[0]), math.radians(th[1])))
    if "odometry" in fam:
        k = f"{key}.odometry"
        t = ctx.table(fam["odometry"], k, ("scale_error", "heading_drift_deg_per_m", "noise"))
        bounds = {"scale_error": ("a fraction in -0.5..0.5", -0.5, 0.5),
                  "heading_drift_deg_per_m": ("degrees per metre in -45..45", -45.0, 45.0),
                  "noise": ("a fraction in 0..0.5", 0.0, 0.5)}
        out["odometry"] = OdometrySpec(tuple(
            (name, ctx.range(t[name], f"{k}.{name}", *bounds[name])) for name in bounds
            if name in t))
    if "doors" in fam:
        k = f"{key}.doors"
        t = ctx.table(fam["doors"], k, ("count", "at", "close_at", "reopen_after"))
        centres = _door_centres(files)
        known = ", ".join(f"[{c[0] / MM:.0f}, {c[1] / MM:.0f}]" for c in centres) or "none"
        at: list[tuple[float, float]] = []
        if "at" in t:
            if not isinstance(t["at"], list) or not t["at"]:
                raise ctx.fail(f"{k}.at", f"a list of door centres ({known})", t["at"])
            for i, d in enumerate(t["at"]):
                kk = f"{k}.at[{i}]"
                if not isinstance(d, list) or len(d) != 2:
                    raise ctx.fail(kk, f"a door centre [x_mm, y_mm] ({known})", d)
                x = ctx.number(d[0], f"{kk}[0]", "mm") * MM
                y = ctx.number(d[1], f"{kk}[1]", "mm") * MM
                match = [c for c in centres
                         if abs(c[0] - x) < DOOR_MATCH and abs(c[1] - y) < DOOR_MATCH]
                if not match:
                    raise ctx.fail(kk, f"the centre of a DOOR edge in interpoints.txt ({known})",
                                   d)
                at.append(match[0])
        elif not centres:
            raise ctx.fail(k, "a map with DOOR edges")
        count = ctx.count(t.get("count", 1), f"{k}.count")
        if count[1] > len(at or centres):
            raise ctx.fail(f"{k}.count", f"at most {len(at or centres)} (the doors to choose "
                           "from)", t.get("count", 1))
        out["doors"] = DoorsSpec(
            count=count, at=tuple(at),
            close_at=ctx.range(t.get("close_at", [0.0, 300.0]), f"{k}.close_at",
                               "a time >= 0 s", 0.0),
            reopen_after=None if "reopen_after" not in t else ctx.range(
                t["reopen_after"], f"{k}.reopen_after", "a time > 0 s", 0.0, lo_open=True))
    if "boxes" in fam:
        k = f"{key}.boxes"
        t = ctx.table(fam["boxes"], k, ("count", "size", "free", "where"))
        out["boxes"] = BoxesSpec(
            count=ctx.count(t.get("count", [1, 3]), f"{k}.count"),
            size=_mm(ctx.range(t.get("size", [300, 800]), f"{k}.size", "a side in mm, 50..3000",
                               50, 3000)),
            free=ctx.number(t.get("free", 1100), f"{k}.free", "mm in 0..5000", 0, 5000) * MM,
            where=_where(ctx, t["where"], f"{k}.where", files) if "where" in t else None)
    if "chairs" in fam:
        k = f"{key}.chairs"
        t = ctx.table(fam["chairs"], k, ("count", "radius", "distance", "near"))
        near: tuple[int, ...] | None = None
        if "near" in t and t["near"] != "targets":
            if not isinstance(t["near"], list) or not t["near"]:
                raise ctx.fail(f"{k}.near", '"targets" or a list of point numbers', t["near"])
            near = tuple(_point(ctx, p, f"{k}.near[{i}]", files) for i, p in enumerate(t["near"]))
        out["chairs"] = ChairsSpec(
            count=ctx.count(t.get("count", 1), f"{k}.count"),
            radius=_mm(ctx.range(t.get("radius", [200, 280]), f"{k}.radius",
                                 "a radius in mm, 50..1000", 50, 1000)),
            distance=_mm(ctx.range(t.get("distance", [650, 1500]), f"{k}.distance",
                                   "a distance in mm, 0..10000", 0, 10000)),
            near=near)
    if "people" in fam:
        k = f"{key}.people"
        t = ctx.table(fam["people"], k, ("count", "speed", "paths", "start_time", "radius",
                                         "where", "yields"))
        paths = t.get("paths", list(PATH_KINDS))
        if not isinstance(paths, list) or not paths or any(p not in PATH_KINDS for p in paths):
            raise ctx.fail(f"{k}.paths", 'a list of "across", "along"', paths)
        out["people"] = PeopleSpec(
            count=ctx.count(t.get("count", [1, 3]), f"{k}.count"),
            speed=ctx.range(t.get("speed", [0.4, 1.0]), f"{k}.speed",
                            "a speed in m/s, 0 < speed <= 3", 0.0, 3.0, lo_open=True),
            paths=tuple(dict.fromkeys(paths)),
            start_time=ctx.range(t.get("start_time", [0.0, 60.0]), f"{k}.start_time",
                                 "a time >= 0 s", 0.0),
            radius=_mm(ctx.range(t.get("radius", 250), f"{k}.radius", "a radius in mm, 50..1000",
                                 50, 1000)),
            where=_where(ctx, t["where"], f"{k}.where", files) if "where" in t else None,
            yields=_yields(ctx, t.get("yields", True), f"{k}.yields"))
    return out


def _yields(ctx: _Ctx, value: Any, key: str) -> float:
    """``yields``: true (1.0), false (0.0) or the fraction 0..1 of people who give way."""
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    return ctx.number(value, key, "true, false or a fraction 0..1 of people who give way",
                      0.0, 1.0)


def _mm(r: Range) -> Range:
    return (r[0] * MM, r[1] * MM)


def _run_settings(ctx: _Ctx, t: dict, key: str, files: MapFiles, base: dict) -> dict:
    """The run keys of ``t`` (top level or a family) over ``base``."""
    out = dict(base)
    pre = f"{key}." if key else ""
    if "seeds" in t:
        out["seeds"] = parse_seeds(t["seeds"], f"{pre}seeds", ctx.source)
    if "goto" in t and "tour" in t:
        raise ctx.fail(f"{pre}goto", "either `goto` or `tour`, not both")
    stations = files.waypoints.stations
    if "goto" in t:
        out["stations"] = (_station(ctx, t["goto"], f"{pre}goto", stations),)
        out["tour"] = False
    if "tour" in t:
        if not isinstance(t["tour"], list) or not t["tour"]:
            raise ctx.fail(f"{pre}tour", "a non-empty list of station numbers", t["tour"])
        out["stations"] = tuple(_station(ctx, s, f"{pre}tour[{i}]", stations)
                                for i, s in enumerate(t["tour"]))
        out["tour"] = True
    if "on_error" in t:
        v = ctx.string(t["on_error"], f"{pre}on_error", "stop, resume or skip")
        if v not in ON_ERROR:
            raise ctx.fail(f"{pre}on_error", '"stop", "resume" or "skip"', v)
        out["on_error"] = v
    if "resume_after" in t:
        out["resume_after"] = ctx.number(t["resume_after"], f"{pre}resume_after",
                                         "a time >= 0 s", 0.0)
    if "max_resumes" in t:
        out["max_resumes"] = ctx.integer(t["max_resumes"], f"{pre}max_resumes",
                                         "an integer 0..100", 0, 100)
    if "max_time" in t:
        out["max_time"] = ctx.number(t["max_time"], f"{pre}max_time",
                                     "a time in s, 1..86400", 1.0, 86400.0)
    if "expect" in t:
        out["expect"] = _expect(ctx, t["expect"], f"{pre}expect")
    return out


def _station(ctx: _Ctx, value: Any, key: str, stations: list[int]) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value not in stations:
        raise ctx.fail(key, "a station of the waypoints (" + ", ".join(map(str, stations))
                       + ")", value)
    return value


def resolve_base(name: str, map_dir: Path, spec_dir: Path) -> Path | None:
    """The scenario file ``name`` names: a path (relative to the spec's folder) or the name
    of one in ``map_dir/scenarios``."""
    if name.endswith(".toml") or "/" in name:
        p = Path(name)
        return p if p.is_absolute() else spec_dir / p
    candidate = map_dir / "scenarios" / f"{name}.toml"
    return candidate if candidate.exists() else None


def parse_spec(text: str, files: MapFiles, map_dir: Path, source: str = "<spec>") -> Campaign:
    """Parse campaign TOML ``text`` against the map ``files`` (in ``map_dir``).

    Raises
    ------
    SpecError
        With ``source``, the offending key and what was expected.
    """
    ctx = _Ctx(source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{source}: not valid TOML: {e}") from None
    ctx.table(data, "", _TOP)
    if "name" not in data:
        raise ctx.fail("name", "the campaign's name (a string)")
    name = ctx.string(data["name"], "name")
    top = _run_settings(ctx, data, "", files, {})
    fams = data.get("family")
    if not isinstance(fams, list) or not fams:
        raise ctx.fail("family", "one or more [[family]] tables", fams)
    spec_dir = Path(source).parent
    families: list[Family] = []
    for i, fam in enumerate(fams):
        key = f"family[{i}]"
        ctx.table(fam, key, _FAMILY)
        if "name" not in fam:
            raise ctx.fail(f"{key}.name", "the family's name")
        fname = ctx.string(fam["name"], f"{key}.name")
        if not _NAME.match(fname):
            raise ctx.fail(f"{key}.name", "letters, digits, - and _ (it names a folder)", fname)
        if any(f.name == fname for f in families):
            raise ctx.fail(f"{key}.name", "a name no other family has", fname)
        if "scenario" not in fam:
            raise ctx.fail(f"{key}.scenario", "a scenario name or a path to a scenario file")
        sname = ctx.string(fam["scenario"], f"{key}.scenario", "a scenario name or path")
        path = resolve_base(sname, map_dir, spec_dir)
        if path is None:
            names = sorted(p.stem for p in (map_dir / "scenarios").glob("*.toml"))
            raise ctx.fail(f"{key}.scenario", "a scenario of the map (" + ", ".join(names) +
                           ") or a path to a .toml file", sname)
        try:
            parse_scenario(path.read_text(encoding="utf-8"), files.waypoints, str(path))
        except OSError as e:
            raise ctx.fail(f"{key}.scenario", "a readable scenario file",
                           f"{path}: {e.strerror or e}") from None
        except ScenarioError as e:
            raise SpecError(f"{source}: `{key}.scenario`: {e}") from None
        settings = _run_settings(ctx, fam, key, files, top)
        for req, what in (("seeds", "`seeds` (here or at the top)"),
                          ("stations", "`goto = N` or `tour = [...]` (here or at the top)")):
            if req not in settings:
                raise ctx.fail(f"{key}.{req if req == 'seeds' else 'goto'}", what)
        content = _content(ctx, fam, key, files)
        families.append(Family(name=fname, scenario=path, **settings, **content))
    return Campaign(name=name, source=source, map_dir=map_dir, families=tuple(families))


def load_spec(path: Path, files: MapFiles, map_dir: Path) -> Campaign:
    """Read and parse a campaign spec file; errors name the file.

    Raises
    ------
    SpecError
        When the file cannot be read or is not a valid spec.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise SpecError(f"{path}: cannot read the campaign spec: "
                        f"{getattr(e, 'strerror', None) or e}") from None
    return parse_spec(text, files, map_dir, source=str(path))
