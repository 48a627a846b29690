"""The legend (``?`` or ``F1``): every character the map can draw, and every key of the screen.

The characters come from :data:`robias_console.tui.overlays.LEGEND`, the keys from the
bindings active on the screen the legend was opened from (:func:`legend_keys`), so neither is
a second list to keep up to date.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from rich.table import Table
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Label, Static

from robias_console.tui.overlays import LEGEND


def legend_keys(bindings: Iterable[Binding],
                display: Callable[[Binding], str]) -> tuple[tuple[str, str], ...]:
    """``(key, what it does)`` for every binding (shown in the footer or not), one line per
    action; keys of one action are joined with ``/``.

    >>> bs = [Binding("1", "layer('laser')", "laser on/off", key_display="1-6",
    ...               group=Binding.Group("Layers")),
    ...       Binding("R", "record", "Record"), Binding("shift+r", "record", "Record")]
    >>> legend_keys(bs, lambda b: b.key_display or b.key)
    (('1', 'laser on/off'), ('R/shift+r', 'Record'))
    """
    order: list[str] = []
    keys: dict[str, list[str]] = {}
    labels: dict[str, str] = {}
    for b in bindings:
        if b.system or not b.description:
            continue
        shown = display(b if b.group is None else b.with_key(b.key, None))
        if b.action not in keys:
            order.append(b.action)
            keys[b.action], labels[b.action] = [], b.description
        if shown not in keys[b.action]:
            keys[b.action].append(shown)
    return tuple(("/".join(keys[a]), labels[a]) for a in order)


def legend_table(keys: tuple[tuple[str, str], ...]) -> Table:
    """The map's characters, then the keys, as one two-column table."""
    table = Table.grid(padding=(0, 2))
    table.add_column(no_wrap=True, style="bold")
    table.add_column()
    table.add_row("Map", "", style="reverse")
    for glyph, meaning in LEGEND:
        table.add_row(glyph, meaning)
    table.add_row("", "")
    table.add_row("Keys", "", style="reverse")
    for key, label in keys:
        table.add_row(key, label)
    return table


class LegendScreen(ModalScreen[None]):
    """Shows :func:`legend_table`; any of Escape, ``?``, ``F1`` or ``q`` closes it."""

    BINDINGS = [Binding("escape,question_mark,f1,q", "close", "Close")]

    def __init__(self, keys: tuple[tuple[str, str], ...]):
        super().__init__()
        self.keys = keys

    def compose(self) -> ComposeResult:
        with VerticalScroll(classes="dialog legend"):
            yield Label("Legend (Escape closes)")
            yield Static(legend_table(self.keys), id="legend-table")

    def action_close(self) -> None:
        self.dismiss(None)
