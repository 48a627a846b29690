"""The Saphira world language (``.wld``): walls as line segments.

Syntax (thesis 4.1.5.2, DESIGN 4.1)::

    ; comment, anywhere on a line
    width 37200                 ; world size in mm
    height 30000
    0 8400 1300 8400            ; a segment x1 y1 x2 y2 (mm)
    push 14400 0 90             ; following segments relative to this frame (mm, degrees)
    pop                         ; back to the previous frame; pushes nest
    position 21600 9600 180     ; robot start pose (mm, degrees)

One extension, invisible to Saphira because it lives in a comment: ``;@visible WHO`` marks
the segments that follow as seen by ``all`` sensors (the default), ``laser``, ``sonar`` or
``none`` -- a table top is in the map and solid, but the laser passes under it.

Diagnostic codes:

====  ===========================================================================
E101  unknown directive
E102  wrong number of parameters
E103  a parameter is not a (finite) number
E104  ``width`` or ``height`` is not positive
E105  ``pop`` without a matching ``push``
E106  ``push`` never closed by a ``pop``
E107  no ``width`` or no ``height``
W108  a segment of zero length
W109  a segment lies partly outside the world rectangle
W110  ``;@visible`` with something else than all, none, laser or sonar
W111  ``width``, ``height`` or ``position`` written twice (the last one counts)
W112  the start ``position`` lies outside the world
W113  the world's border rectangle is not (wholly) drawn
E116  ``width``/``height`` beyond 200 m, or a point more than 400 m from the origin
E117  a ``push`` or ``position`` angle beyond +-3600 degrees
E118  the walls are more than 100 km long in all
====  ===========================================================================
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from core.diagnostics import Diagnostic, Severity, sort_key
from core.geometry import Pose

MM = 0.001
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
MAX_WORLD_MM = 200_000.0
"""The largest ``width`` and ``height`` (mm; 200 m): a floor, not a city (E116)."""
MAX_REACH_MM = 2 * MAX_WORLD_MM
"""How far from the origin a segment end or pose may lie (mm, after push frames; E116)."""
MAX_ANGLE_DEG = 3600.0
"""The largest ``push``/``position`` angle magnitude (degrees; E117)."""
MAX_WALLS_MM = 1e8
"""The largest total length of the walls (mm; 100 km; E118): tools sample every wall."""
_TOKEN = re.compile(r"\S+")
_NUM = r"([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)"
_SEGMENT = re.compile(rf"\s*{_NUM}\s+{_NUM}\s+{_NUM}\s+{_NUM}\s*")
"""A line (without its comment) of exactly four numbers: the common case, a segment, read
with one match (the tokens of :data:`_TOKEN` that :data:`_NUMBER` each accepts)."""
_VISIBLE = re.compile(r"^;@visible\b(.*)$", re.IGNORECASE)


@dataclass(frozen=True, eq=False)
class World:
    """An immutable world model, in metres.

    Attributes
    ----------
    width, height : float
        World size (m); the origin is the lower left corner.
    segments : np.ndarray
        ``(N, 4)`` read-only array of ``x1 y1 x2 y2`` in metres, absolute coordinates.
    laser_visible, sonar_visible : np.ndarray
        ``(N,)`` read-only booleans: which segments each sensor sees.
    lines : np.ndarray
        ``(N,)`` source line of each segment (1-based), for diagnostics.
    start : Pose | None
        The ``position`` directive, if any.
    """

    width: float
    height: float
    segments: np.ndarray
    laser_visible: np.ndarray
    sonar_visible: np.ndarray
    lines: np.ndarray
    start: Pose | None = None
    diagnostics: tuple[Diagnostic, ...] = field(default=())

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the world rectangle in metres."""
        return (0.0, 0.0, self.width, self.height)

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)

    def contains(self, x: float, y: float) -> bool:
        return 0.0 <= x <= self.width and 0.0 <= y <= self.height


def _cos_sin(theta: float) -> tuple[float, float]:
    """cos and sin, exact at multiples of 90 degrees so that rotated frames stay on the grid."""
    q = theta / (math.pi / 2)
    if abs(q - round(q)) < 1e-12:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[int(round(q)) % 4]
    return math.cos(theta), math.sin(theta)


