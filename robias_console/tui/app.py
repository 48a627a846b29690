"""The RobIAS operator console: a Textual app around the embedded session (or a recording).

Layout: the map panel and the message log on the left, the status panel on the right, the
command line (``:``) and the key footer at the bottom. A 10 Hz timer on the app's own event
loop advances the session by as many 100 ms cycles as the speed factor asks for (single
threaded, so operator commands land at cycle boundaries and runs stay deterministic) and
hands the newest view to the panels, so the map is redrawn at most ten times a second.

In replay the same panels show a recording; nothing is sent anywhere.
"""

from __future__ import annotations

import dataclasses
import gc
import math
import time
from collections.abc import Callable
from datetime import datetime
from pathlib import Path

from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.reactive import reactive

from core.events import NavState
from core.frames import SONAR_RING
from core.interpoints import Waypoints, parse_interpoints
from core.localgrid import GridConfig
from core.robot import CLEARANCE_RADIUS, REACH_RADIUS
from core.world import World, parse_world
from robias_console.arcos.errors import RobotLost
from robias_console.paths import interpoints_file
from robias_console.record import CycleRecord
from robias_console.tui.command_line import CommandLine
from robias_console.tui.command_parser import HELP, ConsoleCommand
from robias_console.tui.dialogs import ConfirmPrompt, PathPrompt, ResumePrompt, StationPrompt
from robias_console.tui.driver import SimDriver, speed_label
from robias_console.tui.editor import EditorScreen
from robias_console.tui.key_footer import KeyFooter
from robias_console.tui.map_panel import ZOOM_STEP, MapPanel
from robias_console.tui.message_log import MessageLog
from robias_console.tui.replay import ReplayPlayer
from robias_console.tui.status_panel import ConsoleInfo, StatusPanel
from robias_console.tui.view import RobotView, ViewBuilder

TICK_S = 0.1
OBSTACLE_HALF = 0.25  # m: the box dropped at the cursor is 0.5 m square
DOOR_PICK_M = 3.0     # m: the door nearest the cursor within this distance is switched

LIVE_KEYS = (("g", "GoTo"), ("r", "Resume"), ("space", "Run/Pause"), ("+/-", "Speed"),
             ("arrows", "Pan"), ("z/x", "Zoom"), ("f", "Follow"), ("m", "Braille"),
             ("d", "Door"), ("b", "Obstacle"), ("R", "Record"), ("e", "Edit"),
             ("o", "Replay"), (":", "Command"), ("q", "Quit"))
REPLAY_KEYS = ((
    "space", "Play/Pause"), (",/.", "Step"), ("[/]", "Seek 10s"), ("home/end", "Start/End"),
    ("+/-", "Speed"), ("arrows", "Pan"), ("z/x", "Zoom"), ("f", "Follow"), ("m", "Braille"),
    ("o", "Open"), (":", "Command"), ("esc", "Leave replay"), ("q", "Quit"))

IDLE_STATES = {NavState.READY.value, NavState.DONE.value}
_CONSOLE_ACTIONS = {"goto", "resume", "pause", "faster", "slower", "follow", "zoom", "braille",
                    "door", "obstacle", "record", "edit", "open", "command_line",
                    "quit_console", "step", "seek_by", "seek_to", "leave_replay"}


def default_recording_path(now: datetime | None = None) -> Path:
    """``robias-YYYYmmdd-HHMMSS.mcap`` in the working folder."""
    now = now or datetime.now()
    return Path(f"robias-{now:%Y%m%d-%H%M%S}.mcap")


