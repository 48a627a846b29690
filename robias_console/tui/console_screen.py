"""What the live and the replay screen share: the panels and the keys that only move the view.

Layout: the map panel and the message log on the left, the status panel on the right, the
command line (``:``) and the key footer at the bottom. Each mode (live, replay) is a subclass
with its own bindings; the widgets are made in ``__init__`` so that the app can hand them a
view before the screen is mounted. The bindings are built from the pieces below so that a key
means the same in both modes.
"""

from __future__ import annotations

from pathlib import Path

from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen

from core.interpoints import Waypoints
from core.robot import CLEARANCE_RADIUS, REACH_RADIUS
from core.world import World
from robias_console.tui.command_line import CommandLine
from robias_console.tui.dialogs import PathPrompt
from robias_console.tui.key_footer import KeyFooter
from robias_console.tui.map_panel import ZOOM_STEP, MapPanel
from robias_console.tui.message_log import MessageLog
from robias_console.tui.overlays import LAYERS
from robias_console.tui.pinned import PinnedMessages
from robias_console.tui.status_panel import ConsoleInfo, StatusPanel
from robias_console.tui.typeahead import Typeahead

SPEED = Binding.Group("Speed", compact=True)
ZOOM = Binding.Group("Zoom", compact=True)

SPEED_BINDINGS = [
    Binding("plus,equals_sign", "faster", "Faster", key_display="+", group=SPEED),
    Binding("minus", "slower", "Slower", group=SPEED),
]
VIEW_BINDINGS = [
    Binding("z", "zoom_in", "Zoom in", group=ZOOM),
    Binding("x", "zoom_out", "Zoom out", group=ZOOM),
    Binding("f", "follow", "Follow"),
    Binding("m", "braille", "Braille"),
]
LAYER = Binding.Group("Layers")
LAYER_BINDINGS = [Binding(str(i), f"layer({name!r})", f"{name} on/off", key_display="1-6",
                          group=LAYER, show=False) for i, name in enumerate(LAYERS, 1)]
QUIT_BINDINGS = [
    *LAYER_BINDINGS,
    Binding("a", "acknowledge", "Acknowledge"),
    Binding("l", "routine", "All messages on/off", show=False),
    Binding("colon", "command_line", "Command"),
    Binding("question_mark,f1", "legend", "Legend", key_display="?"),
    Binding("q", "quit_console", "Quit"),
]

TEXT_ACTIONS = {"goto", "open", "command_line"}
"""Actions whose key opens a text field (the GoTo and file dialogs, the command line)."""


