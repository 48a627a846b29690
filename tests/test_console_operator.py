"""The console as an operator over SSH uses it (issue 12): keys in bursts, a broken waypoint
file, operator stop, readable maps and messages. Driven by Textual's Pilot on the simulator."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import pytest
from textual import events

from robias_console.session import Session
from robias_console.tui.app import ConsoleApp
from robias_console.tui.dialogs import StationPrompt
from tests.consolehelpers import sync, wait_until


def _kind_args(item) -> tuple[str, dict]:
    return item if isinstance(item, tuple) else (item.kind, item.args)


def queued(session) -> list[tuple[str, dict]]:
    """The commands the session will apply at the next cycle boundary, as (kind, args)."""
    return [_kind_args(c) for c in session._queue]


def applied(session) -> list[tuple[str, dict]]:
    """The world changes applied between two cycles, to be recorded with the next one."""
    return [_kind_args(c) for c in session._applied]


KEY_NAMES = {" ": "space", ":": "colon", ".": "full_stop", "-": "minus", "+": "plus",
             ",": "comma"}


def burst(app, *keys: str) -> None:
    """Post ``keys`` to the app all at once, as SSH delivers a fast typist's keys (Pilot's
    ``press`` waits for the app to be idle after each key; this does not)."""
    for key in keys:
        if len(key) == 1:  # a character: its key name as Textual gives it
            name = KEY_NAMES.get(key, key)
            char = key
        else:
            name, char = key, {"enter": "\r", "escape": "\x1b"}.get(key)
        ev = events.Key(name, char)
        ev.set_sender(app)
        app.post_message(ev)


# -- 1: keys typed fast -------------------------------------------------------------------
@sync
async def test_goto_typed_in_one_burst_sends_the_robot_to_the_station():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        burst(app, "g", "5", "enter")
        assert await wait_until(pilot, lambda: queued(app.session) or app.session.cycle, 5)
        assert not isinstance(app.screen, StationPrompt)
        assert queued(app.session) == [("goto", {"station": 5})]
        app.run_cycles(20)
        assert app.map.view.target == 5 and app.map.view.velocity[0] > 0


@sync
async def test_a_command_typed_in_one_burst_runs_and_no_hotkey_fires():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        scale, follow = app.map.scale, app.map.follow
        burst(app, ":", *"zoom in", "enter")
        await pilot.pause(0.3)
        assert app.map.scale < scale  # zoomed once, by the command
        assert app.map.follow == follow  # `f` was not taken as a key... (no f in the line)
        assert not app.screen.cmdline.has_class("-open") and app.screen.cmdline.value == ""
        assert app.map.scale == pytest.approx(scale / 1.4)


@sync
async def test_door_and_obstacle_commands_typed_fast_do_not_fire_d_or_b():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(1)
        await pilot.pause()
        burst(app, ":", *"door close 16200 8350", "enter")
        await pilot.pause(0.3)
        burst(app, ":", *"obstacle 9000 9600", "enter")
        await pilot.pause(0.3)
        assert queued(app.session) == [("door", {"x": 16.2, "y": 8.35, "open": False})]
        assert [k for k, _ in applied(app.session)] == ["obstacle"]
        assert applied(app.session)[0][1]["box"] == pytest.approx([8.75, 9.35, 9.25, 9.85])


# -- 3: a broken waypoint file ---------------------------------------------------------------
@sync
async def test_a_broken_save_writes_the_draft_and_leaves_the_live_file_byte_identical(map_copy):
    from robias_console.tui.dialogs import ConfirmPrompt

    path = map_copy / "interpoints.txt"
    before = path.read_bytes()
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        area = app.screen.query_one("#editor-text")
        area.move_cursor((area.document.line_count - 1, 0))
        await pilot.press("enter", *"EDGE 1 99", "ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmPrompt)
        await pilot.press("y")
        await pilot.pause()
        assert path.read_bytes() == before
        assert (map_copy / "interpoints.txt.draft").read_text(encoding="utf-8") == area.text
        assert [p.name for p in map_copy.iterdir() if p.suffix == ".tmp"] == []


def _break(map_dir: Path) -> None:
    p = map_dir / "interpoints.txt"
    p.write_text(p.read_text(encoding="utf-8") + "EDGE 1 99\n", encoding="utf-8")


@sync
async def test_the_console_starts_on_a_broken_map_in_the_editor_and_refuses_to_navigate(map_copy):
    from robias_console.commands.console import console_app
    from robias_console.tui.editor import EditorScreen

    _break(map_copy)
    app = console_app(map_copy, paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, EditorScreen) and app.screen.required
        assert app.session is None
        await pilot.press("escape", "g")  # the editor stays; g is just a letter in the text
        assert isinstance(app.screen, EditorScreen) and app.session is None


@sync
async def test_fixing_the_broken_file_and_saving_starts_the_navigator(map_copy):
    from robias_console.commands.console import console_app
    from robias_console.tui.live_screen import LiveScreen

    good = (map_copy / "interpoints.txt").read_text(encoding="utf-8")
    _break(map_copy)
    app = console_app(map_copy, paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        app.screen.query_one("#editor-text").load_text(good)
        await pilot.pause()
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert app.session is not None and isinstance(app.screen, LiveScreen)
        assert (map_copy / "interpoints.txt").read_text(encoding="utf-8") == good
        app.goto(5)
        app.run_cycles(3)
        assert app.map.view.target == 5


# -- 8: a real stop ----------------------------------------------------------------------------
@sync
async def test_operator_stop_ends_the_goto_with_stopped_by_operator_and_halts_the_robot():
    from core.events import Reason, Result

    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(40)
        assert app.map.view.velocity[0] > 0.1
        await pilot.press("s")
        app.run_cycles(15)
        (outcome,) = app.session.outcomes
        assert (outcome.result, outcome.reason, outcome.station) == (Result.ERROR,
                                                                     Reason.STOPPED, 5)
        assert app.map.view.velocity == (0.0, 0.0) and not app.tour_running
        assert any("stopped by operator" in line for line in app.log_view.lines_written)


@sync
async def test_stop_from_the_command_line_is_the_same_stop():
    from core.events import Reason

    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(20)
        await pilot.press("colon", *"stop", "enter")
        app.run_cycles(2)
        assert [o.reason for o in app.session.outcomes] == [Reason.STOPPED]


@sync
async def test_stop_and_resume_with_nothing_to_act_on_say_so_and_send_nothing():
    from robias_console.tui.dialogs import ResumePrompt

    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("r")
        assert not isinstance(app.screen, ResumePrompt)
        assert "nothing to resume" in app.log_view.lines_written[-1]
        await pilot.press("s")
        assert "nothing to stop" in app.log_view.lines_written[-1]
        assert queued(app.session) == []


@sync
async def test_the_goto_dialog_accepts_only_stations_of_the_loaded_graph():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("g", "9", "9", "enter")
        assert isinstance(app.screen, StationPrompt)
        assert "not a station" in str(app.screen.query_one("#station-error").render())
        assert queued(app.session) == []
        await pilot.press("backspace", "backspace", "5", "enter")
        assert queued(app.session) == [("goto", {"station": 5})]


# -- 2: NO_COLOR ------------------------------------------------------------------------------
def _invisible(svg: str) -> list[str]:
    from tests.screencells import cells, contrast

    return [f"{cell.char!r} at {pos}" for pos, cell in sorted(cells(svg).items())
            if contrast(cell) < 0.3]


@sync
async def test_without_colour_every_character_on_every_screen_stands_out(monkeypatch, map_copy):
    monkeypatch.setenv("NO_COLOR", "1")
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(60)
        app.live.note("a test error", kind="error")
        await pilot.pause()
        main = app.export_screenshot()
        await pilot.press("g")
        await pilot.pause()
        dialog = app.export_screenshot()
        await pilot.press("escape", "e")
        await pilot.pause()
        editor = app.export_screenshot()
    for name, svg in (("main", main), ("dialog", dialog), ("editor", editor)):
        assert _invisible(svg) == [], name
    from tests.screencells import text_rows

    screen = "\n".join(text_rows(main))
    for text in ("map (live", "status", "messages", "g GoTo", "State", "a test error"):
        assert text in screen  # titles, panels, footer, log: drawn, and visible (above)


# -- 5: the replay log follows the playhead ------------------------------------------------
GOLDEN = Path(__file__).resolve().parent.parent / "recordings" / "nominal_leg.mcap"


def _stamps(lines: list[str]) -> list[float]:
    out = []
    for line in lines:
        head = line[:8].strip()
        if head:
            out.append(float(head))
    return out


@sync
async def test_after_a_seek_back_the_replay_log_shows_what_had_happened_by_then():
    app = ConsoleApp(Session(), start_paused=True, replay_path=GOLDEN)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("end")
        end_lines = list(app.log_view.lines_written)
        assert any('"Here we are."' in line for line in end_lines)
        await pilot.press("colon", *"seek 10", "enter")
        lines = app.log_view.lines_written
        assert lines[0].strip().startswith("replay ")
        assert _stamps(lines) and max(_stamps(lines)) <= 10.0
        assert not any('"Here we are."' in line for line in lines)
        await pilot.press("end")
        assert app.log_view.lines_written == end_lines  # forward again: the same log
        await pilot.press("escape")
        assert not any('"Here we are."' in line for line in app.log_view.lines_written)


# -- 4: a readable map -------------------------------------------------------------------------
class _Obstacle(NamedTuple):
    kind: str
    geometry: tuple[float, ...]


def _everything_view(est_theta: float = 0.3):
    import numpy as np

    from core.geometry import Pose
    from robias_console.tui.view import RobotView

    return RobotView(
        estimate=Pose(17.0, 9.6, est_theta), truth=Pose(17.6, 9.9, est_theta),
        sequence=(33, 34, 35), waypoint=33, target=5,
        laser_xy=np.array([[16.0, 10.7], [15.0, 8.5], [18.0, 10.7]]),
        sonar_xy=np.array([[17.5, 10.7], [16.5, 8.45]]), sonar_ok=True,
        doors={(16.2, 8.35): False, (12.6, 8.35): True, (1.8, 8.35): True},
        obstacles=(_Obstacle("box", (15.0, 9.0, 15.5, 9.5)),
                   _Obstacle("circle", (14.0, 10.0, 0.3))),
        people=((16.5, 10.0, 0.25),))


def test_the_legend_lists_every_character_the_map_panel_can_draw():
    import math

    from robias_console.tui.overlays import BRAILLE_DOTS, LEGEND, draw_map

    s = Session()
    listed = {ch for glyph, _ in LEGEND for ch in glyph if ch != " "}
    numbers = any(ch.isdigit() for ch in listed)
    drawn: set[str] = set()
    for k in range(8):  # every heading
        view = _everything_view(k * math.pi / 4)
        for scale in (0.04, 0.08, 0.25, 1.0):
            for braille in (False, True):
                cv = draw_map(s.world, s.waypoints, view, 120, 40, center=(16.4, 9.2),
                              scale=scale, braille=braille, cursor=True)
                drawn |= set("".join(cv.lines()))
    unlisted = {ch for ch in drawn - listed - {" "}
                if not (numbers and ch.isdigit())
                and not (BRAILLE_DOTS in listed and 0x2800 <= ord(ch) <= 0x28FF)}
    assert unlisted == set()
    assert {"@", "T", "*", "&", "p", "P", "%", "#", "=", ";", "~", ",", "`", ".", "o",
            "[", "]"} <= drawn  # the view above really draws every layer


def _map_text(view, center, scale=0.25, w=60, h=16, **kw):
    from robias_console.tui.overlays import draw_map

    s = Session()
    return draw_map(s.world, s.waypoints, view, w, h, center=center, scale=scale,
                    **kw).lines()


def test_a_number_at_the_edge_is_drawn_whole_or_not_at_all():
    from robias_console.tui.view import RobotView

    s = Session()
    p42 = s.waypoints.points[42]
    for e in (0.05, 0.1, 0.15, 0.2):  # 42's first digit just beyond the left edge
        rows = _map_text(RobotView(sonar_ok=False), (p42.x + 30 * 0.25 + e, p42.y))
        assert not any(r[0] == "2" and not r[1].isdigit() for r in rows)
        assert not any("42" in r for r in rows)


def test_labels_never_touch_the_robot_or_each_other():
    import re

    from robias_console.tui.view import RobotView

    s = Session()
    p = s.waypoints.points[33]
    from core.geometry import Pose

    rows = _map_text(RobotView(estimate=Pose(p.x + 0.25, p.y, 0.0), sonar_ok=False),
                     (p.x, p.y), scale=0.5)
    text = "\n".join(rows)
    assert "@" in text and "[" in text
    assert not re.search(r"\d@|@\d|\d>|\d\]\d|\]\[|\d\[|\]\d", text)


def test_the_true_pose_is_placed_by_its_offset_and_hidden_under_half_a_cell():
    from core.geometry import Pose
    from robias_console.tui.view import RobotView

    est = Pose(17.0, 9.6, 0.0)
    near = _map_text(RobotView(estimate=est, truth=Pose(17.02, 9.6, 0.0), sonar_ok=False),
                     (17.0, 9.6))
    assert "T" not in "".join(near)
    far = _map_text(RobotView(estimate=est, truth=Pose(16.0, 9.6, 0.0), sonar_ok=False),
                    (17.0, 9.6))
    row = next(r for r in far if "@" in r)
    assert row.index("@") - row.index("T") == 4  # 1 m at 0.25 m a cell


@sync
async def test_the_cursor_position_is_shown_in_metres_after_a_pan():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(1)
        await pilot.press("left")
        x, y = app.map.cursor
        assert app.map.border_subtitle == f"cursor {x:.2f}, {y:.2f} m"
        assert "*" in "".join(s.text for s in app.map.frame())


@sync
async def test_the_legend_opens_on_question_mark_and_f1_and_lists_keys_and_glyphs():
    from robias_console.tui.legend import LegendScreen

    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        for key in ("question_mark", "f1"):
            await pilot.press(key)
            assert isinstance(app.screen, LegendScreen)
            keys = dict(app.screen.keys)
            assert keys["g"] == "GoTo" and keys["s"] == "Stop" and keys["1"] == "laser on/off"
            await pilot.press("escape")
            assert not isinstance(app.screen, LegendScreen)


@sync
async def test_layers_are_switched_by_keys_and_by_the_command_line():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(60)
        await pilot.pause()

        def drawn() -> str:
            return "".join(s.text for s in app.map.frame())
        assert "." in drawn() and "~" in drawn()
        await pilot.press("1", "3")  # laser, path
        assert "." not in drawn() and "~" not in drawn()
        assert "hidden: laser, path" in app.map.border_subtitle
        await pilot.press("colon", *"layer laser on", "enter")
        assert "." in drawn() and "~" not in drawn()


def test_the_readme_lists_every_character_of_the_legend():
    from robias_console.tui.overlays import LEGEND

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## The console"):]
    for glyph, meaning in LEGEND:
        assert meaning in section, glyph


# -- 6: the log ------------------------------------------------------------------------------
@sync
async def test_the_log_grows_with_the_terminal():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        small = app.log_view.size.height
        await pilot.resize_terminal(160, 48)
        await pilot.pause()
        assert app.log_view.size.height >= 2 * small


def _log_text(log) -> str:
    return "\n".join(strip.text for strip in log.lines)


@sync
async def test_routine_fixes_are_left_out_of_the_log_until_l_shows_them():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(120)
        await pilot.pause()
        log = app.log_view
        fixes = sum(e.kind == "fix" for e in log.entries)
        assert fixes >= 2 and "localized" not in _log_text(log)
        assert log.border_subtitle.startswith(f"{fixes} routine fixes left out")
        await pilot.press("l")
        assert _log_text(log).count("localized") == fixes and not log.border_subtitle


@sync
async def test_an_error_stays_in_sight_until_acknowledged():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert not app.live.pinned.display
        app.live.note('"Door closed, please open it" (error, door closed, station 2)',
                      kind="error")
        for i in range(40):
            app.live.note(f"routine line {i}")
        await pilot.pause()
        pinned = app.live.pinned
        assert pinned.display and "Door closed" in str(pinned.render())
        assert "a" in {k for k, _ in app.live.footer.keys}
        await pilot.press("a")
        await pilot.pause()
        assert not pinned.display and pinned.entries == ()
        assert "a" not in {k for k, _ in app.live.footer.keys}


# -- 7: messages for operators ---------------------------------------------------------------
RECORDINGS = Path(__file__).resolve().parent.parent / "recordings"


@pytest.mark.parametrize("name", ["door_closed_alternative", "way_blocked_resume", "nominal_leg"])
def test_the_log_of_a_recording_speaks_in_metres_and_words_without_doubles(name):
    import re

    from robias_console.recording.reader import read_recording
    from robias_console.tui.messages import Narrator

    narrator = Narrator()
    lines = [text for rec in read_recording(RECORDINGS / f"{name}.mcap").cycles
             for text, _kind in narrator.lines(rec)]
    assert lines
    for text in lines:
        assert not re.search(r"\d\.\d{3,}", text), text  # no float reprs
        assert not re.search(r"\brule\b|\bmm\b|\bdeg\b|GoTo\(|Resume\(", text), text
    assert all(a != b for a, b in zip(lines, lines[1:], strict=False))
    if name == "door_closed_alternative":
        assert any(t.startswith("door at 12.60, 8.35 m is closed") for t in lines)
        assert any(t.startswith("detour: new route") for t in lines)


def test_doors_are_called_by_their_names_from_the_waypoint_file():
    from robias_console.recording.reader import read_recording
    from robias_console.tui.door_names import door_names
    from robias_console.tui.messages import Narrator
    from robias_console.tui.status_panel import ConsoleInfo, status_rows
    from robias_console.tui.view import RobotView

    recording = read_recording(RECORDINGS / "door_closed_alternative.mcap")
    names = door_names(recording.interpoints_text)
    narrator = Narrator(door_names=names)
    lines = [t for rec in recording.cycles for t, _k in narrator.lines(rec)]
    assert "door at 12.60, 8.35 m (Prozesslabor 2, east door) is closed" in lines
    rows = dict((label, value) for label, value, _s in status_rows(
        RobotView(doors={(12.6, 8.35): False, (16.2, 8.35): True}),
        ConsoleInfo(door_names=names), width=80))
    assert rows["Doors"] == "1 open, shut: Prozesslabor 2, east door"


@sync
async def test_operator_notes_give_positions_in_metres():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(1)
        await pilot.press("colon", *"obstacle 9000 9600", "enter")
        await pilot.press("colon", *"door close 16200 8350", "enter")
        assert app.log_view.lines_written[-2].endswith("box dropped at 9.00, 9.60 m")
        assert app.log_view.lines_written[-1].endswith(
            "door at 16.20, 8.35 m (PC-Labor 2, through its only door) closed")


# -- 10: editor basics ---------------------------------------------------------------------
@sync
async def test_the_editor_finds_text_goes_to_a_line_and_to_the_end(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        editor = app.screen
        area = editor.query_one("#editor-text")
        await pilot.press("ctrl+f", *"corner", "enter")
        await pilot.pause()
        sel = area.selection
        row = sel.start[0]
        assert area.document.get_line(row)[sel.start[1]:sel.end[1]].lower() == "corner"
        await pilot.press("f3")
        assert area.selection.start > sel.start  # the next one
        await pilot.press("ctrl+g", *"12", "enter")
        await pilot.pause()
        assert area.cursor_location == (11, 0)
        await pilot.press("ctrl+end")
        assert area.cursor_location[0] == area.document.line_count - 1
        await pilot.press("ctrl+home")
        assert area.cursor_location == (0, 0)


@sync
async def test_the_editor_footer_shows_undo_and_redo_and_long_lines_scroll_sideways(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        await pilot.pause()
        editor = app.screen
        keys = dict(editor.query_one("#editor-footer").keys)
        assert keys["ctrl+z"] == "Undo" and keys["ctrl+y"] == "Redo"
        area = editor.query_one("#editor-text")
        area.move_cursor((0, 0))
        await pilot.press(*("x" * 120))
        await pilot.pause()
        assert area.scroll_offset.x > 0
        await pilot.press("ctrl+z")
        await pilot.pause()
        assert "x" * 120 not in area.text


# -- 9: redraw only what changed -------------------------------------------------------------
@sync
async def test_a_paused_console_redraws_nothing_and_a_cycle_at_rest_only_the_lines_it_changed():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(3)
        await pilot.pause(0.3)
        sent = app.map.lines_sent
        await pilot.pause(1.0)  # ten ticks, paused
        assert app.map.lines_sent == sent
        app.run_cycles(1)  # the robot stands still: the readings move a little at most
        await pilot.pause(0.2)
        assert app.map.lines_sent - sent < app.map.size.height // 2
        app.goto(5)
        app.run_cycles(30)  # driving: the map follows in steps, and changes more
        await pilot.pause(0.2)
        assert app.map.lines_sent - sent > 0


def test_a_recorded_operator_stop_replays_identically(tmp_path):
    from core.events import Reason
    from robias_console.recording.check import check
    from robias_console.recording.reader import read_recording
    from robias_console.recording.writer import Recorder

    path = tmp_path / "stop.mcap"
    s = Session()
    r = Recorder(path, s.meta, world=s.world, waypoints=s.waypoints)
    s.add_listener(r.write)
    s.goto(5)
    for _ in range(40):
        s.step()
    s.stop()
    for _ in range(10):
        s.step()
    r.close(s.outcomes)
    rec = read_recording(path)
    assert [c.kind for cyc in rec.cycles for c in cyc.commands] == ["goto", "stop"]
    assert [o.reason for o in rec.outcomes] == [Reason.STOPPED]
    assert check(rec).ok