class ConsoleApp(App[None]):
    """The operator console.

    Parameters
    ----------
    session : robias_console.session.Session | None
        The embedded session; ``None`` for a replay-only console.
    record_path : Path, optional
        Start recording to this file at once.
    replay_path : Path, optional
        Open this recording at once.
    clock : callable
        Wall clock for pacing (tests may pass their own).
    start_paused : bool
        Do not run the simulation until ``space``.
    """

    CSS_PATH = "console.tcss"
    TITLE = "RobIAS console"
    ENABLE_COMMAND_PALETTE = False

    BINDINGS = [
        Binding("g", "goto", "GoTo"),
        Binding("r", "resume", "Resume"),
        Binding("space", "pause", "Run/Pause"),
        Binding("plus,equals_sign", "faster", "Faster"),
        Binding("minus", "slower", "Slower"),
        Binding("f", "follow", "Follow"),
        Binding("z", f"zoom({1 / ZOOM_STEP})", "Zoom in"),
        Binding("x", f"zoom({ZOOM_STEP})", "Zoom out"),
        Binding("m", "braille", "Braille"),
        Binding("d", "door", "Door"),
        Binding("b", "obstacle", "Obstacle"),
        Binding("R,shift+r", "record", "Record"),
        Binding("e", "edit", "Edit"),
        Binding("o", "open", "Replay"),
        Binding("colon", "command_line", "Command"),
        Binding("q", "quit_console", "Quit"),
        Binding("full_stop", "step(1)", "Step", show=False),
        Binding("comma", "step(-1)", "Step back", show=False),
        Binding("right_square_bracket", "seek_by(10)", "Seek", show=False),
        Binding("left_square_bracket", "seek_by(-10)", "Seek back", show=False),
        Binding("home", "seek_to(0)", "Start", show=False),
        Binding("end", "seek_to(-1)", "End", show=False),
        Binding("escape", "leave_replay", "Leave replay", show=False),
    ]

    mode: reactive[str] = reactive("live")

    def __init__(self, session=None, *, record_path: Path | None = None,
                 replay_path: Path | None = None, clock: Callable[[], float] = time.perf_counter,
                 start_paused: bool = False, tick_s: float = TICK_S):
        super().__init__()
        if session is None and replay_path is None:
            raise ValueError("ConsoleApp needs a session or a recording to replay")
        self.session = session
        self.clock = clock
        self.tick_s = tick_s
        self.driver = SimDriver(session, clock=clock) if session is not None else None
        if self.driver is not None:
            self.driver.paused = start_paused
        self.builder = ViewBuilder(self._start_pose())
        self.player: ReplayPlayer | None = None
        self.recorder = None
        self.record_path: Path | None = None
        self._initial_record = record_path
        self._initial_replay = replay_path
        self._live_paused = False
        if session is not None:
            self.world, self.waypoints = session.world, session.waypoints
        else:
            self.world, self.waypoints = parse_world("width 1000\nheight 1000"), Waypoints()
        self.cycles_run = 0

    def _start_pose(self):
        if self.session is None:
            return None
        try:
            return self.session.sim.truth().pose
        except Exception:  # a simulator without truth: the estimate comes with the first cycle
            return None

    # -- layout --------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        cfg = getattr(self.session, "config", None)
        # the main screen's widgets, kept so that they can be reached from any screen
        self._map = MapPanel(self.world, self.waypoints,
                             reach_radius=getattr(cfg, "reach_radius", REACH_RADIUS),
                             clearance_radius=getattr(cfg, "clearance_radius", CLEARANCE_RADIUS),
                             sonar_box=_sonar_box(), id="map")
        self._log = MessageLog(id="log")
        self._status = StatusPanel(id="status")
        self._cmdline = CommandLine(id="cmdline")
        self._footer = KeyFooter(id="footer")
        with Horizontal(id="main"):
            with Vertical(id="left"):
                yield self._map
                yield self._log
            with Vertical(id="right"):
                yield self._status
        yield self._cmdline
        yield self._footer

    @property
    def map(self) -> MapPanel:
        return self._map

    @property
    def log_view(self) -> MessageLog:
        return self._log

    def on_mount(self) -> None:
        self.theme = "ansi-dark"
        self.map.border_title = "map"
        self.log_view.border_title = "messages"
        self._status.border_title = "status"
        self._footer.keys = LIVE_KEYS
        self.map.focus()
        self.on_resize()
        if self.session is not None:
            self.map.view = self.builder.view
            self.log_view.add(
                "Waiting for the target station to be specified. Press g (GoTo) or q (quit).",
                time_s=0.0, kind="console")
        if self._initial_record is not None:
            self.start_recording(Path(self._initial_record))
        if self._initial_replay is not None:
            self.open_replay(Path(self._initial_replay))
        self._refresh_status()
        # What exists now (map, graph, physics space, widgets) lives as long as the app: keep
        # it out of the garbage collector's full passes, which otherwise stall a frame by
        # tens of milliseconds. (Not under tests, which start many apps in one process.)
        if not self.is_headless:
            gc.collect()
            gc.freeze()
        self.set_interval(self.tick_s, self.tick, name="session")

    def on_resize(self, event=None) -> None:
        self.screen.set_class(self.size.width < 100, "-narrow")

    # -- the loop ------------------------------------------------------------------------
    def tick(self) -> None:
        """One timer tick: run the cycles due (live) or move the replay on, then show."""
        if self.mode == "replay" and self.player is not None:
            for rec in self.player.advance():
                self._log_record(rec)
            self._show_replay()
            return
        if self.driver is None:
            return
        try:
            records = self.driver.advance(budget_s=0.06)
        except RobotLost as exc:  # a driven robot's link dropped: nothing more can run
            self.driver.paused = True
            self.log_view.add(f"ERROR: {exc}; the robot was stopped", kind="error")
            records = []
        self._absorb(records)

    def run_cycles(self, n: int) -> list:
        """Run ``n`` cycles now (whatever the speed or pause) and show the result."""
        records = [self.driver.step_once() for _ in range(n)] if self.driver else []
        self._absorb(records)
        return records

    def _absorb(self, records: list) -> None:
        for rec in records:
            self.builder.update(rec)
            self._log_record(rec)
        self.cycles_run += len(records)
        if records:
            self.map.view = self.builder.view
        self._refresh_status()

    def _log_record(self, rec: CycleRecord) -> None:
        log, t = self.log_view, rec.frame.time
        if rec.commands:
            from robias_console.recording.foxglove import args_text

            for c in rec.commands:
                log.add(f"{c.source}: {c.kind} {args_text(c.args)}", time_s=t, kind="console")
        for e in rec.output.events:
            if e.kind == "state":
                continue  # the status panel shows the state; its changes are for recordings
            kind = "fix" if e.kind.startswith("fix") or e.kind == "localized" else "event"
            log.add(e.text, time_s=t, kind=kind)
        o = rec.output.outcome
        if o is not None:
            log.add(f'"{o.message}" ({o.result.value}, {o.reason.value}, station {o.station})',
                    time_s=t, kind="visitor" if o.ok else "error")
            if not o.ok and self.mode == "live" and self.session is not None \
                    and self._state() == NavState.WAIT_RESUME.value:
                log.add("Press r to resume (continue or abort), or g for a new target.",
                        time_s=t, kind="console")

    def _state(self) -> str:
        if self.session is None:
            return ""
        st = self.session.navigator.state
        return str(getattr(st, "value", st))

    def _info(self) -> ConsoleInfo:
        if self.mode == "replay" and self.player is not None:
            return ConsoleInfo(mode="replay", speed=self.player.speed, paused=self.player.paused,
                               recording=str(self.record_path) if self.record_path else None,
                               replay_end=self.player.duration)
        d = self.driver
        return ConsoleInfo(mode="live", speed=d.speed if d else 1.0,
                           paused=d.paused if d else True,
                           recording=str(self.record_path) if self.record_path else None)

    def _refresh_status(self) -> None:
        status = self._status
        status.view = self.map.view
        status.info = self._info()
        mode = "replay " + str(self.player.recording.path.name) if (
            self.mode == "replay" and self.player) else "live"
        self.map.border_title = f"map ({mode}, {self.map.scale_label()}" + (
            ", follow)" if self.map.follow else ")")

    def _show_replay(self) -> None:
        assert self.player is not None
        self.map.view = self.player.view()
        self._refresh_status()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The console's keys act only on the main screen (not under a dialog or the editor)."""
        if action in _CONSOLE_ACTIONS and self.screen_stack and \
                self.screen is not self.screen_stack[0]:
            return False
        return True

    # -- state questions -----------------------------------------------------------------
    @property
    def tour_running(self) -> bool:
        """A GoTo or Resume has not ended (including waiting for Resume)."""
        return self.session is not None and self._state() not in IDLE_STATES

    @property
    def editor(self) -> EditorScreen | None:
        if self.is_screen_installed("editor"):
            return self.get_screen("editor")  # type: ignore[return-value]
        return None

    def _live_only(self, what: str) -> bool:
        if self.mode == "replay":
            self.notify(f"{what}: this is a replay, nothing is sent to a robot.",
                        severity="warning")
            return False
        if self.session is None:
            self.notify(f"{what}: no robot or simulator in this console.", severity="warning")
            return False
        return True

    # -- operator commands ---------------------------------------------------------------
    def action_goto(self) -> None:
        if not self._live_only("GoTo"):
            return
        self.push_screen(StationPrompt(self.waypoints.stations), self.goto)

    def goto(self, station: int | None) -> None:
        """Send GoTo(station) at the next cycle boundary."""
        if station is None or not self._live_only("GoTo"):
            return
        self.session.goto(int(station))
        self.log_view.add(f"GoTo {station}", time_s=self.session.time, kind="console")

    def action_resume(self) -> None:
        if not self._live_only("Resume"):
            return
        reason = ""
        o = self.map.view.outcome
        if o is not None and not o.ok:
            reason = f"last: {o.reason.value} - {o.message}"
        self.push_screen(ResumePrompt(reason), self.resume)

    def resume(self, proceed: bool | None) -> None:
        """Send Resume(continue) or Resume(abort) at the next cycle boundary."""
        if proceed is None or not self._live_only("Resume"):
            return
        self.session.resume(bool(proceed))
        self.log_view.add(f"Resume {'continue' if proceed else 'abort'}",
                          time_s=self.session.time, kind="console")

    def action_pause(self) -> None:
        if self.mode == "replay" and self.player is not None:
            self.player.toggle_pause()
        elif self.driver is not None:
            self.driver.toggle_pause()
        self._refresh_status()

    def action_faster(self) -> None:
        self._change_speed(faster=True)

    def action_slower(self) -> None:
        self._change_speed(faster=False)

    def _change_speed(self, faster: bool) -> None:
        src = self.player if self.mode == "replay" else self.driver
        if src is not None:
            (src.faster if faster else src.slower)()
            self.notify(f"speed {speed_label(src.speed)}", timeout=1.5)
        self._refresh_status()

    def set_speed(self, factor: float) -> None:
        src = self.player if self.mode == "replay" else self.driver
        if src is not None:
            src.speed = factor if factor >= 1 else 1.0
        self._refresh_status()

    def action_follow(self) -> None:
        self.map.follow = not self.map.follow
        self._refresh_status()

    def action_zoom(self, factor: float) -> None:
        self.map.zoom(float(factor))
        self._refresh_status()

    def action_braille(self) -> None:
        self.map.braille = not self.map.braille

    def _door_near(self, at: tuple[float, float]):
        best, best_d = None, DOOR_PICK_M
        for centre, _box in self.map.style.door_boxes(self.world, self.waypoints):
            d = math.hypot(centre[0] - at[0], centre[1] - at[1])
            if d <= best_d:
                best, best_d = centre, d
        return best

    def action_door(self) -> None:
        self.door(None, None)

    def _simulated_only(self, what: str) -> bool:
        if self.session.world_sim is None:
            self.notify(f"{what}: the robot's world is real, not simulated.",
                        severity="warning")
            return False
        return True

    def door(self, open_: bool | None, at: tuple[float, float] | None) -> None:
        """Open or close (``None``: switch) the door at ``at`` or nearest the cursor."""
        if not self._live_only("Door") or not self._simulated_only("Door"):
            return
        centre = self._door_near(at if at is not None else self.map.cursor)
        if centre is None:
            self.log_view.add(f"no door within {DOOR_PICK_M:.0f} m of the cursor; pan to one",
                              kind="console")
            return
        if open_ is None:
            from robias_console.tui.overlays import _door_state
            state = _door_state(self.map.view.doors, centre)
            open_ = not (state if state is not None else True)
        self.session.set_door(centre, bool(open_))
        self.log_view.add(f"door at {centre[0] * 1000:.0f} {centre[1] * 1000:.0f} "
                          f"{'opened' if open_ else 'closed'}", time_s=self.session.time,
                          kind="console")

    def action_obstacle(self) -> None:
        self.obstacle(None, remove=None)

    def obstacle(self, at: tuple[float, float] | None, remove: bool | None) -> None:
        """Drop a 0.5 m box at ``at`` (default: the cursor), or remove the obstacle there.
        ``remove=None`` removes when there is one under the point, else drops one."""
        if not self._live_only("Obstacle") or not self._simulated_only("Obstacle"):
            return
        x, y = at if at is not None else self.map.cursor
        hit = None
        for ob in self.map.view.obstacles:
            if ob.contains(x, y):
                hit = ob
                break
        s = self.session
        if remove is None:
            remove = hit is not None
        if remove and hit is None:
            self.log_view.add("no obstacle at the cursor", kind="console")
            return
        robot = self.map.view.truth or self.map.view.estimate
        if not remove and robot is not None and \
                math.hypot(robot.x - x, robot.y - y) < OBSTACLE_HALF * 1.5 + 0.3:
            self.log_view.add("the cursor is on the robot: pan away (arrows) to drop a box",
                              kind="console")
            return
        # queued and recorded by the session, applied at the next cycle boundary
        if remove:
            oid = hit.id
            s.remove_obstacle(oid)
            self.log_view.add(f"obstacle {oid} removed", time_s=s.time, kind="console")
            return
        s.add_obstacle(box=(x - OBSTACLE_HALF, y - OBSTACLE_HALF, x + OBSTACLE_HALF,
                                 y + OBSTACLE_HALF), name="operator")
        self.log_view.add(f"box dropped at {x * 1000:.0f} {y * 1000:.0f}", time_s=s.time,
                          kind="console")
        self._show_truth_now()

    def _show_truth_now(self) -> None:
        """Show an operator's change to the world before the next cycle reports it."""
        if self.session is None or self.mode != "live" or self.session.last is None:
            return
        rec = dataclasses.replace(self.session.last, truth=self.session.sim.truth())
        self.builder.update(rec)
        self.map.view = self.builder.view
        self._refresh_status()

    # -- recording -----------------------------------------------------------------------
    def action_record(self) -> None:
        self.record(None)

    def record(self, on: bool | None, path: Path | None = None) -> None:
        """Start (``True``), stop (``False``) or switch (``None``) the recording."""
        if on is None:
            on = self.recorder is None
        if on and self.recorder is None:
            if not self._live_only("Record"):
                return
            self.start_recording(path or default_recording_path())
        elif not on and self.recorder is not None:
            self.stop_recording()

    def start_recording(self, path: Path) -> None:
        from robias_console.recording.writer import Recorder

        s = self.session
        try:
            rec = Recorder(path, s.meta, world=s.world)
        except OSError as exc:
            self.log_view.add(f"cannot record to {path}: {exc}", kind="error")
            return
        self.recorder = rec
        self.record_path = Path(path)
        s.add_listener(rec.write)
        note = "" if s.cycle == 0 else f" from cycle {s.cycle} (not checkable from the start)"
        self.log_view.add(f"recording to {path}{note}", time_s=s.time, kind="console")
        self._refresh_status()

    def stop_recording(self) -> None:
        rec, path = self.recorder, self.record_path
        if rec is None:
            return
        self.session.remove_listener(rec.write)
        rec.close(list(self.session.outcomes))
        self.recorder, self.record_path = None, None
        self.log_view.add(f"recording saved: {path} ({rec.cycles} cycles)",
                          time_s=self.session.time, kind="console")
        self._refresh_status()

    # -- replay --------------------------------------------------------------------------
    def action_open(self) -> None:
        def chosen(path: str | None) -> None:
            if path:
                self.open_replay(Path(path))
        self.push_screen(PathPrompt("Open a recording (.mcap) to replay"), chosen)

    def open_replay(self, path: Path) -> bool:
        """Read ``path`` and show it in the panels; the live simulation is paused meanwhile."""
        from robias_console.recording.reader import RecordingError, read_recording

        try:
            recording = read_recording(Path(path))
            player = ReplayPlayer(recording, clock=self.clock)
        except (RecordingError, OSError, ValueError) as exc:
            self.log_view.add(f"cannot replay {path}: {exc}", kind="error")
            self.notify(f"cannot replay {path}", severity="error")
            return False
        if not recording.complete:
            self.log_view.add(f"{path}: incomplete recording ({recording.problem}); "
                              "playing what it holds", kind="warning")
        world = parse_world(recording.world_text)
        waypoints = parse_interpoints(recording.interpoints_text, world)
        if self.driver is not None and self.mode == "live":
            self._live_paused = self.driver.paused
            self.driver.paused = True
        self.player = player
        self.mode = "replay"
        self._set_map(world, waypoints)
        self.log_view.add(f"replay {path}: {len(player)} cycles, {player.duration:.1f} s, "
                          f"scenario {recording.scenario_name or '-'}, seed {recording.seed}",
                          kind="console")
        self._show_replay()
        return True

    def _set_map(self, world: World, waypoints: Waypoints) -> None:
        m = self.map
        m.world, m.waypoints = world, waypoints
        m.set_waypoints(waypoints)
        self.world, self.waypoints = world, waypoints

    def watch_mode(self, mode: str) -> None:
        if self.is_mounted:
            self._footer.keys = REPLAY_KEYS if mode == "replay" else LIVE_KEYS

    def action_leave_replay(self) -> None:
        if self.mode != "replay":
            return
        if self.session is None:
            self.notify("replay only: q quits")
            return
        self.mode = "live"
        self.player = None
        self._set_map(self.session.world, self.session.waypoints)
        if self.driver is not None:
            self.driver.paused = self._live_paused
        self.map.view = self.builder.view
        self.log_view.add("back to the live session", kind="console")
        self._refresh_status()

    def action_step(self, n: int) -> None:
        if self.mode == "replay" and self.player is not None:
            self.player.paused = True
            for rec in self.player.step(int(n)):
                self._log_record(rec)
            self._show_replay()

    def action_seek_by(self, seconds: float) -> None:
        if self.mode == "replay" and self.player is not None:
            p = self.player
            p.seek(p.cycles[p.position].frame.time + float(seconds))
            self._show_replay()

    def action_seek_to(self, seconds: float) -> None:
        if self.mode == "replay" and self.player is not None:
            p = self.player
            p.seek(p.duration if seconds < 0 else float(seconds))
            self._show_replay()

    # -- editor --------------------------------------------------------------------------
    def action_edit(self) -> None:
        if self.session is None:
            self.notify("the editor edits the live map; there is none in a replay-only console")
            return
        if not self.is_screen_installed("editor"):
            path = interpoints_file(Path(self.session.map_dir))
            try:
                screen = EditorScreen(path, self.session.world)
            except (OSError, ValueError) as exc:  # unreadable: say so, keep the console
                self._warn(f"cannot edit {path}: {getattr(exc, 'strerror', None) or exc}")
                return
            self.install_screen(screen, "editor")
        self.push_screen("editor")

    def on_editor_screen_load_request(self, message: EditorScreen.LoadRequest) -> None:
        ok, why = self.load_waypoints(message.text, message.waypoints)
        (self.notify if ok else self._warn)(why)

    def on_editor_screen_saved(self, message: EditorScreen.Saved) -> None:
        what = "draft with errors, not loadable" if message.draft else "ctrl+l loads it"
        self.log_view.add(f"saved {message.path.name} ({what})", kind="console",
                          time_s=self.session.time if self.session else None)

    def _warn(self, text: str) -> None:
        self.notify(text, severity="warning")

    def load_waypoints(self, text: str, waypoints: Waypoints) -> tuple[bool, str]:
        """Load new waypoints into the navigator if it is idle; returns (done, why)."""
        if self.session is None:
            return False, "no navigator"
        if not waypoints.ok:
            return False, f"not loaded: {len(waypoints.errors)} error(s)"
        if self.tour_running:
            return False, "not loaded: the navigator is busy (wait until it is ready)"
        s = self.session
        try:
            s.reload_waypoints(waypoints, text)  # recorded as a `waypoints` command
        except ValueError as exc:
            return False, f"not loaded: {exc}"
        if self.mode == "live":
            self._set_map(s.world, waypoints)
        self.log_view.add(f"waypoints loaded: {len(waypoints.points)} points, "
                          f"{len(waypoints.edges)} edges", time_s=s.time, kind="console")
        return True, "waypoints loaded into the navigator"

    # -- command line --------------------------------------------------------------------
    def action_command_line(self) -> None:
        cl = self._cmdline
        cl.add_class("-open")
        cl.focus()

    def on_command_line_closed(self, message: CommandLine.Closed) -> None:
        cl = self._cmdline
        cl.remove_class("-open")
        self.map.focus()

    def on_command_line_command(self, message: CommandLine.Command) -> None:
        self.on_command_line_closed(CommandLine.Closed())
        if message.error is not None:
            self.log_view.add(f":{message.text}: {message.error}", kind="error")
            return
        self.execute(message.command)

    def execute(self, cmd: ConsoleCommand) -> None:
        """Carry out a parsed command-line command."""
        a, n = cmd.args, cmd.name
        if n == "goto":
            self.goto(a["station"])
        elif n == "resume":
            self.resume(a["proceed"])
        elif n in ("pause", "run", "toggle"):
            src = self.player if self.mode == "replay" else self.driver
            if src is not None:
                want = {"pause": True, "run": False}.get(n, not src.paused)
                if src.paused != want:
                    self.action_pause()
        elif n == "speed":
            if "step" in a:
                (self.action_faster if a["step"] > 0 else self.action_slower)()
            else:
                self.set_speed(a["factor"])
        elif n == "door":
            self.door(a["open"], a.get("at"))
        elif n == "obstacle":
            self.obstacle(a.get("at"), remove=False)
        elif n == "remove":
            self.obstacle(a.get("at"), remove=True)
        elif n == "record":
            self.record(a["on"])
        elif n == "open":
            self.open_replay(Path(a["path"]))
        elif n == "seek":
            if self.mode == "replay" and self.player is not None:
                self.player.seek(a["time"])
                self._show_replay()
            else:
                self.log_view.add("seek works in a replay", kind="error")
        elif n == "step":
            if self.mode == "replay":
                self.action_step(a["cycles"])
            elif self.driver is not None:
                self.driver.paused = True
                self.run_cycles(max(a["cycles"], 0))
        elif n == "zoom":
            if a["how"] == "fit":
                self.map.fit()
            else:
                self.action_zoom(1 / ZOOM_STEP if a["how"] == "in" else ZOOM_STEP)
        elif n == "follow":
            self.action_follow()
        elif n == "braille":
            self.action_braille()
        elif n == "edit":
            self.action_edit()
        elif n == "quit":
            self.action_quit_console()
        elif n == "help":
            self.log_view.add(HELP, kind="console")

    # -- quitting ------------------------------------------------------------------------
    def action_quit_console(self) -> None:
        reasons = []
        if self.tour_running and self.mode == "live":
            reasons.append("a tour is running")
        ed = self.editor
        if ed is not None and ed.modified:
            reasons.append(f"{ed.path.name} has unsaved changes")
        if not reasons:
            self.exit()
            return

        def answer(yes: bool | None) -> None:
            if yes:
                self.exit()
        self.push_screen(ConfirmPrompt(" and ".join(reasons).capitalize() + ". Quit anyway?"),
                         answer)

    def on_unmount(self) -> None:
        if self.recorder is not None:
            self.stop_recording()


def _sonar_box() -> tuple[float, float, float]:
    """The sonar box drawn around the robot: readings shorter than the grid's ``sonar_box_m``
    from the sonar ring are used (front, back, half width in m)."""
    r = GridConfig().sonar_box_m + SONAR_RING
    return (r, r, r)


__all__ = ["ConsoleApp", "RobotView", "default_recording_path"]
