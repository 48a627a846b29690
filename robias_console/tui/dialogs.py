"""Small modal questions: which station, continue or abort, yes or no, which file.

The questions that take text (station, file) take the keys typed before they were open too:
the key that opens one hands it the opener's :class:`~robias_console.tui.typeahead.Typeahead`,
and the dialog holds what reaches it before its field has the focus; the field then plays both,
in order (:class:`TypeaheadInput`).
"""

from __future__ import annotations

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label

from robias_console.tui.typeahead import Typeahead, play_keys


class TypeaheadInput(Input):
    """An :class:`~textual.widgets.Input` that, when it gets the focus, first types the keys
    held by its ``sources`` (oldest source first)."""

    def __init__(self, *args, sources: tuple[Typeahead | None, ...] = (), **kwargs):
        super().__init__(*args, **kwargs)
        self.sources = sources

    async def on_focus(self, event: events.Focus) -> None:
        keys = [k for src in self.sources if src is not None for k in src.take()]
        if keys:
            await play_keys(self, keys)


class TextPrompt(ModalScreen):
    """A dialog with one text field: holds the keys that reach it before the field is
    focused (they are the typeahead of a fast typist)."""

    def __init__(self, typeahead: Typeahead | None = None):
        super().__init__()
        self.opener_keys = typeahead
        self.early_keys = Typeahead()
        self.early_keys.start()

    def field(self, *args, **kwargs) -> TypeaheadInput:
        return TypeaheadInput(*args, sources=(self.opener_keys, self.early_keys), **kwargs)

    def on_key(self, event: events.Key) -> None:
        self.early_keys.hold(event)


class StationPrompt(TextPrompt):
    """Asks for a station number (GoTo); dismisses with the number or ``None``."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, stations: list[int], typeahead: Typeahead | None = None):
        super().__init__(typeahead)
        self.stations = stations

    def compose(self) -> ComposeResult:
        listed = " ".join(str(s) for s in self.stations) or "none"
        with Vertical(classes="dialog"):
            yield Label("GoTo station (Enter to go, Escape to cancel)")
            yield Label(f"stations: {listed}", classes="dialog-hint")
            yield self.field(placeholder="station number", type="integer", id="station")
            yield Label("", id="station-error", classes="dialog-error")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        error = self.query_one("#station-error", Label)
        try:
            station = int(event.value)
        except ValueError:
            error.update("write a whole number")
            return
        if station not in self.stations:
            error.update(f"{station} is not a station of the waypoint file")
            return
        self.dismiss(station)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ResumePrompt(ModalScreen[bool | None]):
    """Asks whether to continue or abort the interrupted navigation (Resume)."""

    BINDINGS = [
        Binding("c,y,1", "answer(True)", "Continue"),
        Binding("a,n,0", "answer(False)", "Abort"),
        Binding("escape", "answer(None)", "Cancel"),
    ]

    def __init__(self, reason: str = ""):
        super().__init__()
        self.reason = reason

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label("Resume: c continue, a abort, Escape cancel")
            if self.reason:
                yield Label(self.reason, classes="dialog-hint")

    def action_answer(self, proceed: bool | None) -> None:
        self.dismiss(proceed)


class ConfirmPrompt(ModalScreen[bool]):
    """A yes/no question; ``y`` dismisses with True, ``n`` or Escape with False."""

    BINDINGS = [
        Binding("y", "answer(True)", "Yes"),
        Binding("n,escape", "answer(False)", "No"),
    ]

    def __init__(self, question: str):
        super().__init__()
        self.question = question

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.question)
            yield Label("y yes, n no", classes="dialog-hint")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)


class PathPrompt(TextPrompt):
    """Asks for one line of text (a file path, by default); dismisses with it or ``None``."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, value: str = "", typeahead: Typeahead | None = None,
                 placeholder: str = "path/to/recording.mcap"):
        super().__init__(typeahead)
        self.title_text = title
        self.value = value
        self.placeholder = placeholder

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.title_text)
            yield self.field(value=self.value, placeholder=self.placeholder, id="path")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.dismiss(event.value.strip() or None)

    def action_cancel(self) -> None:
        self.dismiss(None)
