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
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from core.diagnostics import Diagnostic, Severity
from core.geometry import Pose

MM = 0.001
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")
_TOKEN = re.compile(r"\S+")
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


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def parse_world(text: str) -> World:
    """Parse a world file.

    Never raises for bad input: problems are reported in ``World.diagnostics`` and the
    offending line is skipped.

    Examples
    --------
    >>> w = parse_world("width 2000\\nheight 1000\\n0 0 2000 0\\npush 1000 0 90\\n0 0 500 0\\npop")
    >>> w.segments.round(3).tolist()
    [[0.0, 0.0, 2.0, 0.0], [1.0, 0.0, 1.0, 0.5]]
    """
    diags: list[Diagnostic] = []
    segs: list[tuple[float, float, float, float]] = []
    vis: list[tuple[bool, bool]] = []
    seg_lines: list[int] = []
    width = height = None
    start: Pose | None = None
    stack: list[tuple[float, float, float, int]] = []  # (x, y, theta) of frames, mm/rad, line
    fx = fy = fth = 0.0
    visible = (True, True)

    def err(line, col, end, code, msg, hint, sev=Severity.ERROR):
        diags.append(Diagnostic(sev, line, col, end, code, msg, hint))

    for lineno, raw in enumerate(text.splitlines(), start=1):
        m = _VISIBLE.match(raw.strip())
        if m:
            who = {w.lower() for w in m.group(1).split(";")[0].split()}
            if who <= {"all"} and who:
                visible = (True, True)
            elif who == {"none"}:
                visible = (False, False)
            elif who and who <= {"laser", "sonar"}:
                visible = ("laser" in who, "sonar" in who)
            else:
                err(lineno, 1, len(raw) + 1, "W-VIS", "`;@visible` expects all, none, laser or sonar",
                    "write for example `;@visible none` before a table top", Severity.WARNING)
            continue
        body = raw.split(";", 1)[0]
        toks = [(t.group(), t.start() + 1, t.end() + 1) for t in _TOKEN.finditer(body)]
        if not toks:
            continue
        word, c0, _ = toks[0]
        line_end = toks[-1][2]
        key = word.lower()

        def numbers(items, n, what):
            if len(items) != n:
                err(lineno, c0, line_end, "E-ARITY",
                    f"`{word}` takes {n} number{'s' if n > 1 else ''}, got {len(items)}",
                    f"write `{what}`")
                return None
            vals = []
            for tok, a, b in items:
                if not _NUMBER.match(tok):
                    err(lineno, a, b, "E-NUMBER", f"expected a number, got `{tok}`",
                        f"write `{what}` with numbers in mm (degrees for angles)")
                    return None
                v = float(tok)
                if not math.isfinite(v):
                    err(lineno, a, b, "E-NUMBER", f"`{tok}` is not a finite number", f"write `{what}`")
                    return None
                vals.append(v)
            return vals

        if key in ("width", "height"):
            vals = numbers(toks[1:], 1, f"{key} MM")
            if vals is None:
                continue
            if vals[0] <= 0:
                err(lineno, toks[1][1], toks[1][2], "E-SIZE", f"{key} must be positive",
                    f"write the world's {key} in mm")
                continue
            if key == "width":
                width = vals[0]
            else:
                height = vals[0]
        elif key == "push":
            vals = numbers(toks[1:], 3, "push X Y THETA")
            if vals is None:
                continue
            stack.append((fx, fy, fth, lineno))
            c, s = _cos_sin(fth)
            fx, fy = fx + c * vals[0] - s * vals[1], fy + s * vals[0] + c * vals[1]
            fth = fth + math.radians(vals[2])
        elif key == "pop":
            if len(toks) > 1:
                err(lineno, toks[1][1], line_end, "E-ARITY", "`pop` takes no parameters",
                    "write `pop` alone on its line")
            if not stack:
                err(lineno, c0, toks[0][2], "E-POP", "`pop` without a matching `push`",
                    "remove this `pop` or add a `push X Y THETA` before it")
                continue
            fx, fy, fth, _ = stack.pop()
        elif key == "position":
            vals = numbers(toks[1:], 3, "position X Y THETA")
            if vals is None:
                continue
            c, s = _cos_sin(fth)
            px, py = fx + c * vals[0] - s * vals[1], fy + s * vals[0] + c * vals[1]
            start = Pose(px * MM, py * MM, math.atan2(math.sin(fth + math.radians(vals[2])),
                                                      math.cos(fth + math.radians(vals[2]))))
        elif _NUMBER.match(word):
            vals = numbers(toks, 4, "X1 Y1 X2 Y2")
            if vals is None:
                continue
            c, s = _cos_sin(fth)
            x1, y1, x2, y2 = vals
            a = (fx + c * x1 - s * y1, fy + s * x1 + c * y1)
            b = (fx + c * x2 - s * y2, fy + s * x2 + c * y2)
            if a == b:
                err(lineno, c0, line_end, "W-ZERO", "segment of zero length",
                    "remove it, or give two different end points", Severity.WARNING)
                continue
            segs.append((a[0] * MM, a[1] * MM, b[0] * MM, b[1] * MM))
            vis.append(visible)
            seg_lines.append(lineno)
        else:
            err(lineno, c0, toks[0][2], "E-DIRECTIVE", f"unknown directive `{word}`",
                "a line is a segment `X1 Y1 X2 Y2`, or width, height, push, pop or position")

    n_lines = text.count("\n") + 1
    for _, _, _, pl in stack:
        err(pl, 1, 5, "E-PUSH", "`push` is never closed by a `pop`", "add a `pop` after its segments")
    if width is None:
        err(1, 1, 1, "E-NOSIZE", "the world has no `width`", "begin the file with `width MM`")
    if height is None:
        err(1, 1, 1, "E-NOSIZE", "the world has no `height`", "begin the file with `height MM`")
    arr = np.array(segs, dtype=float).reshape(-1, 4)
    if width is None or height is None:
        # derive from the geometry so that the rest of the tools still work
        width = width if width is not None else float(max(arr[:, [0, 2]].max(initial=1.0) / MM, 1.0))
        height = height if height is not None else float(max(arr[:, [1, 3]].max(initial=1.0) / MM, 1.0))
    W, H = width * MM, height * MM
    tol = 1e-6
    for i, (x1, y1, x2, y2) in enumerate(segs):
        if min(x1, x2) < -tol or min(y1, y2) < -tol or max(x1, x2) > W + tol or max(y1, y2) > H + tol:
            err(seg_lines[i], 1, 2, "W-OUTSIDE", "segment lies partly outside the world rectangle",
                "the simulator does not draw outside width x height; fix the coordinates",
                Severity.WARNING)
    del n_lines
    return World(
        width=W,
        height=H,
        segments=_frozen(arr),
        laser_visible=_frozen(np.array([v[0] for v in vis], dtype=bool)),
        sonar_visible=_frozen(np.array([v[1] for v in vis], dtype=bool)),
        lines=_frozen(np.array(seg_lines, dtype=int)),
        start=start,
        diagnostics=tuple(diags),
    )
