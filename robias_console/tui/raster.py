"""A character raster for maps: world metres to terminal cells, vectorised drawing, Braille.

This is the console's own small rasteriser (the shared ``robias_console/mapview.py`` was not
there when the console was written). A :class:`Viewport` maps world metres to cells (a
terminal cell is about twice as tall as wide, so a row spans twice the metres of a column);
a :class:`Canvas` holds one character and one style index per cell and draws whole arrays of
points, segments and circles at once with NumPy. In Braille mode every cell is a 2 x 4 grid
of dots (U+2800..U+28FF), which quadruples the detail of lines and readings; text (labels,
the robot) is always drawn as characters on top.

Examples
--------
>>> vp = Viewport(center=(5.0, 5.0), scale=1.0, width=11, height=5)
>>> cv = Canvas(vp, braille=False)
>>> cv.segments(np.array([[0.0, 5.0, 10.0, 5.0]]), style=1)
>>> cv.text(5.0, 5.0, "@", style=2)
>>> cv.rows()[2]
'-----@-----'
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

SPACE = 32
BRAILLE = 0x2800
# bit of the dot at (sub-column, sub-row) of a Braille cell
_BRAILLE_BITS = np.array([[0x01, 0x02, 0x04, 0x40], [0x08, 0x10, 0x20, 0x80]], dtype=np.uint8)


@dataclass(frozen=True, slots=True)
class Viewport:
    """Which part of the world a ``width`` x ``height`` cell panel shows.

    ``center`` (m) is drawn in the middle cell; ``scale`` is metres per cell across (a row is
    ``2 * scale`` metres tall). World y grows up, rows grow down.
    """

    center: tuple[float, float]
    scale: float
    width: int
    height: int

    def to_cells(self, x, y):
        """Fractional (column, row) of world points; the cell ``(c, r)`` spans ``[c, c+1)``."""
        cx, cy = self.center
        col = (np.asarray(x, dtype=float) - cx) / self.scale + self.width / 2
        row = self.height / 2 - (np.asarray(y, dtype=float) - cy) / (2 * self.scale)
        return col, row

    def to_world(self, col: float, row: float) -> tuple[float, float]:
        """The world point (m) at the centre of cell ``(col, row)``."""
        cx, cy = self.center
        return (cx + (col + 0.5 - self.width / 2) * self.scale,
                cy - (row + 0.5 - self.height / 2) * 2 * self.scale)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """World rectangle shown, ``(xmin, ymin, xmax, ymax)`` (m)."""
        cx, cy = self.center
        hw, hh = self.width * self.scale / 2, self.height * self.scale
        return (cx - hw, cy - hh, cx + hw, cy + hh)


def sample_segments(segs: np.ndarray, step: float = 0.5) -> tuple[np.ndarray, np.ndarray,
                                                                   np.ndarray]:
    """Points every ``step`` (or closer) along each segment ``(N, 4)``, ends included.

    Returns ``(x, y, index)``: coordinates and the segment each point belongs to, in the
    units of ``segs``.

    >>> x, y, i = sample_segments(np.array([[0.0, 0.0, 2.0, 0.0]]), 1.0)
    >>> x.tolist(), i.tolist()
    ([0.0, 1.0, 2.0], [0, 0, 0])
    """
    segs = np.asarray(segs, dtype=float).reshape(-1, 4)
    if segs.shape[0] == 0:
        e = np.zeros(0)
        return e, e, np.zeros(0, dtype=np.intp)
    dx, dy = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    n = np.ceil(np.hypot(dx, dy) / step).astype(np.intp) + 1
    n = np.minimum(n, 100_000)
    idx = np.repeat(np.arange(segs.shape[0]), n)
    starts = np.cumsum(n) - n
    k = np.arange(idx.size) - np.repeat(starts, n)
    denom = np.maximum(n - 1, 1)[idx]
    t = k / denom
    return segs[idx, 0] + t * dx[idx], segs[idx, 1] + t * dy[idx], idx


def _direction_chars(dcol: np.ndarray, drow: np.ndarray) -> np.ndarray:
    """ASCII line characters for directions in cell space: ``-``, ``|``, ``/``, ``\\``."""
    ang = np.degrees(np.arctan2(-drow * 2.0, dcol)) % 180.0  # cells are twice as tall
    out = np.full(ang.shape, ord("-"), dtype=np.uint32)
    out[(ang >= 22.5) & (ang < 67.5)] = ord("/")
    out[(ang >= 67.5) & (ang < 112.5)] = ord("|")
    out[(ang >= 112.5) & (ang < 157.5)] = ord("\\")
    return out


class Canvas:
    """Characters and style indices of a viewport; draw in world metres, read rows or strips.

    Parameters
    ----------
    viewport : Viewport
    braille : bool
        Draw points, lines and circles as Braille dots (2 x 4 per cell).
    """

    def __init__(self, viewport: Viewport, braille: bool = False):
        self.vp = viewport
        self.braille = braille
        h, w = viewport.height, viewport.width
        self.chars = np.full((h, w), SPACE, dtype=np.uint32)
        self.styles = np.zeros((h, w), dtype=np.uint8)
        self.dots = np.zeros((h, w), dtype=np.uint8)
        self.dot_styles = np.zeros((h, w), dtype=np.uint8)
        self._text = np.zeros((h, w), dtype=bool)

    # -- primitives ----------------------------------------------------------------------
    def _cells(self, x, y):
        col, row = self.vp.to_cells(x, y)
        return col, row

    def points(self, x, y, style: int, char: str | np.ndarray = ".") -> None:
        """Mark world points: a character per cell (ASCII) or a dot (Braille)."""
        col, row = self._cells(x, y)
        self._plot(np.atleast_1d(col), np.atleast_1d(row), style, char)

    def _plot(self, col: np.ndarray, row: np.ndarray, style: int, char,
              as_text: bool = False) -> None:
        h, w = self.vp.height, self.vp.width
        if self.braille and not as_text:
            sc = np.floor(col * 2).astype(np.int64)
            sr = np.floor(row * 4).astype(np.int64)
            ok = (sc >= 0) & (sr >= 0) & (sc < 2 * w) & (sr < 4 * h)
            sc, sr = sc[ok], sr[ok]
            r, c = sr // 4, sc // 2
            np.bitwise_or.at(self.dots, (r, c), _BRAILLE_BITS[sc % 2, sr % 4])
            self.dot_styles[r, c] = style
            return
        c = np.floor(col).astype(np.int64)
        r = np.floor(row).astype(np.int64)
        ok = (c >= 0) & (r >= 0) & (c < w) & (r < h)
        if isinstance(char, np.ndarray):
            ch = char[ok]
        else:
            ch = ord(char)
        c, r = c[ok], r[ok]
        self.chars[r, c] = ch
        self.styles[r, c] = style
        self._text[r, c] = as_text

    def segments(self, segs: np.ndarray, style: int, char: str | None = None,
                 as_text: bool = False) -> None:
        """Draw world segments ``(N, 4)`` (m); ASCII picks ``-|/\\`` by direction unless
        ``char`` is given. ``as_text`` draws characters even in Braille mode (over the dots),
        for lines that must stay apart from the walls without colour."""
        segs = np.asarray(segs, dtype=float).reshape(-1, 4)
        if segs.shape[0] == 0:
            return
        c1, r1 = self._cells(segs[:, 0], segs[:, 1])
        c2, r2 = self._cells(segs[:, 2], segs[:, 3])
        # cull segments wholly outside the panel
        w, h = self.vp.width, self.vp.height
        keep = ~(((c1 < 0) & (c2 < 0)) | ((c1 >= w) & (c2 >= w)) |
                 ((r1 < 0) & (r2 < 0)) | ((r1 >= h) & (r2 >= h)))
        cs = np.column_stack((c1, r1, c2, r2))[keep]
        if cs.shape[0] == 0:
            return
        # clip the rest to a margin around the panel so that zoomed-in walls stay cheap
        cs = _clip_segments(cs, -1.0, -1.0, w + 1.0, h + 1.0)
        if cs.shape[0] == 0:
            return
        step = 0.25 if self.braille and not as_text else 0.5
        col, row, idx = sample_segments(cs, step)
        if (self.braille and not as_text) or char is not None:
            self._plot(col, row, style, char or ".", as_text)
            return
        chars = _direction_chars(cs[:, 2] - cs[:, 0], cs[:, 3] - cs[:, 1])[idx]
        self._plot(col, row, style, chars, as_text)

    def polyline(self, xy: np.ndarray, style: int, char: str | None = None) -> None:
        """Draw a path through the ``(N, 2)`` world points."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if xy.shape[0] >= 2:
            self.segments(np.column_stack((xy[:-1], xy[1:])), style, char)

    def circles(self, x, y, r, style: int, char: str = ".") -> None:
        """Draw circles of radius ``r`` (m) around world points, with dots or ``char``."""
        x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
        r = np.broadcast_to(np.asarray(r, dtype=float), x.shape)
        if x.size == 0:
            return
        cells = r / self.vp.scale
        n = int(np.clip(np.ceil(cells.max() * (8 if self.braille else 4)), 12, 720))
        a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
        px = (x[:, None] + r[:, None] * np.cos(a)[None, :]).ravel()
        py = (y[:, None] + r[:, None] * np.sin(a)[None, :]).ravel()
        self.points(px, py, style, char)

    def text(self, x: float, y: float, s: str, style: int, dx: int = 0) -> None:
        """Write ``s`` starting at the cell of world point ``(x, y)``, shifted ``dx`` cells."""
        col, row = self._cells(x, y)
        c0, r = int(np.floor(col)) + dx, int(np.floor(row))
        self.text_at(c0, r, s, style)

    def text_at(self, col: int, row: int, s: str, style: int) -> None:
        """Write ``s`` at cell ``(col, row)`` (clipped to the panel)."""
        if not (0 <= row < self.vp.height):
            return
        for i, ch in enumerate(s):
            c = col + i
            if 0 <= c < self.vp.width:
                self.chars[row, c] = ord(ch)
                self.styles[row, c] = style
                self._text[row, c] = True

    # -- output --------------------------------------------------------------------------
    def _final(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.braille:
            return self.chars, self.styles
        dotted = (self.dots != 0) & ~self._text
        chars = np.where(dotted, BRAILLE + self.dots.astype(np.uint32), self.chars)
        styles = np.where(dotted, self.dot_styles, self.styles)
        return chars, styles

    def rows(self) -> list[str]:
        """The panel as plain text, one string per row."""
        chars, _ = self._final()
        return [row.astype("<u4").tobytes().decode("utf-32-le") for row in chars]

    def strips(self, palette: list[Style | None]) -> list[Strip]:
        """The panel as Textual strips: each run of one style is one segment."""
        chars, styles = self._final()
        w = self.vp.width
        out = []
        for r in range(self.vp.height):
            text = chars[r].astype("<u4").tobytes().decode("utf-32-le")
            srow = styles[r]
            cuts = np.flatnonzero(np.diff(srow)) + 1
            bounds = [0, *cuts.tolist(), w]
            segs = [Segment(text[a:b], palette[srow[a]]) for a, b in zip(bounds, bounds[1:],
                                                                          strict=False)]
            out.append(Strip(segs, w))
        return out


def _clip_segments(cs: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Liang-Barsky clipping of ``(N, 4)`` segments to a rectangle (vectorised); segments that
    miss it are dropped.

    >>> _clip_segments(np.array([[-5.0, 1.0, 5.0, 1.0], [-5.0, 9.0, 5.0, 9.0]]), 0, 0, 2, 2)
    array([[0., 1., 2., 1.]])
    """
    px, py = cs[:, 0], cs[:, 1]
    dx, dy = cs[:, 2] - px, cs[:, 3] - py
    t0 = np.zeros(len(cs))
    t1 = np.ones(len(cs))
    with np.errstate(divide="ignore", invalid="ignore"):
        for p, q in ((-dx, px - x0), (dx, x1 - px), (-dy, py - y0), (dy, y1 - py)):
            t = q / p
            neg = p < 0
            pos = p > 0
            t0 = np.where(neg, np.maximum(t0, t), t0)
            t1 = np.where(pos, np.minimum(t1, t), t1)
            # parallel and outside: empty
            t1 = np.where((p == 0) & (q < 0), -1.0, t1)
    hit = t1 >= t0
    out = np.column_stack((px + t0 * dx, py + t0 * dy, px + t1 * dx, py + t1 * dy))
    return out[hit]
