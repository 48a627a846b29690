"""The command line, opened with ``:``: parses what is typed and posts it up to the app."""

from __future__ import annotations

from textual.binding import Binding
from textual.message import Message
from textual.widgets import Input

from robias_console.tui.command_parser import CommandError, ConsoleCommand, parse_command
from robias_console.tui.dialogs import TypeaheadInput
from robias_console.tui.typeahead import Typeahead


class CommandLine(TypeaheadInput):
    """An :class:`~textual.widgets.Input` that posts :class:`CommandLine.Command` on Enter.

    Escape (or Enter on an empty line) posts :class:`CommandLine.Closed`; the screen hides it.
    When it gets the focus it first types what ``typeahead`` held (the keys typed after ``:``
    before the line was open).
    """

    BINDINGS = [Binding("escape", "close", "Close", show=False)]

    class Command(Message):
        """A command line was entered: ``command`` when it parsed, else ``error``."""

        def __init__(self, text: str, command: ConsoleCommand | None, error: str | None):
            super().__init__()
            self.text = text
            self.command = command
            self.error = error

    class Closed(Message):
        """The command line wants to be hidden."""

    def __init__(self, typeahead: Typeahead | None = None, id: str | None = None):
        super().__init__(placeholder=":command (help for the list)", id=id,
                         sources=(typeahead,))
        self.history: list[str] = []

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        text = event.value.strip()
        self.value = ""
        if not text:
            self.post_message(self.Closed())
            return
        self.history.append(text)
        try:
            cmd, err = parse_command(text), None
        except CommandError as e:
            cmd, err = None, str(e)
        self.post_message(self.Command(text, cmd, err))

    def action_close(self) -> None:
        self.value = ""
        self.post_message(self.Closed())
