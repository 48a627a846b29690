"""Keys typed faster than a dialog or the command line opens: held, then given to it in order.

Over SSH a burst such as ``g 5 Enter`` or ``: zoom in Enter`` arrives at once. Textual hands
every key of the burst to the widget focused *when the key arrived*: the map, whose bindings
would turn ``z`` into a zoom, while the dialog or the command line that ``g`` or ``:`` opens is
not focused yet. Every key passes the screen before it reaches the app's bindings, in order;
so the screen starts a :class:`Typeahead` as soon as a key that opens a text field passes it,
and holds the keys behind it; the field, once it has the focus, takes them and plays them in
order (:func:`play_keys`) before any key that comes after.
"""

from __future__ import annotations

from textual import events
from textual.dom import DOMNode


class Typeahead:
    """A buffer of ``(key, character)`` pairs, active between :meth:`start` and :meth:`take`.

    >>> t = Typeahead()
    >>> t.hold(events.Key("z", "z"))
    False
    >>> t.start(); t.hold(events.Key("z", "z")), t.take(), t.active
    (True, [('z', 'z')], False)
    """

    def __init__(self) -> None:
        self._keys: list[tuple[str, str | None]] | None = None

    @property
    def active(self) -> bool:
        return self._keys is not None

    def start(self) -> None:
        """Hold keys from now on (until :meth:`take`); keys already held stay."""
        if self._keys is None:
            self._keys = []

    def hold(self, event: events.Key) -> bool:
        """Keep ``event`` when active (and stop it: no binding fires); returns whether it did."""
        if self._keys is None:
            return False
        self._keys.append((event.key, event.character))
        event.stop()
        event.prevent_default()
        return True

    def take(self) -> list[tuple[str, str | None]]:
        """The keys held so far, oldest first; holding ends."""
        keys, self._keys = self._keys or [], None
        return keys


async def play_keys(target: DOMNode, keys: list[tuple[str, str | None]]) -> None:
    """Type ``keys`` into ``target`` now: a printable key goes to its key handler (an
    :class:`~textual.widgets.Input` inserts it), any other runs the first binding for it on
    ``target`` or an ancestor up to its screen (Enter submits, Escape cancels)."""
    for key, char in keys:
        event = events.Key(key, char)
        if event.is_printable and hasattr(target, "_on_key"):
            await target._on_key(event)
            continue
        for node in target.ancestors_with_self:
            bindings = node._bindings.key_to_bindings.get(key)
            if bindings:
                await node.run_action(bindings[0].action)
                break
            if node is target.screen:
                break
