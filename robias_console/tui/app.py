"""The RobIAS operator console: a Textual app around the embedded session (or a recording).

The app has two modes, each a screen with its own bindings, panels and message log:
``live`` (:class:`~robias_console.tui.live_screen.LiveScreen`, the embedded session) and
``replay`` (:class:`~robias_console.tui.replay_screen.ReplayScreen`, a recording; nothing is
sent anywhere). The app owns what both share: the session and its pacing, the recorder, the
editor, quitting. A 10 Hz timer on the app's own event loop advances the session by as many
100 ms cycles as the speed factor asks for (single threaded, so operator commands land at
cycle boundaries and runs stay deterministic) or moves the replay on, and hands the newest
view to the active mode's panels, so the map is redrawn at most ten times a second.

The command line (``:``) runs the same screen actions as the keys, with the arguments typed
(:func:`~robias_console.tui.command_parser.command_action`).

With ``NO_COLOR`` every colour is the terminal's default foreground or background (Textual's
``NoColor`` filter instead of its greys, some of which were black on black); the styles in
``console.tcss`` under ``:nocolor`` tell things apart by border characters, bold and reverse.

A map whose waypoint file has errors starts in a third mode, ``repair``: the editor on that
file and no navigator (navigation is refused) until a valid save starts the session
(:class:`MapRepair`).
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from textual.actions import parse as parse_action
from textual.app import App
from textual.filter import Monochrome, NoColor

from core.events import NavState
from core.frames import SONAR_RING
from core.interpoints import Waypoints, parse_interpoints
from core.localgrid import GridConfig
from core.robot import CLEARANCE_RADIUS, REACH_RADIUS
from core.world import World, parse_world
from robias_console.arcos.errors import RobotLost
from robias_console.paths import interpoints_file
from robias_console.tui.command_parser import ConsoleCommand, command_action
from robias_console.tui.console_screen import ConsoleScreen
from robias_console.tui.dialogs import ConfirmPrompt
from robias_console.tui.driver import SimDriver
from robias_console.tui.editor import EditorScreen
from robias_console.tui.live_screen import LiveScreen
from robias_console.tui.map_panel import MapPanel
from robias_console.tui.message_log import MessageLog
from robias_console.tui.replay import ReplayPlayer
from robias_console.tui.replay_screen import ReplayScreen
from robias_console.tui.view import RobotView

TICK_S = 0.1
IDLE_STATES = {NavState.READY.value, NavState.DONE.value}


def default_recording_path(now: datetime | None = None) -> Path:
    """``robias-YYYYmmdd-HHMMSS.mcap`` in the working folder."""
    now = now or datetime.now()
    return Path(f"robias-{now:%Y%m%d-%H%M%S}.mcap")


@dataclass(frozen=True)
class MapRepair:
    """A map whose waypoint file has errors: where it is, its world, what is wrong, and how to
    start the session once the file is valid (``start`` raises ``SessionError`` when it still
    cannot)."""

    interpoints_path: Path
    world: World
    problem: str
    start: Callable[[], object]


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
    repair : MapRepair, optional
        No session yet: its waypoint file has errors; the console opens the editor on it.
    record_force : bool
        Recordings may replace an existing file (``--force``).
    """

    CSS_PATH = "console.tcss"
    TITLE = "RobIAS console"
    ENABLE_COMMAND_PALETTE = False

    def __init__(self, session=None, *, record_path: Path | None = None,
                 replay_path: Path | None = None, clock: Callable[[], float] = time.perf_counter,
                 start_paused: bool = False, tick_s: float = TICK_S,
                 repair: MapRepair | None = None, record_force: bool = False):
        if session is None and replay_path is None and repair is None:
            raise ValueError("ConsoleApp needs a session, a recording or a map to repair")
        self.DEFAULT_MODE = ("live" if session is not None else  # read by App()
                             "repair" if repair is not None else "replay")
        super().__init__()
        if self.no_color:  # the terminal's own two colours, not greys that may vanish
            self._filters = [NoColor() if isinstance(f, Monochrome) else f
                             for f in self._filters]
        self.session = None
        self.driver: SimDriver | None = None
        self.clock = clock
        self.tick_s = tick_s
        self._start_paused = start_paused
        self.live: LiveScreen | None = None
        self.replay: ReplayScreen | None = None
        self._repair = repair
        self.record_force = record_force
        if session is not None:
            self._use_session(session)
        elif repair is not None:
            self.add_mode("repair", lambda: EditorScreen(repair.interpoints_path, repair.world,
                                                         required=True))
        self.add_mode("replay", self._make_replay)
        self.recorder = None
        self.record_path: Path | None = None
        self._initial_record = record_path
        self._initial_replay = replay_path
        self._live_paused = False
        self.cycles_run = 0

    def _use_session(self, session) -> None:
        self.session = session
        self.driver = SimDriver(session, clock=self.clock)
        self.driver.paused = self._start_paused
        self.add_mode("live", self._make_live)

    def _sizes(self) -> dict:
        cfg = self.session.config if self.session is not None else None
        return dict(reach_radius=cfg.reach_radius if cfg else REACH_RADIUS,
                    clearance_radius=cfg.clearance_radius if cfg else CLEARANCE_RADIUS,
                    sonar_box=_sonar_box())

    def _make_live(self) -> LiveScreen:
        self.live = LiveScreen(self.session, **self._sizes())
        return self.live

    def _make_replay(self) -> ReplayScreen:
        self.replay = ReplayScreen(parse_world("width 1000\nheight 1000"), Waypoints(),
                                   **self._sizes())
        return self.replay

    # -- what is shown now -----------------------------------------------------------------
    @property
    def mode(self) -> str:
        """``"live"`` or ``"replay"``: the active mode."""
        return self.current_mode

    @property
    def base(self) -> ConsoleScreen | None:
        """The active mode's main screen (under any dialog or editor); ``None`` in repair."""
        return {"live": self.live, "replay": self.replay}.get(self.mode)

    @property
    def map(self) -> MapPanel:
        return self.base.map

    @property
    def log_view(self) -> MessageLog:
        return self.base.log_view

    @property
    def player(self) -> ReplayPlayer | None:
        return self.replay.player if self.mode == "replay" and self.replay else None

    @property
    def world(self):
        return self.map.world

    @property
    def waypoints(self) -> Waypoints:
        return self.map.waypoints

    def on_mount(self) -> None:
        self.theme = "ansi-dark"
        if self._repair is not None:
            self.notify(f"{self._repair.problem}\nNavigation is refused until the file is "
                        "valid.", title="The waypoint file has errors", severity="error",
                        timeout=15, markup=False)
        if self._initial_record is not None and self.session is not None:
            self.start_recording(Path(self._initial_record))
        if self._initial_replay is not None:
            self.open_replay(Path(self._initial_replay))
        # What exists now (map, graph, physics space, widgets) lives as long as the app: keep
        # it out of the garbage collector's full passes, which otherwise stall a frame by
        # tens of milliseconds. (Not under tests, which start many apps in one process.)
        if not self.is_headless:
            gc.collect()
            gc.freeze()
        self.set_interval(self.tick_s, self.tick, name="session")

    # -- the loop ------------------------------------------------------------------------
    def tick(self) -> None:
        """One timer tick: run the cycles due (live) or move the replay on, then show."""
        if self.mode == "replay":
            self.replay.advance()
        elif self.mode == "live":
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
        self.cycles_run += len(records)
        self.live.absorb(records)

    # -- state questions -----------------------------------------------------------------
    def nav_state(self) -> str:
        """The navigator's state (``""`` without a session)."""
        if self.session is None:
            return ""
        return self.session.navigator.state.value

    @property
    def tour_running(self) -> bool:
        """A GoTo or Resume has not ended (including waiting for Resume)."""
        return self.session is not None and self.nav_state() not in IDLE_STATES

    @property
    def editor(self) -> EditorScreen | None:
        if self.is_screen_installed("editor"):
            return self.get_screen("editor")  # type: ignore[return-value]
        return None

    # -- operator commands (the live screen's actions) -------------------------------------
    def goto(self, station: int | None) -> None:
        """Send GoTo(station) at the next cycle boundary."""
        self.live.goto(station)

    def resume(self, proceed: bool | None) -> None:
        """Send Resume(continue) or Resume(abort) at the next cycle boundary."""
        self.live.resume(proceed)

    def execute(self, cmd: ConsoleCommand) -> None:
        """Carry out a parsed command-line command: the active mode's action of that name."""
        _ns, name, params = parse_action(command_action(cmd))
        screen = self.base
        method = getattr(screen, f"action_{name}", None)
        if method is None:
            why = ("this is a replay; nothing is sent to a robot" if self.mode == "replay"
                   else "works in a replay (o opens one)")
            self.log_view.add(f":{cmd.name}: {why}", kind="error")
            return
        method(*params)

    # -- recording -----------------------------------------------------------------------
    def record(self, on: bool | None, path: Path | None = None) -> None:
        """Start (``True``), stop (``False``) or switch (``None``) the recording."""
        if on is None:
            on = self.recorder is None
        if on and self.recorder is None:
            self.start_recording(path or default_recording_path())
        elif not on and self.recorder is not None:
            self.stop_recording()

    def start_recording(self, path: Path) -> None:
        from robias_console.recording.writer import Recorder

        s = self.session
        try:
            rec = Recorder(path, s.meta, world=s.world, force=self.record_force)
        except OSError as exc:
            self.live.note(f"cannot record to {path}: {exc}", kind="error")
            return
        self.recorder = rec
        self.record_path = Path(path)
        s.add_listener(rec.write)
        note = "" if s.cycle == 0 else f" from cycle {s.cycle} (not checkable from the start)"
        self.live.note(f"recording to {path}{note}")
        self.live.show_status()

    def stop_recording(self) -> None:
        rec, path = self.recorder, self.record_path
        if rec is None:
            return
        self.session.remove_listener(rec.write)
        rec.close(list(self.session.outcomes))
        self.recorder, self.record_path = None, None
        if self.live is not None and self.live.is_attached:
            self.live.note(f"recording saved: {path} ({rec.cycles} cycles)")
            self.live.show_status()

    # -- replay --------------------------------------------------------------------------
    def open_replay(self, path: Path) -> bool:
        """Read ``path`` and play it in the replay mode; the live simulation is paused
        meanwhile."""
        from robias_console.recording.reader import RecordingError, read_recording

        try:
            recording = read_recording(Path(path))
            player = ReplayPlayer(recording, clock=self.clock)
        except (RecordingError, OSError, ValueError) as exc:
            self.log_view.add(f"cannot replay {path}: {exc}", kind="error")
            self.notify(f"cannot replay {path}", severity="error")
            return False
        world = parse_world(recording.world_text)
        waypoints = parse_interpoints(recording.interpoints_text, world)
        if self.driver is not None and self.mode == "live":
            self._live_paused = self.driver.paused
            self.driver.paused = True
        notes = [(f"replay {path}: {len(player)} cycles, {player.duration:.1f} s, "
                  f"scenario {recording.scenario_name or '-'}, seed {recording.seed}", "console")]
        if not recording.complete:
            notes.append((f"{path}: incomplete recording ({recording.problem}); "
                          "playing what it holds", "warning"))
        self.switch_mode("replay")
        self.replay.load(player, world, waypoints, notes)
        return True

    def leave_replay(self) -> None:
        """Back to the live mode (the simulation runs again if it ran before)."""
        if self.session is None:
            self.notify("replay only: q quits")
            return
        self.switch_mode("live")
        self.driver.paused = self._live_paused
        self.live.note("back to the live session")
        self.live.show_status()

    # -- editor --------------------------------------------------------------------------
    def open_editor(self) -> None:
        """Show the editor of the live map's ``interpoints.txt`` (made once, kept)."""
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
        if self._repair is not None:
            self._warn("save the file first (ctrl+s): the navigator starts from the file")
            return
        ok, why = self.load_waypoints(message.text, message.waypoints)
        (self.notify if ok else self._warn)(why)

    def on_editor_screen_saved(self, message: EditorScreen.Saved) -> None:
        if self._repair is not None:
            if not message.draft:
                self._start_repaired()
            return
        what = "draft with errors, not loadable" if message.draft else "ctrl+l loads it"
        self.live.note(f"saved {message.path.name} ({what})")

    def _start_repaired(self) -> None:
        """The waypoint file is valid now: start the session and go live."""
        from robias_console.session import SessionError

        try:
            session = self._repair.start()
        except SessionError as exc:
            self._warn(f"still cannot start: {exc}")
            return
        self._repair = None
        self._use_session(session)
        self.switch_mode("live")
        self.remove_mode("repair")
        self.live.note("the waypoint file is valid: the navigator has started")
        if self._initial_record is not None:
            self.start_recording(Path(self._initial_record))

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
        self.live.set_map(s.world, waypoints)
        self.live.name_doors(text)
        self.live.note(f"waypoints loaded: {len(waypoints.points)} points, "
                       f"{len(waypoints.edges)} edges")
        return True, "waypoints loaded into the navigator"

    # -- quitting ------------------------------------------------------------------------
    def quit_console(self) -> None:
        """Quit; asks first while a tour runs or the editor holds unsaved changes."""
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
