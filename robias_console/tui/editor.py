"""The waypoint editor: ``interpoints.txt`` with live diagnostics, a mini-map and atomic save.

Every change is parsed at once with :func:`core.interpoints.parse_interpoints` against the
world (a few milliseconds for the IAS file): the text area marks the lines, the list below it
names each problem (Enter jumps to it), the hint line explains the selected one, and the
mini-map shows the points and edges as they are now. ``ctrl+s`` saves atomically; a text
with errors is never written over the file the robot uses: after a question it goes to a draft
beside it (``interpoints.txt.draft``, :func:`draft_path`), which the editor reopens next time
while it is newer than the file. ``ctrl+l`` asks the app to load the text into the navigator,
which it does only when the navigator is idle.

When the console started on a waypoint file with errors there is no navigator yet: the editor
is then ``required`` (it cannot be left) until a valid save lets the app start the session.
"""

from __future__ import annotations

from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.reactive import reactive
from textual.screen import Screen
from textual.widgets import OptionList, Static, TextArea
from textual.widgets.option_list import Option

from core.diagnostics import Diagnostic
from core.interpoints import Waypoints, parse_interpoints
from core.world import World
from robias_console.tui.atomic import (
    ExternalChangeError,
    atomic_write_text,
    changed_on_disk,
    read_text_stamped,
)
from robias_console.tui.dialogs import ConfirmPrompt, PathPrompt
from robias_console.tui.editor_area import InterpointsArea
from robias_console.tui.key_footer import KeyFooter
from robias_console.tui.minimap import MiniMap


def draft_path(path: Path) -> Path:
    """Where a text with errors is saved instead of ``path``.

    >>> draft_path(Path("maps/ias/interpoints.txt")).as_posix()
    'maps/ias/interpoints.txt.draft'
    """
    return path.with_name(path.name + ".draft")


def _newer_draft(path: Path) -> Path | None:
    """The draft beside ``path`` if there is one at least as new as ``path`` itself."""
    draft = draft_path(path)
    try:
        d = draft.stat().st_mtime_ns
    except OSError:
        return None
    try:
        return draft if d >= path.stat().st_mtime_ns else None
    except OSError:
        return draft


def hint_text(d: Diagnostic) -> Text:
    """The selected problem in words: where, what, and how to fix it.

    >>> from core.diagnostics import Severity
    >>> d = Diagnostic(Severity.ERROR, 35, 8, 10, "E205", "expected a point number, got `3x`",
    ...                "write `EDGE A B` with whole point numbers")
    >>> print(hint_text(d).plain)
    Error on line 35, column 8: expected a point number, got `3x`.
    To fix it: write `EDGE A B` with whole point numbers (E205)
    """
    t = Text(f"{'Error' if d.is_error else 'Warning'} on line {d.line}, column {d.col}: ",
             style="bold red" if d.is_error else "yellow")
    t.append(d.message.rstrip(".") + ".")
    if d.hint:
        t.append("\nTo fix it: ", style="bold")
        t.append(d.hint, style="italic")
    t.append(f" ({d.code})", style="dim")
    return t


def diagnostic_label(d: Diagnostic) -> Text:
    """One line of the problem list: ``12:5 E203 message``."""
    t = Text(f"{d.line}:{d.col} ", style="dim")
    t.append(d.code, style="bold red" if d.is_error else "yellow")
    t.append(f" {d.message}")
    return t