def _covered(lo: np.ndarray, hi: np.ndarray, length: float, tol: float = 1e-4) -> bool:
    """Whether the intervals ``[lo, hi]`` cover ``[0, length]``."""
    reach = 0.0
    for a, b in sorted(zip(lo.tolist(), hi.tolist(), strict=True)):
        if a > reach + tol:
            return False
        reach = max(reach, b)
    return reach >= length - tol


def _border_closed(segs: np.ndarray, W: float, H: float, tol: float = 1e-4) -> bool:
    """Whether the segments draw the whole rectangle 0..W x 0..H."""
    for fixed, along, value, length in ((1, 0, 0.0, W), (1, 0, H, W), (0, 1, 0.0, H),
                                        (0, 1, W, H)):
        on = (np.abs(segs[:, fixed] - value) < tol) & (np.abs(segs[:, fixed + 2] - value) < tol)
        a, b = segs[on, along], segs[on, along + 2]
        if not _covered(np.minimum(a, b), np.maximum(a, b), length, tol):
            return False
    return True


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _numbers(line: int, toks: list[tuple[str, int, int]], n: int, usage: str,
             out: list[Diagnostic], where: tuple[int, int]) -> list[float] | None:
    """The ``n`` numbers of a directive (``toks`` are its parameters, ``where`` the
    directive's columns), or None after reporting what is wrong with them."""
    if len(toks) != n:
        col, end = (toks[0][1], toks[-1][2]) if toks else where
        out.append(Diagnostic(Severity.ERROR, line, col, end, "E102",
                              f"expected {n} number{'s' if n > 1 else ''}, got {len(toks)}",
                              f"write `{usage}`"))
        return None
    vals = []
    for tok, a, b in toks:
        if not _NUMBER.match(tok) or not math.isfinite(float(tok)):
            out.append(Diagnostic(Severity.ERROR, line, a, b, "E103",
                                  f"expected a finite number, got `{tok}`",
                                  f"write `{usage}` with numbers in mm (degrees for angles)"))
            return None
        vals.append(float(tok))
    return vals


def _reasonable(line: int, toks: list[tuple[str, int, int]], vals: list[float],
                out: list[Diagnostic], *points: tuple[float, float]) -> bool:
    """Whether a directive's points (mm, in world coordinates) lie within
    :data:`MAX_REACH_MM` of the origin and its angle (the third value of push/position)
    within :data:`MAX_ANGLE_DEG`; reports E116/E117 when not."""
    if len(vals) == 3 and abs(vals[2]) > MAX_ANGLE_DEG:
        tok = toks[2] if len(toks) > 2 else toks[-1]
        out.append(Diagnostic(Severity.ERROR, line, tok[1], tok[2], "E117",
                              f"angle {vals[2]:g} degrees is beyond +-{MAX_ANGLE_DEG:g}",
                              "write the angle in degrees, e.g. 90"))
        return False
    for x, y in points:
        if not (abs(x) <= MAX_REACH_MM and abs(y) <= MAX_REACH_MM):
            out.append(Diagnostic(Severity.ERROR, line, toks[0][1], toks[-1][2], "E116",
                                  f"point ({x:.6g}, {y:.6g}) mm lies more than "
                                  f"{MAX_REACH_MM / 1000:g} m from the origin",
                                  "a world is a floor of at most "
                                  f"{MAX_WORLD_MM / 1000:g} m: check the coordinates"))
            return False
    return True


