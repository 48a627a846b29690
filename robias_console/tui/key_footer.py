"""The footer: every key of the current mode with what it does, wrapped to the width."""

from __future__ import annotations

from rich.text import Text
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


class KeyFooter(Widget):
    """Shows ``keys`` (reactive) as ``key label`` pairs; grows to as many lines as it needs."""

    COMPONENT_CLASSES = {"key-footer--key", "key-footer--label"}

    keys: reactive[KeyHelp] = reactive((), layout=True)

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
