"""Small modal questions: which station, continue or abort, yes or no, which file."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label


class StationPrompt(ModalScreen[int | None]):
    """Asks for a station number (GoTo); dismisses with the number or ``None``."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, stations: list[int]):
        super().__init__()
        self.stations = stations

    def compose(self) -> ComposeResult:
        listed = " ".join(str(s) for s in self.stations) or "none"
        with Vertical(classes="dialog"):
            yield Label("GoTo station (Enter to go, Escape to cancel)")
            yield Label(f"stations: {listed}", classes="dialog-hint")
            yield Input(placeholder="station number", type="integer", id="station")
            yield Label("", id="station-error", classes="dialog-error")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        try:
            station = int(event.value)
        except ValueError:
            self.query_one("#station-error", Label).update("write a whole number")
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


class PathPrompt(ModalScreen[str | None]):
    """Asks for a file path; dismisses with the text or ``None``."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, value: str = ""):
        super().__init__()
        self.title_text = title
        self.value = value

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.title_text)
            yield Input(value=self.value, placeholder="path/to/recording.mcap", id="path")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.dismiss(event.value.strip() or None)

    def action_cancel(self) -> None:
        self.dismiss(None)
