"""The replay mode: a recording in the same panels, with the player's keys; nothing is sent.

The screen has its own map, status and message log, so what a replay says never mixes with
the live session's log; ``escape`` goes back to the live mode (when there is one). The log
shows what had happened by the playhead's time: playing on adds the messages passed, a seek
or a step back writes it again up to the new position.
"""

from __future__ import annotations

import bisect

from textual.binding import Binding

from robias_console.tui.console_screen import (
    QUIT_BINDINGS,
    SPEED_BINDINGS,
    VIEW_BINDINGS,
    ConsoleScreen,
)
from robias_console.tui.door_names import door_names
from robias_console.tui.driver import speed_label
from robias_console.tui.messages import Narrator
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
        self._notes: list[tuple[str, str]] = []
        self._messages: list[tuple[int, float, str, str]] = []  # (cycle index, t, text, kind)
        self._message_cycles: list[int] = []
        self._logged = -1  # the last cycle index whose messages are in the log
        self.door_names: dict = {}

    def load(self, player: ReplayPlayer, world, waypoints, notes: list[tuple[str, str]]) -> None:
        """Show ``player``'s recording from its start; ``notes`` (text, kind) head the log."""
        self.player = player
        self.set_map(world, waypoints)
        self._notes = list(notes)
        self.door_names = door_names(player.recording.interpoints_text)
        narrator = Narrator(door_names=self.door_names)
        self._messages = [(i, rec.frame.time, text, kind)
                          for i, rec in enumerate(player.cycles)
                          for text, kind in narrator.lines(rec)]
        self._message_cycles = [m[0] for m in self._messages]
        self._rewrite_log()
        self.show()

    def _rewrite_log(self) -> None:
        """The log from the start of the recording up to the playhead."""
        log = self.log_view
        log.clear()
        self.pinned.acknowledge()  # what is still to acknowledge comes back with the log
        for text, kind in self._notes:
            log.add(text, kind=kind)
        self._logged = -1
        self._sync_log()

    def _sync_log(self) -> None:
        """Add the messages up to the playhead (or rewrite the log if it went back)."""
        pos = self.player.position if self.player is not None else -1
        if pos < self._logged:
            self._rewrite_log()
            return
        keys = self._message_cycles
        lo, hi = bisect.bisect_right(keys, self._logged), bisect.bisect_right(keys, pos)
        for _i, t, text, kind in self._messages[lo:hi]:
            self.log_view.add(text, time_s=t, kind=kind)
        self._logged = pos

    def info(self) -> ConsoleInfo:
        p, path = self.player, self.app.record_path
        return ConsoleInfo(mode="replay", speed=p.speed if p else 1.0,
                           paused=p.paused if p else True,
                           recording=str(path) if path else None,
                           replay_end=p.duration if p else None, door_names=self.door_names)

    def source_name(self) -> str:
        return "replay " + (self.player.recording.path.name if self.player else "")

    # -- the loop ------------------------------------------------------------------------
    def advance(self) -> None:
        """One timer tick: move on at the player's speed and show where it is."""
        if self.player is None:
            return
        if self.player.advance():
            self.show()
        else:
            self.show_status()

    def show(self) -> None:
        """Show the playhead's cycle: map, status and the log up to it."""
        if self.player is not None:
            self.map.view = self.player.view()
            self._sync_log()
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
        self.player.step(int(cycles))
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
