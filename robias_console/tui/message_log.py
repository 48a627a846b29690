"""The message log: visitor messages, navigator events and console notes, newest at the bottom."""

from __future__ import annotations

from rich.text import Text
from textual.widgets import RichLog

KINDS = ("visitor", "error", "warning", "fix", "console", "event")
"""What a message can be; each has its style in ``console.tcss`` (``message-log--KIND``)."""


class MessageLog(RichLog):
    """A :class:`~textual.widgets.RichLog` that prefixes each line with the simulated time;
    the style of each kind of message is the component class ``message-log--KIND``."""

    COMPONENT_CLASSES = {f"message-log--{k}" for k in KINDS} | {"message-log--time"}

    def __init__(self, *, max_lines: int = 1000, id: str | None = None,
                 classes: str | None = None):
        super().__init__(max_lines=max_lines, min_width=20, wrap=True, markup=False,
                         highlight=False, auto_scroll=True, id=id, classes=classes)
        self.lines_written: list[str] = []
        self._unstyled: list[tuple[str, str, str]] = []  # added before the styles were known

    def add(self, text: str, *, time_s: float | None = None, kind: str = "event") -> None:
        """Append one message; ``kind`` picks its style (visitor, outcome, error, fix, ...)."""
        stamp = f"{time_s:7.1f} " if time_s is not None else "        "
        kind = "visitor" if kind == "outcome" else kind
        self.lines_written.append(stamp + text)
        if self.max_lines and len(self.lines_written) > self.max_lines:
            del self.lines_written[: len(self.lines_written) - self.max_lines]
        if self.is_mounted:
            self.write(self._styled(stamp, text, kind))
        else:
            self._unstyled.append((stamp, text, kind))

    def on_mount(self) -> None:
        for stamp, text, kind in self._unstyled:
            self.write(self._styled(stamp, text, kind))
        self._unstyled.clear()

    def clear(self) -> MessageLog:
        self._unstyled.clear()
        return super().clear()

    def _styled(self, stamp: str, text: str, kind: str) -> Text:
        line = Text(stamp, style=self.get_component_rich_style("message-log--time"))
        if kind in KINDS and kind != "event":
            line.append(text, style=self.get_component_rich_style(f"message-log--{kind}"))
        else:
            line.append(text)
        return line
