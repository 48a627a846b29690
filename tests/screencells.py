"""Read a Textual screenshot (SVG) back into cells: character, foreground and background colour,
bold. For tests of what a screen shows (for example that nothing is drawn in its own background
colour)."""

from __future__ import annotations

import html
import re
from dataclasses import dataclass

CELL_W = 12.2    # Textual's SVG export: a cell is 12.2 units wide
LINE_H = 24.4    # and 24.4 high


@dataclass(frozen=True)
class Cell:
    char: str
    fg: str
    bg: str
    bold: bool


def _lum(hex_colour: str) -> float:
    r, g, b = (int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def contrast(cell: Cell) -> float:
    """Difference of luminance (0..1) between the cell's text and its background."""
    return abs(_lum(cell.fg) - _lum(cell.bg))


def cells(svg: str) -> dict[tuple[int, int], Cell]:
    """``(col, row) -> Cell`` for every cell with a visible character."""
    styles = {m.group(1): m.group(2) for m in re.finditer(
        r"\.(terminal-[\w-]+) \{([^}]*)\}", svg)}
    bgs: dict[tuple[int, int], str] = {}
    for m in re.finditer(r'<rect fill="(#[0-9a-f]{6})" x="([\d.]+)" y="([\d.]+)" '
                         r'width="([\d.]+)" height="([\d.]+)"', svg):
        fill, x, y, w = m.group(1), float(m.group(2)), float(m.group(3)), float(m.group(4))
        row = int(round((y - 1.5) / LINE_H))
        for col in range(int(round(x / CELL_W)), int(round((x + w) / CELL_W))):
            bgs[(col, row)] = fill
    out: dict[tuple[int, int], Cell] = {}
    for m in re.finditer(r'<text class="([\w-]+)" x="([\d.]+)" y="([\d.]+)" '
                         r'textLength="[\d.]+" clip-path="[^"]*">(.*?)</text>', svg):
        style = styles.get(m.group(1), "")
        fg = re.search(r"fill: (#[0-9a-f]{6})", style)
        col0, row = int(round(float(m.group(2)) / CELL_W)), int(round(
            (float(m.group(3)) - 20) / LINE_H))
        for i, ch in enumerate(html.unescape(m.group(4))):
            if ch in (" ", "\xa0"):
                continue
            out[(col0 + i, row)] = Cell(ch, fg.group(1) if fg else "#c5c8c6",
                                        bgs.get((col0 + i, row), "#000000"),
                                        "bold" in style)
    return out


def text_rows(svg: str) -> list[str]:
    """The screen's text, one string per row (spaces where nothing is drawn)."""
    grid = cells(svg)
    if not grid:
        return []
    width = max(c for c, _ in grid) + 1
    height = max(r for _, r in grid) + 1
    return ["".join(grid[(c, r)].char if (c, r) in grid else " " for c in range(width))
            for r in range(height)]
