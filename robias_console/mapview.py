"""A character-cell map renderer: world metres to terminal cells, lines drawn with NumPy.

Two pieces, both free of any terminal or Textual code so that the console and the command
line share them:

* :class:`Viewport` maps world metres to character cells and back (pan, zoom, fit). A
  terminal cell is about twice as tall as it is wide (``aspect`` = 2), so one row covers
  twice the metres of one column.
* :class:`Canvas` is a grid of characters with a style number per cell (the console maps
  styles to colours). It draws many segments at once, vectorised, either as line characters
  (``- | / \\ +``) or, in Braille mode, as dots: each cell holds 2 x 4 dots, which quadruples
  the resolution.

Examples
--------
>>> vp = Viewport.fit((0.0, 0.0, 4.0, 2.0), cols=9, rows=3)
>>> c = Canvas(9, 3)
>>> c.segments(np.array([[0.0, 0.0, 4.0, 0.0], [0.0, 0.0, 0.0, 2.0]]), vp)
>>> c.text_at(2.0, 1.0, "A", vp)
>>> print(c.render())
|
|   A
+--------
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

CELL_ASPECT = 2.0
"""Height / width of a terminal cell."""

BRAILLE_BASE = 0x2800
# bit of the dot at (sub-column, sub-row) inside a Braille cell
_BRAILLE_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]],
                         dtype=np.uint8)  # indexed [sub_row, sub_col]

# line characters by direction mask: 1 horizontal, 2 vertical, 4 rising '/', 8 falling '\'
_LINE_CHARS = np.array([ord(c) for c in " -|+/+++\\+++X+++"], dtype=np.uint32)


@dataclass(frozen=True, slots=True)
class Viewport:
    """A view of the world: ``cols`` x ``rows`` cells centred on ``(cx, cy)`` metres.

    Parameters
    ----------
    cols, rows : int
        Size of the view in character cells.
    cx, cy : float
        World point (m) at the centre of the view.
    scale : float
        Metres per column; a row covers ``scale * aspect`` metres.
    aspect : float
        Height / width of a cell (about 2 in a terminal).

    Examples
    --------
    >>> vp = Viewport(10, 5, cx=5.0, cy=5.0, scale=1.0)
    >>> vp.to_cell(5.0, 5.0)
    (5.0, 2.5)
    >>> vp.cell_of(0.0, 10.0)
    (0, 0)
    """

    cols: int
    rows: int
    cx: float
    cy: float
    scale: float
    aspect: float = CELL_ASPECT

    @classmethod
    def fit(cls, bounds: tuple[float, float, float, float], cols: int, rows: int,
            aspect: float = CELL_ASPECT) -> Viewport:
        """The viewport that shows ``bounds`` (xmin, ymin, xmax, ymax; m) whole, centred."""
        x0, y0, x1, y1 = bounds
        w = max(x1 - x0, 1e-9)
        h = max(y1 - y0, 1e-9)
        cols, rows = max(int(cols), 1), max(int(rows), 1)
        # the last column/row must still contain the far edge: divide by (n - tiny)
        scale = max(w / (cols - 1e-6), h / ((rows - 1e-6) * aspect))
        return cls(cols, rows, 0.5 * (x0 + x1), 0.5 * (y0 + y1), scale, aspect)

    @staticmethod
    def rows_for(bounds: tuple[float, float, float, float], cols: int,
                 aspect: float = CELL_ASPECT) -> int:
        """How many rows show ``bounds`` at full width ``cols`` without distortion."""
        x0, y0, x1, y1 = bounds
        scale = max(x1 - x0, 1e-9) / max(cols, 1)
        return max(int(math.ceil((y1 - y0) / (scale * aspect))), 1)

    @property
    def row_scale(self) -> float:
        """Metres per row."""
        return self.scale * self.aspect

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """The world rectangle (m) the view shows: (xmin, ymin, xmax, ymax)."""
        hw, hh = 0.5 * self.cols * self.scale, 0.5 * self.rows * self.row_scale
        return (self.cx - hw, self.cy - hh, self.cx + hw, self.cy + hh)

    def to_cell(self, x, y):
        """Continuous cell coordinates ``(col, row)`` of world points (row 0 at the top);
        cell ``(c, r)`` covers ``c <= col < c + 1``. Works on scalars and arrays."""
        col = 0.5 * self.cols + (np.asarray(x, dtype=float) - self.cx) / self.scale
        row = 0.5 * self.rows - (np.asarray(y, dtype=float) - self.cy) / self.row_scale
        if np.ndim(col) == 0:
            return float(col), float(row)
        return col, row

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """The integer cell ``(col, row)`` holding world point ``(x, y)``."""
        c, r = self.to_cell(x, y)
        return int(math.floor(c)), int(math.floor(r))

    def to_world(self, col, row):
        """World coordinates (m) of cell coordinates; ``(c + 0.5, r + 0.5)`` is the centre
        of cell ``(c, r)``."""
        x = self.cx + (np.asarray(col, dtype=float) - 0.5 * self.cols) * self.scale
        y = self.cy - (np.asarray(row, dtype=float) - 0.5 * self.rows) * self.row_scale
        if np.ndim(x) == 0:
            return float(x), float(y)
        return x, y

    def pan(self, dcols: float, drows: float) -> Viewport:
        """The view moved by ``dcols`` columns right and ``drows`` rows down."""
        return replace(self, cx=self.cx + dcols * self.scale,
                       cy=self.cy - drows * self.row_scale)

    def centred(self, x: float, y: float) -> Viewport:
        """The same view centred on world point ``(x, y)``."""
        return replace(self, cx=float(x), cy=float(y))

    def zoom(self, factor: float, about: tuple[float, float] | None = None) -> Viewport:
        """Zoom in by ``factor`` (> 1 magnifies), keeping world point ``about`` (default the
        centre) on the same cell."""
        if factor <= 0 or not math.isfinite(factor):
            raise ValueError("zoom factor must be a positive number")
        ax, ay = about if about is not None else (self.cx, self.cy)
        return replace(self, cx=ax + (self.cx - ax) / factor, cy=ay + (self.cy - ay) / factor,
                       scale=self.scale / factor)


@dataclass(frozen=True, eq=False)
class Raster:
    """What :meth:`Canvas.raster` computed for a canvas of ``cols`` x ``rows`` cells: in
    Braille mode the dot ``bits`` of every cell, else the cells ``(rr, cc)`` and their
    character ``codes``. Painting it costs a few whole-grid operations, so that what does not
    move between frames (the walls) is rasterised once per view."""

    cols: int
    rows: int
    braille: bool
    bits: np.ndarray | None = None
    rr: np.ndarray | None = None
    cc: np.ndarray | None = None
    codes: np.ndarray | None = None


class Canvas:
    """A ``cols`` x ``rows`` character grid with a style number per cell.

    Draw calls paint over what is there; within one :meth:`segments` call, crossing lines
    merge (``+``). In Braille mode lines and points are dots (2 x 4 per cell) that
    accumulate; text always replaces whole cells.

    Parameters
    ----------
    cols, rows : int
        Size in cells.
    braille : bool
        Draw lines and points as Braille dots.
    """

    def __init__(self, cols: int, rows: int, braille: bool = False):
        self.cols = max(int(cols), 1)
        self.rows = max(int(rows), 1)
        self.braille = braille
        self.codes = np.full((self.rows, self.cols), ord(" "), dtype=np.uint32)
        self.styles = np.zeros((self.rows, self.cols), dtype=np.uint8)
        self._dots = np.zeros((self.rows, self.cols), dtype=np.uint8)  # Braille bits
        self._text = np.zeros((self.rows, self.cols), dtype=bool)  # cells held by text

    # ----------------------------------------------------------------- rasterising
    def _sample(self, cells: np.ndarray, sub: tuple[int, int]):
        """Integer sub-cell positions along segments ``cells`` (N, 4) given in sub-cell
        coordinates, clipped to the grid; with the index of the segment of each sample."""
        sx, sy = sub
        w, h = self.cols * sx, self.rows * sy
        # cull segments entirely outside the grid
        lo_x = np.minimum(cells[:, 0], cells[:, 2])
        hi_x = np.maximum(cells[:, 0], cells[:, 2])
        lo_y = np.minimum(cells[:, 1], cells[:, 3])
        hi_y = np.maximum(cells[:, 1], cells[:, 3])
        keep = (hi_x >= 0) & (lo_x < w) & (hi_y >= 0) & (lo_y < h)
        keep &= np.isfinite(cells).all(axis=1)
        idx = np.flatnonzero(keep)
        c = cells[idx]
        # clip end points to a slightly enlarged grid so that huge zooms stay cheap
        c = _clip_segments(c, -1.0, -1.0, w + 1.0, h + 1.0)
        ok = np.isfinite(c).all(axis=1)
        idx, c = idx[ok], c[ok]
        if len(c) == 0:
            return np.zeros(0, int), np.zeros(0, int), np.zeros(0, int)
        n = np.ceil(np.maximum(np.abs(c[:, 2] - c[:, 0]), np.abs(c[:, 3] - c[:, 1])) * 2.0)
        n = n.astype(np.int64) + 1
        seg = np.repeat(np.arange(len(c)), n)
        first = np.cumsum(n) - n
        denom = np.maximum(n - 1, 1)[seg]
        t = (np.arange(int(n.sum())) - first[seg]) / denom
        x = c[seg, 0] + t * (c[seg, 2] - c[seg, 0])
        y = c[seg, 1] + t * (c[seg, 3] - c[seg, 1])
        ix = np.floor(x).astype(np.int64)
        iy = np.floor(y).astype(np.int64)
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        return ix[inside], iy[inside], idx[seg[inside]]

    def segments(self, segs, viewport: Viewport, style: int = 0,
                 char: str | None = None) -> None:
        """Draw world segments (an ``(N, 4)`` array of x1 y1 x2 y2, metres).

        Parameters
        ----------
        segs : array_like
            Segments in world metres.
        viewport : Viewport
        style : int
            Style number written to every cell drawn.
        char : str, optional
            One character to draw with instead of the line characters (ignored in
            Braille mode).
        """
        self.paint(self.raster(segs, viewport, char), style)

    def raster(self, segs, viewport: Viewport, char: str | None = None) -> Raster | None:
        """The cells (or Braille dots) that :meth:`segments` would draw, without drawing
        them: a :class:`Raster` to :meth:`paint` on this canvas, or on any canvas of the
        same size and mode, as often as needed (None when nothing is in view).

        >>> c = Canvas(5, 1)
        >>> r = c.raster([[0.0, 0.0, 4.0, 0.0]], Viewport(5, 1, 2.5, 0.0, 1.0))
        >>> c.text(0, 0, "A")
        >>> c.paint(r, 1)
        >>> c.render()
        'A----'
        """
        segs = np.asarray(segs, dtype=float).reshape(-1, 4)
        if len(segs) == 0:
            return None
        sub = (2, 4) if self.braille else (1, 1)
        c0, r0 = viewport.to_cell(segs[:, 0], segs[:, 1])
        c1, r1 = viewport.to_cell(segs[:, 2], segs[:, 3])
        cells = np.column_stack([c0 * sub[0], r0 * sub[1], c1 * sub[0], r1 * sub[1]])
        ix, iy, sid = self._sample(cells, sub)
        if ix.size == 0:
            return None
        if self.braille:
            return Raster(self.cols, self.rows, True, bits=self._dot_bits(ix, iy))
        if char is not None:
            return Raster(self.cols, self.rows, False, rr=iy, cc=ix,
                          codes=np.full(ix.size, ord(char[:1] or " "), dtype=np.uint32))
        # direction of each segment in cell space (rows grow downwards)
        dx = cells[:, 2] - cells[:, 0]
        dy = -(cells[:, 3] - cells[:, 1]) * viewport.aspect
        ang = np.degrees(np.arctan2(dy, dx)) % 180.0
        bit = np.where((ang < 22.5) | (ang >= 157.5), 1,
                       np.where((ang >= 67.5) & (ang < 112.5), 2,
                                np.where(ang < 67.5, 4, 8))).astype(np.uint8)
        mask = np.zeros((self.rows, self.cols), dtype=np.uint8)
        for b in (1, 2, 4, 8):  # four fancy assignments: no ufunc.at needed
            sel = bit[sid] == b
            mask[iy[sel], ix[sel]] |= b
        rr, cc = np.nonzero(mask)
        return Raster(self.cols, self.rows, False, rr=rr, cc=cc, codes=_LINE_CHARS[mask[rr, cc]])

    def paint(self, raster: Raster | None, style: int = 0) -> None:
        """Draw a :meth:`raster` (of a canvas of this size and mode) in ``style``: over
        what is drawn, under the text."""
        if raster is None:
            return
        if (raster.cols, raster.rows, raster.braille) != (self.cols, self.rows, self.braille):
            raise ValueError("a raster of another canvas size or mode")
        if raster.braille:
            self._paint_bits(raster.bits, style)
        else:
            self._put(raster.rr, raster.cc, raster.codes, style)

    def polyline(self, xy, viewport: Viewport, style: int = 0, closed: bool = False,
                 char: str | None = None) -> None:
        """Draw a polyline through world points ``xy`` (an ``(N, 2)`` array, metres)."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if len(xy) < 2:
            self.points(xy, viewport, style=style, char=char or "o")
            return
        if closed:
            xy = np.vstack([xy, xy[:1]])
        self.segments(np.hstack([xy[:-1], xy[1:]]), viewport, style=style, char=char)

    def circle(self, x: float, y: float, r: float, viewport: Viewport, style: int = 0,
               char: str | None = None) -> None:
        """Draw a circle of radius ``r`` metres as a polygon fine enough for the view."""
        cells = max(r / viewport.scale, 1.0)
        n = int(min(max(8, 4 * math.ceil(cells)), 256))
        a = np.linspace(0.0, 2 * math.pi, n + 1)
        self.polyline(np.column_stack([x + r * np.cos(a), y + r * np.sin(a)]), viewport,
                      style=style, char=char)

    def points(self, xy, viewport: Viewport, style: int = 0, char: str = "o") -> None:
        """Mark world points ``xy`` (an ``(N, 2)`` array, metres) with ``char`` (one dot
        each in Braille mode)."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if len(xy) == 0:
            return
        c, r = viewport.to_cell(xy[:, 0], xy[:, 1])
        if self.braille:
            ix, iy = np.floor(c * 2).astype(np.int64), np.floor(r * 4).astype(np.int64)
            ok = (ix >= 0) & (ix < self.cols * 2) & (iy >= 0) & (iy < self.rows * 4)
            self._set_dots(ix[ok], iy[ok], style)
            return
        ix, iy = np.floor(c).astype(np.int64), np.floor(r).astype(np.int64)
        ok = (ix >= 0) & (ix < self.cols) & (iy >= 0) & (iy < self.rows)
        self._put(iy[ok], ix[ok], np.full(int(ok.sum()), ord(char[:1] or " "), np.uint32),
                  style)

    def text(self, col: int, row: int, s: str, style: int = 0) -> None:
        """Write ``s`` from cell ``(col, row)`` rightwards, clipped to the grid."""
        if not 0 <= row < self.rows:
            return
        for k, ch in enumerate(s):
            cc = col + k
            if 0 <= cc < self.cols:
                self.codes[row, cc] = ord(ch)
                self.styles[row, cc] = style
                self._text[row, cc] = True
                self._dots[row, cc] = 0

    def text_held(self, col: int, row: int) -> bool:
        """Whether cell ``(col, row)`` holds text (outside the grid: yes, nothing goes there)."""
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            return True
        return bool(self._text[row, col])

    def label(self, col: int, row: int, s: str, style: int = 0) -> bool:
        """Write ``s`` at ``(col, row)`` only if all of it fits and neither it nor the cell on
        either side holds text already (so a number never runs into another, nor is cut
        into a shorter one); returns whether it was written.

        >>> c = Canvas(6, 1)
        >>> c.label(0, 0, "42"), c.label(2, 0, "7"), c.label(3, 0, "7"), c.label(5, 0, "42")
        (True, False, True, False)
        >>> c.render()
        '42 7'
        """
        if not (0 <= row < self.rows and 0 <= col and col + len(s) <= self.cols):
            return False
        if self._text[row, max(col - 1, 0):col + len(s) + 1].any():
            return False
        self.text(col, row, s, style)
        return True

    def label_at(self, x: float, y: float, s: str, viewport: Viewport, style: int = 0) -> bool:
        """:meth:`label` centred on the cell of world point ``(x, y)``."""
        c, r = viewport.to_cell(x, y)
        if not (math.isfinite(c) and math.isfinite(r)):
            return False
        return self.label(int(math.floor(c)) - (len(s) - 1) // 2, int(math.floor(r)), s, style)

    def text_at(self, x: float, y: float, s: str, viewport: Viewport, style: int = 0,
                centred: bool = False) -> None:
        """Write ``s`` at the cell of world point ``(x, y)`` (centred on it if asked)."""
        c, r = viewport.to_cell(x, y)
        if not (math.isfinite(c) and math.isfinite(r)):
            return
        col = int(math.floor(c)) - (len(s) // 2 if centred else 0)
        self.text(col, int(math.floor(r)), s, style)

    def clear(self) -> None:
        self.codes.fill(ord(" "))
        self.styles.fill(0)
        self._dots.fill(0)
        self._text.fill(False)

    # ----------------------------------------------------------------- internals
    def _put(self, rr: np.ndarray, cc: np.ndarray, codes: np.ndarray, style: int) -> None:
        free = ~self._text[rr, cc]
        rr, cc, codes = rr[free], cc[free], codes[free]
        self.codes[rr, cc] = codes
        self.styles[rr, cc] = style

    def _set_dots(self, ix: np.ndarray, iy: np.ndarray, style: int) -> None:
        self._paint_bits(self._dot_bits(ix, iy), style)

    def _dot_bits(self, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
        """``(rows, cols)`` Braille bits of the dots at sub-cells ``(ix, iy)``."""
        bit = _BRAILLE_BITS[iy & 3, ix & 1]
        flat = (iy >> 2) * self.cols + (ix >> 1)
        bits = np.zeros(self.rows * self.cols, dtype=np.uint8)
        for b in np.unique(bit):  # at most 8 values: OR each into its cells
            bits[flat[bit == b]] |= b
        return bits.reshape(self.rows, self.cols)

    def _paint_bits(self, bits: np.ndarray, style: int) -> None:
        touched = (bits != 0) & ~self._text
        self._dots |= np.where(touched, bits, 0).astype(np.uint8)
        self.codes[touched] = BRAILLE_BASE + self._dots[touched].astype(np.uint32)
        self.styles[touched] = style

    # ----------------------------------------------------------------- output
    def lines(self) -> list[str]:
        """The grid as strings, one per row (trailing spaces kept)."""
        return self._row_strings().tolist()

    def _row_strings(self) -> np.ndarray:
        """Each row's code points read as one UCS-4 string (no Python loop over cells)."""
        return np.ascontiguousarray(self.codes, dtype="<u4").view(f"<U{self.cols}").ravel()

    def runs(self, row: int, text: str | None = None) -> list[tuple[str, int]]:
        """Row ``row`` as runs of equal style: ``[(text, style), ...]``, for colouring.

        >>> c = Canvas(4, 1)
        >>> c.text(1, 0, "ab", style=2)
        >>> c.runs(0)
        [(' ', 0), ('ab', 2), (' ', 0)]
        """
        st = self.styles[row]
        cut = np.flatnonzero(st[1:] != st[:-1]) + 1
        bounds = [0, *cut.tolist(), self.cols]
        line = text if text is not None else str(self._row_strings()[row])
        styles = st[bounds[:-1]].tolist()
        return [(line[a:b], s) for a, b, s in zip(bounds[:-1], bounds[1:], styles, strict=True)]

    def all_runs(self) -> list[list[tuple[str, int]]]:
        """:meth:`runs` of every row."""
        rows = self._row_strings().tolist()
        return [self.runs(r, rows[r]) for r in range(self.rows)]

    def render(self) -> str:
        """The grid as one string, without the trailing spaces of each row."""
        return "\n".join(r.rstrip() for r in self.lines())


def _clip_segments(c: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """Liang-Barsky clipping of segments (N, 4) to a rectangle; rows entirely outside
    become NaN."""
    px, py = c[:, 0], c[:, 1]
    dx, dy = c[:, 2] - px, c[:, 3] - py
    t0 = np.zeros(len(c))
    t1 = np.ones(len(c))
    alive = np.ones(len(c), dtype=bool)
    for p, q in ((-dx, px - x0), (dx, x1 - px), (-dy, py - y0), (dy, y1 - py)):
        parallel = p == 0
        alive &= ~(parallel & (q < 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
        t0 = np.where(~parallel & (p < 0), np.maximum(t0, r), t0)
        t1 = np.where(~parallel & (p > 0), np.minimum(t1, r), t1)
    alive &= t0 <= t1
    out = np.column_stack([px + t0 * dx, py + t0 * dy, px + t1 * dx, py + t1 * dy])
    out[~alive] = np.nan
    return out
