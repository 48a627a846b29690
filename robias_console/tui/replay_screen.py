"""The replay mode: a recording in the same panels, with the player's keys; nothing is sent.

The screen has its own map, status and message log, so what a replay says never mixes with
the live session's log; ``escape`` goes back to the live mode (when there is one).
"""

from __future__ import annotations

from textual.binding import Binding

from robias_console.tui.console_screen import (
    QUIT_BINDINGS,
    SPEED_BINDINGS,
    VIEW_BINDINGS,
    ConsoleScreen,
)
from robias_console.tui.driver import speed_label
from robias_console.tui.messages import record_messages
from robias_console.tui.replay import ReplayPlayer
from robias_console.tui.status_panel import ConsoleInfo

STEP = Binding.Group("Step", compact=True)
SEEK = Binding.Group("Seek 10s", compact=True)
ENDS = Binding.Group("Start/End", compact=True)


class ReplayScreen(ConsoleScreen):
    """Plays :attr:`player` (set by :meth:`load`) in the panels."""

    mode_name = "replay"

    BINDINGS = [
        Binding("space", "pause", "Play/Pause"),
        Binding("comma", "step(-1)", "Step back", group=STEP),
        Binding("full_stop", "step(1)", "Step", group=STEP),
        Binding("left_square_bracket", "seek_by(-10)", "Seek back", group=SEEK),
        Binding("right_square_bracket", "seek_by(10)", "Seek", group=SEEK),
        Binding("home", "seek_to(0)", "Start", group=ENDS),
        Binding("end", "seek_to(-1)", "End", group=ENDS),
        *SPEED_BINDINGS,
        *VIEW_BINDINGS,
        Binding("o", "open", "Open"),
        Binding("escape", "leave_replay", "Leave replay", key_display="esc"),
        *QUIT_BINDINGS,
    ]

    def __init__(self, world, waypoints, **sizes):
        super().__init__(world, waypoints, **sizes)
        self.player: ReplayPlayer | None = None

    def load(self, player: ReplayPlayer, world, waypoints, note: str) -> None:
        """Show ``player``'s recording from its start (the log starts afresh)."""
        self.player = player
        self.set_map(world, waypoints)
        self.log_view.clear()
        self.log_view.lines_written.clear()
        self.log_view.add(note, kind="console")
        self.show()

    def info(self) -> ConsoleInfo:
        p, path = self.player, self.app.record_path
        return ConsoleInfo(mode="replay", speed=p.speed if p else 1.0,
                           paused=p.paused if p else True,
                           recording=str(path) if path else None,
                           replay_end=p.duration if p else None)

    def source_name(self) -> str:
        return "replay " + (self.player.recording.path.name if self.player else "")

    # -- the loop ------------------------------------------------------------------------
    def advance(self) -> None:
        """One timer tick: move on at the player's speed and show where it is."""
        if self.player is None:
            return
        self._log(self.player.advance())
        self.show()

    def _log(self, records: list) -> None:
        for rec in records:
            for text, kind in record_messages(rec):
                self.log_view.add(text, time_s=rec.frame.time, kind=kind)

    def show(self) -> None:
        if self.player is not None:
            self.map.view = self.player.view()
        self.show_status()

    # -- the player's keys -----------------------------------------------------------------
    def action_pause(self, paused: bool | None = None) -> None:
        p = self.player
        if paused is None or paused != p.paused:
            p.toggle_pause()
        self.show_status()

    def action_faster(self) -> None:
        self.notify(f"speed {speed_label(self.player.faster())}", timeout=1.5)
        self.show_status()

    def action_slower(self) -> None:
        self.notify(f"speed {speed_label(self.player.slower())}", timeout=1.5)
        self.show_status()

    def action_speed(self, factor: float | str) -> None:
        self.player.speed = float("inf") if factor == "max" else max(float(factor), 1.0)
        self.show_status()

    def action_step(self, cycles: int = 1) -> None:
        self.player.paused = True
        self._log(self.player.step(int(cycles)))
        self.show()

    def action_seek_by(self, seconds: float) -> None:
        p = self.player
        p.seek(p.cycles[p.position].frame.time + float(seconds))
        self.show()

    def action_seek_to(self, seconds: float) -> None:
        """Go to ``seconds`` into the recording (a negative time: its end)."""
        p = self.player
        p.seek(p.duration if seconds < 0 else float(seconds))
        self.show()

    def action_leave_replay(self) -> None:
        self.app.leave_replay()
