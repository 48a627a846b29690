"""The live mode: the embedded session on the map, and the operator's commands to it.

Every operator command is an action of this screen (``action_goto``, ``action_door``, ...):
the keys run them with no argument (a dialog asks, or the cursor says where), the command line
runs the same actions with the arguments typed. The session queues each command and applies
it at the next cycle boundary, so a run stays deterministic.
"""

from __future__ import annotations

import dataclasses
import math

from textual.binding import Binding

from core.events import NavState
from robias_console.tui.console_screen import (
    QUIT_BINDINGS,
    SPEED_BINDINGS,
    VIEW_BINDINGS,
    ConsoleScreen,
)
from robias_console.tui.dialogs import ResumePrompt, StationPrompt
from robias_console.tui.door_names import door_names
from robias_console.tui.driver import speed_label
from robias_console.tui.messages import Narrator, command_text
from robias_console.tui.status_panel import ConsoleInfo
from robias_console.tui.view import ViewBuilder

OBSTACLE_HALF = 0.25  # m: the box dropped at the cursor is 0.5 m square
DOOR_PICK_M = 3.0     # m: the door nearest the cursor within this distance is switched


class LiveScreen(ConsoleScreen):
    """The console on the embedded session (``app.session``, paced by ``app.driver``)."""

    mode_name = "live"

    BINDINGS = [
        Binding("g", "goto", "GoTo"),
        Binding("r", "resume", "Resume"),
        Binding("s", "stop", "Stop"),
        Binding("space", "pause", "Run/Pause"),
        *SPEED_BINDINGS,
        *VIEW_BINDINGS,
        Binding("d", "door", "Door"),
        Binding("b", "obstacle", "Obstacle"),
        Binding("R,shift+r", "record", "Record", key_display="R"),
        Binding("e", "edit", "Edit"),
        Binding("o", "open", "Replay"),
        *QUIT_BINDINGS,
    ]

    def __init__(self, session, **sizes):
        super().__init__(session.world, session.waypoints, **sizes)
        self.session = session
        self.builder = ViewBuilder(_start_pose(session))
        self.door_names = door_names(session.meta.interpoints_text)
        self.narrator = Narrator(echo_commands=False,  # the screen notes commands as given
                                 door_names=self.door_names)
        self.map.view = self.builder.view
        self._later: list[tuple[float, str, str]] = []  # note_at lines waiting for absorb

    def on_mount(self) -> None:
        super().on_mount()
        self.log_view.add(
            "Waiting for the target station to be specified. Press g (GoTo) or q (quit).",
            time_s=0.0, kind="console")

    def name_doors(self, interpoints_text: str) -> None:
        """Take the doors' names from (new) waypoint file text."""
        self.door_names = door_names(interpoints_text)
        self.narrator.door_names = self.door_names

    @property
    def driver(self):
        return self.app.driver

    def info(self) -> ConsoleInfo:
        d, path = self.driver, self.app.record_path
        return ConsoleInfo(mode="live", speed=d.speed, paused=d.paused,
                           recording=str(path) if path else None, door_names=self.door_names)

    def note(self, text: str, kind: str = "console") -> None:
        """A console line in the log, stamped with the session's time."""
        self.log_view.add(text, time_s=self.session.time, kind=kind)

    def note_at(self, text: str, time_s: float, kind: str = "console") -> None:
        """A line about what happened at ``time_s`` while the cycles of this tick run (the
        tour guide's answers): written by :meth:`absorb` after the lines of the cycles up to
        ``time_s``, so that the log keeps the order things happened in."""
        self._later.append((time_s, text, kind))

    # -- the loop ------------------------------------------------------------------------
    def absorb(self, records: list) -> None:
        """Fold the records of the cycles just run into the view and the log."""
        for rec in records:
            self.builder.update(rec)
            for text, kind in self.narrator.lines(rec):
                self.log_view.add(text, time_s=rec.frame.time, kind=kind)
            o = rec.output.outcome
            if o is not None and not o.ok and self.app.nav_state() == NavState.WAIT_RESUME.value:
                self.log_view.add("Press r to resume (continue or abort), or g for a new target.",
                                  time_s=rec.frame.time, kind="console")
            self._write_later(rec.frame.time)
        self._write_later(math.inf)
        if records:
            self.map.view = self.builder.view
        self.show_status()

    def _write_later(self, until_s: float) -> None:
        while self._later and self._later[0][0] <= until_s + 1e-9:
            time_s, text, kind = self._later.pop(0)
            self.log_view.add(text, time_s=time_s, kind=kind)

    def show_truth_now(self) -> None:
        """Show an operator's change to the world before the next cycle reports it."""
        s = self.session
        if s.last is None:
            return
        self.builder.update(dataclasses.replace(s.last, truth=s.truth()))
        self.map.view = self.builder.view
        self.show_status()

    # -- GoTo and Resume -------------------------------------------------------------------
    def action_goto(self, station: int | None = None) -> None:
        """GoTo(station); with no station a dialog asks for one."""
        if station is None:
            self.typeahead.start()
            self.app.push_screen(StationPrompt(self.session.waypoints.stations,
                                               typeahead=self.typeahead), self.goto)
        else:
            self.goto(station)

    def goto(self, station: int | None) -> None:
        """GoTo(station) at the next cycle boundary, if ``station`` is one of the graph's."""
        if station is None:
            return
        stations = self.session.waypoints.stations
        if int(station) not in stations:
            self.note(f"GoTo {station}: not a station of the waypoint file (stations: "
                      f"{' '.join(map(str, stations)) or 'none'})", kind="error")
            return
        self.session.goto(int(station))
        self.note(f"GoTo {station}")

    def action_stop(self) -> None:
        """Operator stop: the robot halts and the running GoTo ends with ERROR "stopped by
        operator" (unlike space, which only pauses the simulation)."""
        if not self.app.tour_running:
            self.note("nothing to stop: no navigation is running")
            return
        self.session.stop()
        self.note("Stop: the robot halts, the navigation ends")

    def action_resume(self, proceed: bool | None = None) -> None:
        """Resume(continue) or Resume(abort); with neither a dialog asks. Only while the
        navigator waits for it (after an ERROR)."""
        if self.app.nav_state() != NavState.WAIT_RESUME.value:
            self.note(f"nothing to resume: Resume answers a navigation that stopped on an "
                      f"error (the navigator is {self.app.nav_state().replace('_', ' ')})")
            return
        if proceed is not None:
            self.resume(proceed)
            return
        reason = ""
        o = self.map.view.outcome
        if o is not None and not o.ok:
            reason = f"last: {o.reason.value} - {o.message}"
        self.app.push_screen(ResumePrompt(reason), self.resume)

    def resume(self, proceed: bool | None) -> None:
        if proceed is None:
            return
        self.session.resume(bool(proceed))
        self.note(command_text("resume", {"proceed": bool(proceed)}))

    # -- pace ------------------------------------------------------------------------------
    def action_pause(self, paused: bool | None = None) -> None:
        """Pause (``True``), run (``False``) or switch (``None``) the simulation."""
        if paused is None or paused != self.driver.paused:
            self.driver.toggle_pause()
        self.show_status()

    def action_faster(self) -> None:
        self._speed_changed(self.driver.faster())

    def action_slower(self) -> None:
        self._speed_changed(self.driver.slower())

    def action_speed(self, factor: float | str) -> None:
        """Set the speed factor (at least 1; ``"max"`` as fast as the machine goes)."""
        self.driver.speed = math.inf if factor == "max" else max(float(factor), 1.0)
        self.show_status()

    def _speed_changed(self, speed: float) -> None:
        self.notify(f"speed {speed_label(speed)}", timeout=1.5)
        self.show_status()

    def action_step(self, cycles: int = 1) -> None:
        """Pause, then run ``cycles`` cycles at once."""
        self.driver.paused = True
        self.app.run_cycles(max(int(cycles), 0))

    # -- doors and obstacles -------------------------------------------------------------
    def _door_near(self, at: tuple[float, float]):
        best, best_d = None, DOOR_PICK_M
        for centre, _box in self.map.style.door_boxes(self.map.world, self.map.waypoints):
            d = math.hypot(centre[0] - at[0], centre[1] - at[1])
            if d <= best_d:
                best, best_d = centre, d
        return best

    def _simulated_world(self, what: str) -> bool:
        """False (with a note) when the session drives a robot: its world is real."""
        if self.session.world_sim is None:
            self.note(f"{what}: the robot's world is real, not simulated")
            return False
        return True

    def action_door(self, open_: bool | None = None,
                    at: tuple[float, float] | None = None) -> None:
        """Open or close (``None``: switch) the door at ``at`` or nearest the cursor."""
        if not self._simulated_world("doors"):
            return
        centre = self._door_near(at if at is not None else self.map.cursor)
        if centre is None:
            self.note(f"no door within {DOOR_PICK_M:.0f} m of the cursor; pan to one")
            return
        if open_ is None:
            from robias_console.tui.overlays import _door_state
            state = _door_state(self.map.view.doors, centre)
            open_ = not (state if state is not None else True)
        self.session.set_door(centre, bool(open_))
        self.note(command_text("door", {"x": centre[0], "y": centre[1], "open": bool(open_)},
                               self.door_names))

    def action_obstacle(self, at: tuple[float, float] | None = None,
                        remove: bool | None = None) -> None:
        """Drop a 0.5 m box at ``at`` (default: the cursor), or remove the obstacle there.
        ``remove=None`` removes when there is one under the point, else drops one."""
        if not self._simulated_world("obstacles"):
            return
        x, y = at if at is not None else self.map.cursor
        hit = next((ob for ob in self.map.view.obstacles if ob.contains(x, y)), None)
        if remove is None:
            remove = hit is not None
        if remove and hit is None:
            self.note("no obstacle at the cursor")
            return
        robot = self.map.view.truth or self.map.view.estimate
        if not remove and robot is not None and \
                math.hypot(robot.x - x, robot.y - y) < OBSTACLE_HALF * 1.5 + 0.3:
            self.note("the cursor is on the robot: pan away (arrows) to drop a box")
            return
        s = self.session  # queued and recorded, applied at the next cycle boundary
        if remove:
            oid = hit.id
            s.remove_obstacle(oid)
            self.note(f"obstacle {oid} removed")
            return
        box = (x - OBSTACLE_HALF, y - OBSTACLE_HALF, x + OBSTACLE_HALF, y + OBSTACLE_HALF)
        s.add_obstacle(box=box, name="operator")
        self.note(command_text("obstacle", {"box": box}))
        self.show_truth_now()

    # -- recording, replay, editor -------------------------------------------------------
    def action_record(self, on: bool | None = None) -> None:
        """Start (``True``), stop (``False``) or switch (``None``) the recording."""
        self.app.record(on)

    def action_edit(self) -> None:
        self.app.open_editor()


def _start_pose(session):
    """The true start pose (without a simulator the estimate comes with the first cycle)."""
    truth = session.truth()
    return truth.pose if truth is not None else None