class EditorScreen(Screen):
    """Edits one ``interpoints.txt``; stays installed so that unsaved text survives leaving it."""

    BINDINGS = [
        Binding("ctrl+s", "save", "Save", key_display="ctrl+s", priority=True),
        Binding("ctrl+l", "load", "Load", key_display="ctrl+l", priority=True),
        Binding("f8", "next_problem", "Next problem", priority=True),
        Binding("tab", "app.focus_next", "Problems"),
        Binding("ctrl+r", "revert", "Revert", key_display="ctrl+r", priority=True),
        Binding("ctrl+f", "find", "Find", key_display="ctrl+f", priority=True),
        Binding("f3", "find_again", "Find next", show=False),
        Binding("ctrl+g", "goto_line", "Go to line", key_display="ctrl+g", priority=True),
        Binding("escape", "leave", "Leave", key_display="esc"),
    ]

    modified: reactive[bool] = reactive(False)
    waypoints: reactive[Waypoints] = reactive(Waypoints, always_update=True)

    class LoadRequest(Message):
        """Asks the app to load ``waypoints`` (parsed from ``text``) into the navigator."""

        def __init__(self, text: str, waypoints: Waypoints):
            super().__init__()
            self.text = text
            self.waypoints = waypoints

    class Saved(Message):
        """The file was written (``draft`` when it had errors)."""

        def __init__(self, path: Path, draft: bool):
            super().__init__()
            self.path = path
            self.draft = draft

    def __init__(self, path: Path, world: World, *, name: str | None = None,
                 required: bool = False):
        super().__init__(name=name)
        self.path = Path(path)
        self.world = world
        self.required = required
        self._needle = ""  # the text ctrl+f looks for
        try:
            text, self.stamp = read_text_stamped(self.path)
        except FileNotFoundError:
            text, self.stamp = "", None
        self._saved_text = text
        self.draft: Path | None = _newer_draft(self.path)
        if self.draft is not None:  # go on where the last (broken) save left off
            try:
                text, _ = read_text_stamped(self.draft)
            except (OSError, ValueError):
                self.draft = None
        self._initial = text
        self.set_reactive(EditorScreen.modified, text != self._saved_text)
        self.set_reactive(EditorScreen.waypoints, parse_interpoints(text, world))

    def compose(self) -> ComposeResult:
        with Horizontal(id="editor-body"):
            with Vertical(id="editor-main"):
                yield Static("", id="editor-title")
                yield InterpointsArea(self._initial, id="editor-text")
                yield OptionList(id="editor-problems")
                yield Static("", id="editor-hint")
            with Vertical(id="editor-side"):
                yield MiniMap(self.world, id="editor-minimap")
                yield Static("", id="editor-summary")
        yield KeyFooter(id="editor-footer")

    def on_mount(self) -> None:
        self._show(self.waypoints)
        self.query_one(InterpointsArea).focus()
        if self.draft is not None:
            self.notify(f"Editing the draft {self.draft.name} (newer than {self.path.name}); "
                        "ctrl+r goes back to the file.", timeout=8)

    def on_screen_resume(self) -> None:
        """Coming back to the editor: pick up a change made on disk meanwhile, or warn."""
        if not changed_on_disk(self.path, self.stamp):
            return
        if self.modified:
            self.notify(f"{self.path.name} was changed on disk; ctrl+r takes that version, "
                        "ctrl+s asks before overwriting it", severity="warning")
        else:
            self.reload_from_disk()
            self.notify(f"{self.path.name} was changed on disk: reloaded")

    # -- live diagnostics --------------------------------------------------------------------
    @property
    def text(self) -> str:
        return self.query_one(InterpointsArea).text

    def on_text_area_changed(self, event: TextArea.Changed) -> None:
        text = event.text_area.text
        self.modified = text != self._saved_text
        self.waypoints = parse_interpoints(text, self.world)

    def watch_waypoints(self, waypoints: Waypoints) -> None:
        if self.is_mounted:
            self._show(waypoints)

    def watch_modified(self) -> None:
        if self.is_mounted:
            self._show_title()

    def _show_title(self) -> None:
        mark = " [modified]" if self.modified else ""
        shown = f"{self.path.parent.name}/{self.path.name}"  # the map folder and the file
        title = Text(f"{shown}{mark}", style="bold")
        if self.required:
            title.append("  navigation refused until this file is valid: fix it, ctrl+s",
                         style="bold reverse")
        self.query_one("#editor-title", Static).update(title)

    def _show(self, waypoints: Waypoints) -> None:
        diags = waypoints.diagnostics
        self.query_one(InterpointsArea).set_diagnostics(diags)
        problems = self.query_one("#editor-problems", OptionList)
        highlighted = problems.highlighted
        problems.clear_options()
        problems.add_options([Option(diagnostic_label(d), id=str(i)) for i, d in enumerate(diags)])
        if diags:
            problems.highlighted = min(highlighted or 0, len(diags) - 1)
        self.query_one(MiniMap).waypoints = waypoints
        n_err, n_warn = len(waypoints.errors), len(waypoints.warnings)
        summary = Text()
        summary.append(f"{len(waypoints.points)} points, {len(waypoints.edges)} edges\n")
        summary.append(f"{n_err} errors", style="bold red" if n_err else "green")
        summary.append(f", {n_warn} warnings", style="yellow" if n_warn else "")
        self.query_one("#editor-summary", Static).update(summary)
        self._show_hint()
        self._show_title()

    def _selected(self) -> Diagnostic | None:
        diags = self.waypoints.diagnostics
        i = self.query_one("#editor-problems", OptionList).highlighted
        if i is None or not diags:
            return None
        return diags[min(i, len(diags) - 1)]

    def _show_hint(self) -> None:
        d = self._selected()
        hint = self.query_one("#editor-hint", Static)
        if d is None:
            hint.update(Text("no problems", style="green"))
        else:
            hint.update(hint_text(d))

    def on_option_list_option_highlighted(self, event: OptionList.OptionHighlighted) -> None:
        self._show_hint()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.jump_to(int(event.option.id or 0))

    def jump_to(self, index: int) -> None:
        """Put the cursor on diagnostic ``index``'s span and focus the text."""
        diags = self.waypoints.diagnostics
        if not diags:
            return
        d = diags[index % len(diags)]
        self.query_one("#editor-problems", OptionList).highlighted = index % len(diags)
        area = self.query_one(InterpointsArea)
        area.move_cursor((d.line - 1, max(d.col - 1, 0)), center=True)
        area.focus()

    def action_next_problem(self) -> None:
        diags = self.waypoints.diagnostics
        if not diags:
            self.notify("No problems in the file.")
            return
        row = self.query_one(InterpointsArea).cursor_location[0] + 1
        after = [i for i, d in enumerate(diags) if d.line > row]
        self.jump_to(after[0] if after else 0)

    # -- finding -----------------------------------------------------------------------------
    def action_find(self) -> None:
        """Ask for a text and select its next occurrence (F3 finds it again)."""
        def found(text: str | None) -> None:
            if text:
                self._needle = text
                self.action_find_again()
        self.app.push_screen(PathPrompt("Find (Enter: next occurrence, F3: again)",
                                        value=self._needle,
                                        placeholder="text to find"), found)

    def action_find_again(self) -> None:
        area = self.query_one(InterpointsArea)
        needle = self._needle
        if not needle:
            self.action_find()
        elif area.find_next(needle):
            area.focus()
        else:
            self.notify(f"`{needle}` is not in the text.", markup=False)

    def action_goto_line(self) -> None:
        """Ask for a line number and put the cursor at its start."""
        area = self.query_one(InterpointsArea)

        def chosen(text: str | None) -> None:
            if not text:
                return
            try:
                line = int(text)
            except ValueError:
                self.notify(f"`{text}` is not a line number", severity="warning", markup=False)
                return
            line = min(max(line, 1), area.document.line_count)
            area.move_cursor((line - 1, 0), center=True)
            area.focus()
        self.app.push_screen(PathPrompt(f"Go to line (1..{area.document.line_count})",
                                        placeholder="line number"), chosen)

    # -- saving and loading ------------------------------------------------------------------
    def action_save(self) -> None:
        text = self.text
        n_err = len(self.waypoints.errors)
        if n_err:
            def answer(yes: bool | None) -> None:
                if yes:
                    self._save(text, draft=True)
            self.app.push_screen(ConfirmPrompt(
                f"The text has {n_err} error(s). Save it as a draft "
                f"({draft_path(self.path).name})? {self.path.name} stays as it is and "
                "nothing is loaded."), answer)
        else:
            self._save(text, draft=False)

    def _save(self, text: str, draft: bool, force: bool = False) -> None:
        if draft:  # never over the file the robot uses
            target = draft_path(self.path)
            try:
                atomic_write_text(target, text, None, force=True)
            except OSError as exc:
                self.notify(f"Draft not saved: {exc}", severity="error")
                return
            self.draft = target
            self.notify(f"Saved the draft {target.name}; {self.path.name} is unchanged")
            self.post_message(self.Saved(target, True))
            return
        try:
            self.stamp = atomic_write_text(self.path, text, self.stamp, force=force)
        except ExternalChangeError as exc:
            def answer(yes: bool | None) -> None:
                if yes:
                    self._save(text, draft, force=True)
            self.app.push_screen(ConfirmPrompt(f"{exc}. Overwrite it?"), answer)
            return
        except OSError as exc:
            self.notify(f"Not saved: {exc}", severity="error")
            return
        self._saved_text = text
        self.modified = self.text != text
        self._drop_draft()
        self.notify(f"Saved {self.path.name}")
        self.post_message(self.Saved(self.path, False))

    def _drop_draft(self) -> None:
        """The file is good now: an older draft beside it would only mislead."""
        draft, self.draft = draft_path(self.path), None
        try:
            draft.unlink()
        except FileNotFoundError:
            pass
        except OSError as exc:
            self.notify(f"Cannot remove the old draft {draft.name}: {exc}", severity="warning")

    def action_load(self) -> None:
        if not self.waypoints.ok:
            self.notify(f"Not loaded: {len(self.waypoints.errors)} error(s) in the file.",
                        severity="error")
            return
        self.post_message(self.LoadRequest(self.text, self.waypoints))

    def action_revert(self) -> None:
        def answer(yes: bool | None) -> None:
            if yes:
                self.reload_from_disk()
        if self.modified or changed_on_disk(self.path, self.stamp):
            self.app.push_screen(ConfirmPrompt("Replace the text by the file on disk?"), answer)
        else:
            self.notify("The text is the file on disk.")

    def reload_from_disk(self) -> None:
        try:
            text, self.stamp = read_text_stamped(self.path)
        except OSError as exc:
            self.notify(f"Cannot read {self.path}: {exc}", severity="error")
            return
        self._saved_text = text
        self.query_one(InterpointsArea).load_text(text)
        self.modified = False
        self.waypoints = parse_interpoints(text, self.world)

    def action_leave(self) -> None:
        if self.required:
            self.notify(f"There is no navigator until {self.path.name} is valid: fix the "
                        "errors and save (ctrl+s), or quit (ctrl+q).", severity="warning")
            return
        if not self.modified:
            self.dismiss()
            return

        def answer(yes: bool | None) -> None:
            if yes:
                self.dismiss()
        self.app.push_screen(ConfirmPrompt(
            "Unsaved changes. Leave the editor? (they stay here until you save or quit)"), answer)
