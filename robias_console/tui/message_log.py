"""The message log: visitor messages, navigator events and console notes, newest at the bottom.

Routine messages (localization fixes, every few seconds) are left out unless asked for
(:attr:`MessageLog.show_routine`, key ``l``): the status panel shows the last fix, and the
log's bottom border counts the ones left out. Errors and visitor messages are also posted up
as :class:`MessageLog.Important`, so that the screen can keep them in sight until the
operator acknowledges them.
"""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text
from textual.message import Message
from textual.reactive import reactive
from textual.widgets import RichLog

KINDS = ("visitor", "error", "warning", "fix", "console", "event")
"""What a message can be; each has its style in ``console.tcss`` (``message-log--KIND``)."""

ROUTINE = frozenset({"fix"})
"""Kinds left out of the log unless :attr:`MessageLog.show_routine`."""

IMPORTANT = frozenset({"error", "visitor"})
"""Kinds that stay in sight until acknowledged (:class:`MessageLog.Important`)."""


@dataclass(frozen=True, slots=True)
class Entry:
    """One message: simulated time (s, or ``None``), text, kind."""

    time_s: float | None
    text: str
    kind: str

    @property
    def stamp(self) -> str:
        return f"{self.time_s:7.1f} " if self.time_s is not None else "        "


class MessageLog(RichLog):
    """A :class:`~textual.widgets.RichLog` that prefixes each line with the simulated time;
    the style of each kind of message is the component class ``message-log--KIND``."""

    COMPONENT_CLASSES = {f"message-log--{k}" for k in KINDS} | {"message-log--time"}

    show_routine: reactive[bool] = reactive(False)

    class Important(Message):
        """An error or a visitor message was added (``entry``)."""

        def __init__(self, entry: Entry):
            super().__init__()
            self.entry = entry

    def __init__(self, *, max_lines: int = 1000, id: str | None = None,
                 classes: str | None = None):
        super().__init__(max_lines=max_lines, min_width=20, wrap=True, markup=False,
                         highlight=False, auto_scroll=True, id=id, classes=classes)
        self.entries: list[Entry] = []
        self.lines_written: list[str] = []  # every message, shown or left out, as text
        self.routine_hidden = 0

    def add(self, text: str, *, time_s: float | None = None, kind: str = "event") -> None:
        """Append one message; ``kind`` picks its style (visitor, outcome, error, fix, ...)."""
        kind = "visitor" if kind == "outcome" else kind
        entry = Entry(time_s, text, kind)
        self.entries.append(entry)
        self.lines_written.append(entry.stamp + text)
        if self.max_lines and len(self.entries) > self.max_lines:
            del self.entries[: len(self.entries) - self.max_lines]
            del self.lines_written[: len(self.lines_written) - self.max_lines]
        if kind in IMPORTANT:
            self.post_message(self.Important(entry))
        if kind in ROUTINE and not self.show_routine:
            self.routine_hidden += 1
            self._show_subtitle()
            return
        if self.is_mounted:
            self.write(self._styled(entry))

    def clear(self) -> MessageLog:
        """Forget every message."""
        self.entries.clear()
        self.lines_written.clear()
        self.routine_hidden = 0
        self._show_subtitle()
        return super().clear()

    def on_mount(self) -> None:
        self._rewrite()

    def watch_show_routine(self) -> None:
        if self.is_mounted:
            self._rewrite()

    def _rewrite(self) -> None:
        """Write the log again from :attr:`entries` (routine ones only if shown)."""
        super().clear()
        shown = [e for e in self.entries if self.show_routine or e.kind not in ROUTINE]
        for e in shown:
            self.write(self._styled(e))
        self.routine_hidden = len(self.entries) - len(shown)
        self._show_subtitle()

    def _show_subtitle(self) -> None:
        n = self.routine_hidden
        self.border_subtitle = (f"{n} routine fix{'es' if n != 1 else ''} left out, "
                                "l shows all") if n else ""

    def _styled(self, e: Entry) -> Text:
        line = Text(e.stamp, style=self.get_component_rich_style("message-log--time"))
        if e.kind in KINDS and e.kind != "event":
            line.append(e.text, style=self.get_component_rich_style(f"message-log--{e.kind}"))
        else:
            line.append(e.text)
        return line