def parse_world(text: str) -> World:
    """Parse a world file.

    Never raises for bad input: problems are reported in ``World.diagnostics`` (sorted by
    line and column) and the offending line is skipped.

    Examples
    --------
    >>> w = parse_world("width 2000\\nheight 1000\\n0 0 2000 0\\npush 1000 0 90\\n0 0 500 0\\npop")
    >>> w.segments.round(3).tolist()
    [[0.0, 0.0, 2.0, 0.0], [1.0, 0.0, 1.0, 0.5]]
    >>> [d.code for d in parse_world("width 2000\\nheight 1000\\npop").diagnostics]
    ['W113', 'E105']
    """
    diags: list[Diagnostic] = []
    segs: list[tuple[float, float, float, float]] = []
    vis: list[tuple[bool, bool]] = []
    seg_at: list[tuple[int, int, int]] = []  # line, col, end_col of each segment
    size: dict[str, float] = {}
    start: Pose | None = None
    start_at = (0, 0, 0)
    stack: list[tuple[float, float, float, int, int, int]] = []  # frame x y theta, where
    seen_once: dict[str, int] = {}
    fx = fy = fth = 0.0
    visible = (True, True)

    def err(line, col, end, code, msg, hint, sev=Severity.ERROR):
        diags.append(Diagnostic(sev, line, col, end, code, msg, hint))

    cs = _cos_sin(fth)  # of the current frame, recomputed when fth changes

    def to_world(x: float, y: float) -> tuple[float, float]:
        c, s = cs
        return fx + c * x - s * y, fy + s * x + c * y

    def _add_segment(lineno: int, toks: list[tuple[str, int, int]], vals: list[float]) -> None:
        a = to_world(vals[0], vals[1])
        b = to_world(vals[2], vals[3])
        if not _reasonable(lineno, toks, vals, diags, a, b):
            return
        c0, line_end = toks[0][1], toks[-1][2]
        if a == b:
            err(lineno, c0, line_end, "W108", "segment of zero length",
                "remove it, or give two different end points", Severity.WARNING)
            return
        segs.append((a[0] * MM, a[1] * MM, b[0] * MM, b[1] * MM))
        vis.append(visible)
        seg_at.append((lineno, c0, line_end))

    for lineno, raw in enumerate(text.splitlines(), start=1):
        m = _VISIBLE.match(raw.strip()) if ";@" in raw else None
        if m:
            who = {w.lower() for w in m.group(1).split(";")[0].split()}
            if who and who <= {"all"}:
                visible = (True, True)
            elif who == {"none"}:
                visible = (False, False)
            elif who and who <= {"laser", "sonar"}:
                visible = ("laser" in who, "sonar" in who)
            else:
                err(lineno, 1, len(raw.rstrip()) + 1, "W110",
                    "`;@visible` expects all, none, laser or sonar",
                    "write for example `;@visible none` before a table top", Severity.WARNING)
            continue
        body = raw.split(";", 1)[0]
        seg = _SEGMENT.fullmatch(body)
        if seg is not None:
            x1, y1, x2, y2 = map(float, seg.groups())
            if math.isfinite(x1 + y1 + x2 + y2):  # all finite (else the general path says)
                c, s = cs  # to_world, inline
                ax, ay = fx + c * x1 - s * y1, fy + s * x1 + c * y1
                bx, by = fx + c * x2 - s * y2, fy + s * x2 + c * y2
                if (ax, ay) != (bx, by) and abs(ax) <= MAX_REACH_MM \
                        and abs(ay) <= MAX_REACH_MM and abs(bx) <= MAX_REACH_MM \
                        and abs(by) <= MAX_REACH_MM:
                    segs.append((ax * MM, ay * MM, bx * MM, by * MM))
                    vis.append(visible)
                    seg_at.append((lineno, seg.start(1) + 1, seg.end(4) + 1))
                    continue
            if all(map(math.isfinite, (x1, y1, x2, y2))):  # what is reported needs the tokens
                _add_segment(lineno, [(seg.group(i), seg.start(i) + 1, seg.end(i) + 1)
                                      for i in (1, 2, 3, 4)], [x1, y1, x2, y2])
                continue
        toks = [(t.group(), t.start() + 1, t.end() + 1) for t in _TOKEN.finditer(body)]
        if not toks:
            continue
        word, c0, c1 = toks[0]
        line_end = toks[-1][2]
        key = word.lower()
        params = toks[1:]
        if key in ("width", "height", "position"):
            if key in seen_once:
                err(lineno, c0, c1, "W111",
                    f"`{key}` is already written on line {seen_once[key]}",
                    f"write `{key}` once: the last valid one counts", Severity.WARNING)
            seen_once[key] = lineno
        if key in ("width", "height"):
            vals = _numbers(lineno, params, 1, f"{key} MM", diags, (c0, c1))
            if vals is None:
                continue
            if vals[0] <= 0:
                err(lineno, params[0][1], params[0][2], "E104", f"{key} must be positive",
                    f"write the world's {key} in mm")
                continue
            if vals[0] > MAX_WORLD_MM:
                err(lineno, params[0][1], params[0][2], "E116",
                    f"{key} {vals[0]:g} mm is larger than {MAX_WORLD_MM / 1000:g} m",
                    f"write the world's {key} in mm (a floor of at most "
                    f"{MAX_WORLD_MM:g} mm)")
                continue
            size[key] = vals[0]
        elif key == "push":
            vals = _numbers(lineno, params, 3, "push X Y THETA", diags, (c0, c1))
            if vals is None or not _reasonable(lineno, params, vals, diags,
                                               to_world(vals[0], vals[1])):
                continue
            stack.append((fx, fy, fth, lineno, c0, c1))
            fx, fy = to_world(vals[0], vals[1])
            fth = fth + math.radians(vals[2])
            cs = _cos_sin(fth)
        elif key == "pop":
            if params:
                err(lineno, params[0][1], line_end, "E102", "`pop` takes no parameters",
                    "write `pop` alone on its line")
            if not stack:
                err(lineno, c0, c1, "E105", "`pop` without a matching `push`",
                    "remove this `pop` or add a `push X Y THETA` before it")
                continue
            fx, fy, fth = stack.pop()[:3]
            cs = _cos_sin(fth)
        elif key == "position":
            vals = _numbers(lineno, params, 3, "position X Y THETA", diags, (c0, c1))
            if vals is None or not _reasonable(lineno, params, vals, diags,
                                               to_world(vals[0], vals[1])):
                continue
            px, py = to_world(vals[0], vals[1])
            th = fth + math.radians(vals[2])
            start = Pose(px * MM, py * MM, math.atan2(math.sin(th), math.cos(th)))
            start_at = (lineno, c0, line_end)
        elif _NUMBER.match(word):
            vals = _numbers(lineno, toks, 4, "X1 Y1 X2 Y2", diags, (c0, c1))
            if vals is None:
                continue
            _add_segment(lineno, toks, vals)
        else:
            err(lineno, c0, c1, "E101", f"unknown directive `{word}`",
                "a line is a segment `X1 Y1 X2 Y2`, or width, height, push, pop or position")

    for _, _, _, pl, pc0, pc1 in stack:
        err(pl, pc0, pc1, "E106", "`push` is never closed by a `pop`",
            "add a `pop` after its segments")
    arr = np.array(segs, dtype=float).reshape(-1, 4)
    total = float(np.hypot(arr[:, 2] - arr[:, 0], arr[:, 3] - arr[:, 1]).sum()) / MM
    if total > MAX_WALLS_MM:
        err(1, 1, 2, "E118", f"the walls are {total / 1e6:.0f} km long in all, more than "
            f"{MAX_WALLS_MM / 1e6:g} km", "a world file draws one floor: check the segments")
        arr, segs, vis, seg_at = np.zeros((0, 4)), [], [], []
    for key in ("width", "height"):
        if key not in size:
            err(1, 1, 1, "E107", f"the world has no `{key}`", f"begin the file with `{key} MM`")
            # derive it from the geometry so that the rest of the tools still work
            cols = [0, 2] if key == "width" else [1, 3]
            size[key] = float(max(arr[:, cols].max(initial=1.0) / MM, 1.0))
    W, H = size["width"] * MM, size["height"] * MM
    tol = 1e-6
    outside = ((arr[:, [0, 2]].min(axis=1) < -tol) | (arr[:, [1, 3]].min(axis=1) < -tol)
               | (arr[:, [0, 2]].max(axis=1) > W + tol) | (arr[:, [1, 3]].max(axis=1) > H + tol))
    for i in np.flatnonzero(outside):
        err(*seg_at[i], "W109", "segment lies partly outside the world rectangle",
            "the simulator does not draw outside width x height; fix the coordinates",
            Severity.WARNING)
    if start is not None and not (-tol <= start.x <= W + tol and -tol <= start.y <= H + tol):
        err(*start_at, "W112", "the start `position` lies outside the world rectangle",
            "put the robot's start pose inside width x height", Severity.WARNING)
    if not _border_closed(arr, W, H):
        err(1, 1, 2, "W113", "the world's border rectangle is not drawn completely",
            "add the four border lines (the thesis' `World fronteers`): "
            f"`0 0 0 {size['height']:g}`, `0 0 {size['width']:g} 0`, ...", Severity.WARNING)
    diags.sort(key=sort_key)
    return World(
        width=W,
        height=H,
        segments=_frozen(arr),
        laser_visible=_frozen(np.array([v[0] for v in vis], dtype=bool)),
        sonar_visible=_frozen(np.array([v[1] for v in vis], dtype=bool)),
        lines=_frozen(np.array([a[0] for a in seg_at], dtype=int)),
        start=start,
        diagnostics=tuple(diags),
    )
