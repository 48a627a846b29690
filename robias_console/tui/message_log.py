"""The message log: visitor messages, navigator events and console notes, newest at the bottom."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import RichLog

KIND_STYLES = {
    "visitor": "bold",
    "outcome": "bold",
    "error": "bold red",
    "warning": "yellow",
    "fix": "green",
    "console": "dim",
}


class MessageLog(RichLog):
    """A :class:`~textual.widgets.RichLog` that prefixes each line with the simulated time."""

    def __init__(self, *, max_lines: int = 1000, id: str | None = None,
                 classes: str | None = None):
        super().__init__(max_lines=max_lines, min_width=20, wrap=True, markup=False,
                         highlight=False, auto_scroll=True, id=id, classes=classes)
        self.lines_written: list[str] = []

    def add(self, text: str, *, time_s: float | None = None, kind: str = "event") -> None:
        """Append one message; ``kind`` picks its style (visitor, outcome, error, fix, ...)."""
        stamp = f"{time_s:7.1f} " if time_s is not None else "        "
        line = Text(stamp, style="dim")
        line.append(text, style=KIND_STYLES.get(kind, ""))
        self.lines_written.append(stamp + text)
        if self.max_lines and len(self.lines_written) > self.max_lines:
            del self.lines_written[: len(self.lines_written) - self.max_lines]
        self.write(line)
