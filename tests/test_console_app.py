"""The operator console driven by Textual's Pilot, on the embedded simulator."""

from __future__ import annotations

from core.events import Reason
from robias_console.paths import default_map_dir
from robias_console.session import Session
from robias_console.tui.app import ConsoleApp
from robias_console.tui.dialogs import ConfirmPrompt, ResumePrompt, StationPrompt
from robias_console.tui.editor import EditorScreen
from tests.consolehelpers import sync, wait_until

SCENARIOS = default_map_dir() / "scenarios"


async def full_speed(pilot, app):
    while app.driver.speed != float("inf"):
        await pilot.press("plus")


@sync
async def test_goto_5_reaches_the_station_at_high_speed():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("g")
        assert isinstance(app.screen, StationPrompt)
        await pilot.press("5", "enter")
        await full_speed(pilot, app)
        await pilot.press("space")
        assert await wait_until(pilot, lambda: app.session.outcomes, 60)
        outcome = app.session.outcomes[0]
        assert (outcome.station, outcome.reason) == (5, Reason.REACHED)
        await pilot.pause(0.2)
        assert any('"Here we are."' in line for line in app.log_view.lines_written)
        assert app.map.view.outcome == outcome


@sync
async def test_a_closed_door_shows_the_message_and_resume_continues():
    app = ConsoleApp(Session(scenario_path=SCENARIOS / "pclabor_door_closed.toml"),
                     start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(2)
        await full_speed(pilot, app)
        await pilot.press("space")
        assert await wait_until(pilot, lambda: app.session.outcomes, 30)
        await pilot.pause(0.2)
        assert app.session.outcomes[0].reason is Reason.DOOR_CLOSED
        assert any("Door closed, please open it" in line for line in app.log_view.lines_written)
        assert app.map.view.state == "wait_resume"
        assert app.map.view.doors[(16.2, 8.35)] is False
        assert "#" in "".join(strip.text for strip in app.map.frame())  # the shut door leaf
        # pause, open the door from the command line, Resume -> continue, run
        await pilot.press("space")
        await pilot.press("colon", *"door open 16200 8350", "enter")
        await pilot.press("r")
        assert isinstance(app.screen, ResumePrompt)
        await pilot.press("c", "space")
        assert await wait_until(pilot, lambda: len(app.session.outcomes) >= 2, 30)
        assert app.session.outcomes[1].reason is Reason.REACHED


@sync
async def test_editor_shows_a_diagnostic_for_a_broken_line_and_clears_it_when_fixed(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        editor = app.screen
        assert isinstance(editor, EditorScreen) and editor.waypoints.diagnostics == ()
        area = editor.query_one("#editor-text")
        area.move_cursor((area.document.line_count - 1, 0))
        await pilot.press("enter", *"EDGE 1 3x")
        await pilot.pause()
        codes = [(d.line, d.code) for d in editor.waypoints.diagnostics]
        assert codes == [(area.document.line_count, "E205")]
        assert "E205" in str(editor.query_one("#editor-hint").render())
        assert area.document.line_count - 1 in area._markers
        await pilot.press("backspace", "3")  # EDGE 1 33: a real edge (a bit long: a warning)
        await pilot.pause()
        assert editor.waypoints.errors == []
        assert "E205" not in {d.code for d in editor.waypoints.diagnostics}
        assert not area._markers.get(area.document.line_count - 1, None) or \
            not area._markers[area.document.line_count - 1].is_error
        assert editor.modified


@sync
async def test_editor_jumps_to_a_problem_from_the_list(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        editor = app.screen
        area = editor.query_one("#editor-text")
        area.move_cursor((40, 0))
        await pilot.press(*"EDGE 1 999 zz", "enter")
        area.move_cursor((0, 0))
        await pilot.press("tab", "enter")
        d = editor.waypoints.diagnostics[0]
        assert area.cursor_location == (d.line - 1, d.col - 1)
        assert area.has_focus


@sync
async def test_editor_saves_atomically_and_loads_into_the_idle_navigator(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    path = map_copy / "interpoints.txt"
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        editor = app.screen
        area = editor.query_one("#editor-text")
        area.move_cursor((area.document.line_count - 1, 0))
        await pilot.press("enter", *"47 20000 9600 0")
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert path.read_text(encoding="utf-8") == area.text
        assert not editor.modified
        assert [p.name for p in map_copy.iterdir() if p.suffix == ".tmp"] == []
        estimate = app.session.navigator.estimate
        await pilot.press("ctrl+l")
        await pilot.pause()
        assert 47 in app.session.navigator.waypoints.points
        assert 47 in app.session.navigator.graph  # the planner's graph is the new one
        assert app.session.navigator.estimate == estimate
        assert 47 in app.map.waypoints.points


@sync
async def test_editor_notices_an_external_change_before_overwriting(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    path = map_copy / "interpoints.txt"
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e")
        path.write_text("; changed by someone else\n", encoding="utf-8")
        await pilot.press("space")
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmPrompt)
        assert "changed by someone else" in app.screen.question
        await pilot.press("n")
        assert path.read_text(encoding="utf-8") == "; changed by someone else\n"


@sync
async def test_a_file_with_errors_is_saved_as_a_draft_but_not_loaded(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    path = map_copy / "interpoints.txt"
    async with app.run_test(size=(80, 24)) as pilot:
        before = app.session.navigator.waypoints
        await pilot.press("e")
        editor = app.screen
        editor.query_one("#editor-text").move_cursor((0, 0))
        await pilot.press(*"EDGE 1 x", "enter", "ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmPrompt) and "draft" in app.screen.question
        await pilot.press("y")
        await pilot.pause()
        assert path.with_name("interpoints.txt.draft").read_text(encoding="utf-8").startswith(
            "EDGE 1 x\n")  # the draft goes beside the file, never over it (issue 12)
        await pilot.press("ctrl+l")
        await pilot.pause()
        assert app.session.navigator.waypoints is before


@sync
async def test_leaving_the_editor_with_unsaved_changes_asks_and_quit_asks_too(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e", "x")
        await pilot.press("escape")
        assert isinstance(app.screen, ConfirmPrompt)
        await pilot.press("y")
        assert not isinstance(app.screen, EditorScreen)
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmPrompt) and "unsaved" in app.screen.question
        await pilot.press("n")
        assert app.is_running


@sync
async def test_quit_asks_while_a_tour_is_running():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(3)
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmPrompt) and "tour is running" in app.screen.question
        await pilot.press("y")
        await pilot.pause()
    assert not app.is_running


@sync
async def test_quit_without_a_tour_or_unsaved_file_does_not_ask():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("q")
        await pilot.pause()
    assert not app.is_running


@sync
async def test_keys_pan_zoom_follow_and_switch_to_braille():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(1)
        await pilot.pause()
        c0, s0 = app.map.center, app.map.scale
        await pilot.press("left", "z")
        assert not app.map.follow and app.map.center[0] < c0[0] and app.map.scale < s0
        await pilot.press("f")
        assert app.map.follow and app.map.center == (app.map.view.estimate.x,
                                                     app.map.view.estimate.y)
        await pilot.press("m")
        await pilot.pause()
        text = "".join(s.text for s in app.map.frame())
        assert any(0x2800 < ord(ch) <= 0x28FF for ch in text)


@sync
async def test_every_key_is_in_the_footer():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        footer = app.query_one("#footer")
        shown = {k for k, _ in footer.keys}
        for key in ("g", "r", "space", "+/-", "z/x", "f", "m", "d", "b", "R", "e", "o", ":",
                    "q"):
            assert key in shown
        assert footer.size.height == 2  # wrapped at 80 columns, nothing cut


@sync
async def test_recording_on_and_off_writes_a_readable_file(tmp_path):
    from robias_console.recording.reader import read_recording

    out = tmp_path / "rec.mcap"
    app = ConsoleApp(Session(), start_paused=True, record_path=out)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(30)
        await pilot.press("R")
        await pilot.pause()
        assert app.recorder is None
    rec = read_recording(out)
    assert rec.complete and len(rec.cycles) == 30
    assert [c.kind for c in rec.cycles[0].commands] == ["goto"]


@sync
async def test_a_resize_redraws_the_map_to_the_new_size():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        w0 = app.map.frame()[0].cell_length
        await pilot.resize_terminal(160, 48)
        await pilot.pause()
        assert app.map.frame()[0].cell_length > w0
        assert len(app.map.frame()) > 20


@sync
async def test_an_obstacle_is_dropped_at_the_cursor_and_removed_again():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(1)
        await pilot.press("b")  # the cursor is on the robot: refused
        assert app.map.view.obstacles == ()
        await pilot.press("left")
        x, y = app.map.cursor
        await pilot.press("b")
        app.run_cycles(1)
        (ob,) = app.map.view.obstacles
        assert ob.geometry[0] < x < ob.geometry[2] and ob.geometry[1] < y < ob.geometry[3]
        assert "%" in "".join(strip.text for strip in app.map.frame())
        await pilot.press("b")
        app.run_cycles(1)
        assert app.map.view.obstacles == ()


@sync
async def test_a_door_is_closed_and_opened_from_the_cursor():
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.run_cycles(1)
        app.map.follow = False
        app.map.center = (16.2, 8.6)  # next to the PC-Labor 2 door
        await pilot.press("d")
        app.run_cycles(1)
        assert app.map.view.doors[(16.2, 8.35)] is False
        await pilot.press("d")
        app.run_cycles(1)
        assert app.map.view.doors[(16.2, 8.35)] is True


@sync
async def test_reloaded_waypoints_change_the_next_plan(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    async with app.run_test(size=(80, 24)):
        app.run_cycles(5)
        text = (map_copy / "interpoints.txt").read_text(encoding="utf-8")
        # take the west door edge 38-37 out: station 5 is then reached through the east door
        edited = "\n".join("; " + ln if ln.split()[:3] == ["EDGE", "38", "37"] else ln
                           for ln in text.splitlines()) + "\n"
        from core.interpoints import parse_interpoints

        wp = parse_interpoints(edited, app.session.world)
        assert wp.ok
        done, why = app.load_waypoints(edited, wp)
        assert done, why
        app.goto(5)
        app.run_cycles(3)
        seq = app.map.view.sequence
        assert seq and not any({a, b} == {37, 38} for a, b in zip(seq, seq[1:], strict=False))
        assert 42 in seq


@sync
async def test_console_keys_do_nothing_under_a_dialog():
    # (r opened the Resume dialog here; with nothing to resume it now says so: issue 12)
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(3)
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmPrompt)
        await pilot.press("g", "space", "r")
        assert isinstance(app.screen, ConfirmPrompt) and app.driver.paused and app.is_running
        await pilot.press("escape")
        assert not isinstance(app.screen, ConfirmPrompt) and app.is_running


@sync
async def test_the_editor_picks_up_a_change_on_disk_when_it_has_none_of_its_own(map_copy):
    app = ConsoleApp(Session(map_copy), start_paused=True)
    path = map_copy / "interpoints.txt"
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("e", "escape")
        path.write_text(path.read_text(encoding="utf-8") + "; added outside\n",
                        encoding="utf-8")
        await pilot.press("e")
        await pilot.pause()
        assert app.screen.text.endswith("; added outside\n") and not app.screen.modified


@sync
async def test_no_color_gives_a_monochrome_console_that_still_shows_every_layer(monkeypatch):
    import re

    monkeypatch.setenv("NO_COLOR", "1")
    app = ConsoleApp(Session(), start_paused=True)
    async with app.run_test(size=(80, 24)) as pilot:
        app.goto(5)
        app.run_cycles(60)
        await pilot.pause()
        assert app.no_color
        svg = app.export_screenshot()
        fills = set(re.findall(r"fill: #([0-9a-f]{6})", svg))
        channels = [[int(f[i:i + 2], 16) for i in (0, 2, 4)] for f in fills]
        assert channels and all(max(c) - min(c) <= 8 for c in channels)  # greys only
        text = "".join(strip.text for strip in app.map.frame())
        for glyph in ("@", "~", ".", "o", ";", ","):  # robot, plan, laser, sonar, box, circle
            assert glyph in text