class ConsoleScreen(Screen):
    """The panels, and the actions that change only what is seen (zoom, follow, Braille,
    command line, quit). Subclasses add the mode's bindings and actions."""

    mode_name = ""

    def __init__(self, world: World, waypoints: Waypoints, *,
                 reach_radius: float = REACH_RADIUS, clearance_radius: float = CLEARANCE_RADIUS,
                 sonar_box: tuple[float, float, float] = (1.7, 1.7, 1.7)):
        super().__init__()
        self.map = MapPanel(world, waypoints, reach_radius=reach_radius,
                            clearance_radius=clearance_radius, sonar_box=sonar_box, id="map")
        self.pinned = PinnedMessages(id="pinned")
        self.log_view = MessageLog(id="log")
        self.status = StatusPanel(id="status")
        self.typeahead = Typeahead()  # keys typed before a dialog or the command line opened
        self.cmdline = CommandLine(self.typeahead, id="cmdline")
        self.footer = KeyFooter(id="footer")

    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            with Vertical(id="left"):
                yield self.map
                yield self.pinned
                yield self.log_view
            with Vertical(id="right"):
                yield self.status
        yield self.cmdline
        yield self.footer

    def on_mount(self) -> None:
        self.log_view.border_title = "messages"
        self.pinned.border_title = "to acknowledge (a)"
        self.status.border_title = "status"
        self.map.focus()
        self.show_status()

    def on_key(self, event: events.Key) -> None:
        """A key that opens a text field starts holding the keys behind it, here, as it
        passes on its way to its binding: they are the field's, however fast they came."""
        if self.typeahead.hold(event):
            return
        bindings = self._bindings.key_to_bindings.get(event.key, ())
        if any(b.action in TEXT_ACTIONS for b in bindings):
            self.typeahead.start()

    def on_screen_resume(self) -> None:
        self.typeahead.take()  # a dialog closed without taking them: they were for it

    def on_resize(self, event=None) -> None:
        self.set_class(self.app.size.width < 100, "-narrow")

    # -- what the panels show ------------------------------------------------------------
    def info(self) -> ConsoleInfo:
        """The console's own state for the status panel (speed, pause, recording)."""
        raise NotImplementedError

    def source_name(self) -> str:
        """What the map's border names as the source: ``live`` or the recording's name."""
        return self.mode_name

    def show_status(self) -> None:
        self.status.view = self.map.view
        self.status.info = self.info()
        title = f"map ({self.source_name()}, {self.map.scale_label()}" + (
            ", follow)" if self.map.follow else ")")
        if self.map.border_title != title:  # setting it repaints the whole map
            self.map.border_title = title

    def set_map(self, world: World, waypoints: Waypoints) -> None:
        m = self.map
        m.world = world
        m.set_waypoints(waypoints)

    # -- view actions ----------------------------------------------------------------------
    def action_follow(self) -> None:
        self.map.follow = not self.map.follow
        self.show_status()

    def action_zoom_in(self) -> None:
        self.map.zoom(1 / ZOOM_STEP)
        self.show_status()

    def action_zoom_out(self) -> None:
        self.map.zoom(ZOOM_STEP)
        self.show_status()

    def action_zoom_fit(self) -> None:
        self.map.fit()
        self.show_status()

    def action_braille(self) -> None:
        self.map.braille = not self.map.braille

    def action_layer(self, name: str, on: bool | None = None) -> None:
        """Show, hide or (``on=None``) switch one map layer (see ``overlays.LAYERS``)."""
        if name not in LAYERS:
            self.log_view.add(f"no map layer `{name}`; layers: {', '.join(LAYERS)}",
                              kind="error")
            return
        self.map.toggle_layer(name, on)
        self.show_status()

    # -- messages ------------------------------------------------------------------------
    def on_message_log_important(self, message: MessageLog.Important) -> None:
        self.pinned.pin(message.entry)
        self.refresh_bindings()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """``a`` is offered only while there is something to acknowledge."""
        if action == "acknowledge":
            return bool(self.pinned.entries)
        return True

    def action_acknowledge(self) -> None:
        """The errors and visitor messages kept above the log have been read."""
        self.pinned.acknowledge()
        self.refresh_bindings()

    def action_routine(self) -> None:
        """Show or leave out the routine messages (localization fixes) in the log."""
        self.log_view.show_routine = not self.log_view.show_routine

    def action_legend(self) -> None:
        """What every character of the map means, and every key of this screen."""
        from robias_console.tui.legend import LegendScreen, legend_keys

        keys = legend_keys((a.binding for a in self.active_bindings.values()),
                           self.app.get_key_display)
        self.app.push_screen(LegendScreen(keys))

    def action_help(self) -> None:
        from robias_console.tui.command_parser import HELP

        self.log_view.add(HELP, kind="console")

    # -- the command line ------------------------------------------------------------------
    def action_command_line(self) -> None:
        self.typeahead.start()
        self.cmdline.add_class("-open")
        self.cmdline.focus()

    def on_command_line_closed(self, message: CommandLine.Closed) -> None:
        self.cmdline.remove_class("-open")
        self.map.focus()

    def on_command_line_command(self, message: CommandLine.Command) -> None:
        self.on_command_line_closed(CommandLine.Closed())
        if message.error is not None:
            self.log_view.add(f":{message.text}: {message.error}", kind="error")
            return
        self.app.execute(message.command)

    def action_open(self, path: str | None = None) -> None:
        """Replay a recording; with no path a dialog asks for one."""
        if path is not None:
            self.app.open_replay(Path(path))
            return

        def chosen(path: str | None) -> None:
            if path:
                self.app.open_replay(Path(path))
        self.typeahead.start()
        self.app.push_screen(PathPrompt("Open a recording (.mcap) to replay",
                                        typeahead=self.typeahead), chosen)

    def action_quit_console(self) -> None:
        self.app.quit_console()
