"""The footer: the keys active right now (read from Textual's bindings), wrapped to the width.

There is no list of keys here: the footer asks its screen for ``active_bindings`` (the
focused widget's, the screen's and the app's, as Textual resolves them) whenever the bindings
change, and shows every binding with ``show=True``. Bindings of one :class:`Binding.Group`
are shown together as one entry (``+/- Speed``, ``z/x Zoom``); a ``key_display`` shared by the
members of a group is shown once (the four arrows are ``arrows Pan``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from rich.text import Text
from textual.binding import Binding
from textual.reactive import reactive
from textual.widget import Widget

KeyHelp = tuple[tuple[str, str], ...]


def layout_keys(keys: KeyHelp, width: int) -> list[list[tuple[str, str]]]:
    """Split ``(key, label)`` pairs into lines of at most ``width`` cells (one pair never splits).

    >>> layout_keys((("g", "GoTo"), ("r", "Resume"), ("q", "Quit")), 16)
    [[('g', 'GoTo'), ('r', 'Resume')], [('q', 'Quit')]]
    """
    lines: list[list[tuple[str, str]]] = [[]]
    used = 0
    for key, label in keys:
        w = len(key) + 1 + len(label)
        need = w if not lines[-1] else w + 1
        if lines[-1] and used + need > width:
            lines.append([])
            used, need = 0, w
        lines[-1].append((key, label))
        used += need
    return lines if lines[0] else []


def footer_keys(bindings: Iterable[Binding], display: Callable[[Binding], str]) -> KeyHelp:
    """The ``(key, label)`` pairs of the shown ``bindings``, grouped by :attr:`Binding.group`.

    Members of a group join their key displays with ``/`` (each display once) under the
    group's description; so do the keys of one action (``R,shift+r``); any other binding is
    its own entry.

    >>> g = Binding.Group("Zoom")
    >>> bs = [Binding("z", "zoom_in", "in", group=g), Binding("x", "zoom_out", "out", group=g),
    ...       Binding("q", "quit", "Quit"), Binding("t", "secret", "Secret", show=False)]
    >>> footer_keys(bs, lambda b: b.key)
    (('z/x', 'Zoom'), ('q', 'Quit'))
    """
    entries: list[tuple[list[str], str]] = []
    index: dict[object, int] = {}  # a group, or the action of a binding without one
    for b in bindings:
        if not b.show or b.system:
            continue
        key, name = display(b), b.group if b.group is not None else b.action
        if name in index:
            keys = entries[index[name]][0]
            if key not in keys:
                keys.append(key)
            continue
        index[name] = len(entries)
        entries.append(([key], b.group.description if b.group is not None else b.description))
    return tuple(("/".join(keys), label) for keys, label in entries)


class KeyFooter(Widget):
    """Shows the active bindings of its screen as ``key label`` pairs; grows to as many lines
    as it needs. :attr:`keys` holds what is shown (for tests and the legend)."""

    COMPONENT_CLASSES = {"key-footer--key", "key-footer--label"}

    keys: reactive[KeyHelp] = reactive((), layout=True)

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, self._bindings_changed)
        self.call_after_refresh(self.update_keys)

    def on_unmount(self) -> None:
        self.screen.bindings_updated_signal.unsubscribe(self)

    def _bindings_changed(self, screen) -> None:
        if screen is self.screen:
            self.update_keys()

    def update_keys(self) -> None:
        """Read the screen's active bindings again (the screen's own first, then the focused
        widget's, then the app's)."""
        screen = self.screen
        active = list(screen.active_bindings.values())
        order = {id(screen): 0, id(self.app): 2}
        active.sort(key=lambda a: order.get(id(a.node), 1))
        keys = footer_keys((a.binding for a in active), self.app.get_key_display)
        if keys != self.keys:
            self.keys = keys

    def render(self) -> Text:
        key_style = self.get_component_rich_style("key-footer--key")
        label_style = self.get_component_rich_style("key-footer--label")
        out = Text(no_wrap=True, overflow="crop")
        for i, line in enumerate(layout_keys(self.keys, max(self.size.width, 10))):
            if i:
                out.append("\n")
            for j, (key, label) in enumerate(line):
                if j:
                    out.append(" ")
                out.append(key, key_style)
                out.append(" ")
                out.append(label, label_style)
        return out

    def get_content_height(self, container, viewport, width: int) -> int:
        return max(1, len(layout_keys(self.keys, max(width, 10))))
