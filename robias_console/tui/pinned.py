"""Errors and visitor messages the operator has not acknowledged yet, kept above the log.

However many routine lines follow, an error ("Door closed, please open it") stays in sight
here until the operator acknowledges it (key ``a``); the log keeps it as well.
"""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from robias_console.tui.message_log import Entry

SHOWN = 3  # the newest ones shown; older ones are counted


class PinnedMessages(Widget):
    """Shows :attr:`entries` (newest last); hidden while there is none."""

    COMPONENT_CLASSES = {"pinned--error", "pinned--visitor"}

    entries: reactive[tuple[Entry, ...]] = reactive((), layout=True)

    def pin(self, entry: Entry) -> None:
        self.entries = (*self.entries, entry)

    def acknowledge(self) -> int:
        """Forget them all; returns how many there were."""
        n, self.entries = len(self.entries), ()
        return n

    def watch_entries(self, entries: tuple[Entry, ...]) -> None:
        self.display = bool(entries)

    def on_mount(self) -> None:
        self.display = bool(self.entries)

    def render(self) -> Text:
        out = Text(no_wrap=True, overflow="ellipsis")
        older = len(self.entries) - SHOWN
        if older > 0:
            out.append(f"(+{older} earlier) ")
        for i, e in enumerate(self.entries[-SHOWN:]):
            if i or older > 0:
                out.append("\n")
            style = self.get_component_rich_style(f"pinned--{e.kind}")
            out.append(f"{e.stamp.strip() or '-':>6} {e.text}", style)
        return out

    def get_content_height(self, container, viewport, width: int) -> int:
        return min(len(self.entries), SHOWN) + (1 if len(self.entries) > SHOWN else 0)
