"""The text area of the editor: a TextArea that marks diagnostics in its gutter and text."""

from __future__ import annotations

from rich.segment import Segment
from rich.style import Style
from textual.binding import Binding
from textual.strip import Strip
from textual.widgets import TextArea

from core.diagnostics import Diagnostic

ERROR_STYLE = Style(color="red", bold=True, underline=True)
WARNING_STYLE = Style(color="yellow", underline=True)


def line_markers(diagnostics: tuple[Diagnostic, ...]) -> dict[int, Diagnostic]:
    """The worst diagnostic of each 0-based line (errors win over warnings, then the first).

    >>> from core.diagnostics import Severity
    >>> d1 = Diagnostic(Severity.WARNING, 2, 1, 3, "W1", "w")
    >>> d2 = Diagnostic(Severity.ERROR, 2, 4, 6, "E1", "e")
    >>> line_markers((d1, d2))[1].code
    'E1'
    """
    out: dict[int, Diagnostic] = {}
    for d in diagnostics:
        row = d.line - 1
        cur = out.get(row)
        if cur is None or (d.is_error and not cur.is_error):
            out[row] = d
    return out


class InterpointsArea(TextArea):
    """Plain-text editing of ``interpoints.txt``, with ``E``/``W`` markers beside the line numbers
    and the offending columns underlined. Set :attr:`diagnostics` after each parse.

    Long lines are not wrapped: the text scrolls sideways. Undo and redo are TextArea's own,
    shown in the footer; ``ctrl+home``/``ctrl+end`` go to the start and end of the file."""

    BINDINGS = [
        Binding("ctrl+z", "undo", "Undo", key_display="ctrl+z"),
        Binding("ctrl+y", "redo", "Redo", key_display="ctrl+y"),
        Binding("ctrl+home", "document_start", "Start of file", show=False),
        Binding("ctrl+end", "document_end", "End of file", show=False),
    ]

    def action_document_start(self) -> None:
        self.move_cursor((0, 0), center=True)

    def action_document_end(self) -> None:
        last = self.document.line_count - 1
        self.move_cursor((last, len(self.document.get_line(last))), center=True)

    def find_next(self, needle: str) -> bool:
        """Select the next occurrence of ``needle`` after the cursor (wrapping round to the
        start, case-insensitive); returns whether there was one."""
        if not needle:
            return False
        lines = self.text.split("\n")
        row, col = self.cursor_location
        want = needle.lower()
        order = [(row, col + 1)] + [(r, 0) for r in range(row + 1, len(lines))] + \
            [(r, 0) for r in range(0, row + 1)]
        for r, start in order:
            at = lines[r].lower().find(want, start)
            if at >= 0:
                self.select_range(r, at, len(needle))
                return True
        return False

    def select_range(self, row: int, col: int, length: int) -> None:
        from textual.widgets.text_area import Selection

        self.selection = Selection((row, col), (row, col + length))
        self.scroll_cursor_visible(center=True)

    def __init__(self, text: str = "", *, id: str | None = None):
        super().__init__(text, soft_wrap=False, show_line_numbers=True, tab_behavior="focus",
                         id=id)
        self._markers: dict[int, Diagnostic] = {}
        self._spans: dict[int, list[Diagnostic]] = {}

    def set_diagnostics(self, diagnostics: tuple[Diagnostic, ...]) -> None:
        self._markers = line_markers(diagnostics)
        spans: dict[int, list[Diagnostic]] = {}
        for d in diagnostics:
            spans.setdefault(d.line - 1, []).append(d)
        self._spans = spans
        self.refresh()

    def render_line(self, y: int) -> Strip:
        strip = super().render_line(y)
        row = y + int(self.scroll_offset.y)
        marker = self._markers.get(row)
        if marker is None or row >= self.document.line_count:
            return strip
        gutter = self.gutter_width
        if gutter >= 2:
            mark = Segment("E" if marker.is_error else "W",
                           ERROR_STYLE if marker.is_error else WARNING_STYLE)
            strip = Strip.join([strip.crop(0, gutter - 2), Strip([mark], 1),
                                strip.crop(gutter - 1, strip.cell_length)])
        scroll_x = int(self.scroll_offset.x)
        for d in self._spans.get(row, ()):
            a = gutter + d.col - 1 - scroll_x
            b = gutter + max(d.end_col, d.col + 1) - 1 - scroll_x
            a, b = max(a, gutter), min(b, strip.cell_length)
            if a >= b:
                continue
            style = ERROR_STYLE if d.is_error else WARNING_STYLE
            strip = Strip.join([strip.crop(0, a), strip.crop(a, b).apply_style(style),
                                strip.crop(b, strip.cell_length)])
        return strip
