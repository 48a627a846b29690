"""``robias console``: the operator console in the terminal (Textual)."""

from __future__ import annotations

from pathlib import Path

import typer

from robias_console.commands._run import (
    MAP_OPTION,
    ROBOT_OPTION,
    SCENARIO_OPTION,
    SEED_OPTION,
    fail,
    open_session,
)


def register(app: typer.Typer) -> None:
    @app.command("console")
    def console_cmd(
        map_dir: Path = MAP_OPTION,
        scenario: str = SCENARIO_OPTION,
        record: Path = typer.Option(None, "--record", dir_okay=False,
                                    help="Record the session to this MCAP file from the start."),
        replay: Path = typer.Option(None, "--replay", dir_okay=False, exists=True,
                                    help="Open this recording instead of (or as well as) a "
                                    "live session."),
        seed: int = SEED_OPTION,
        paused: bool = typer.Option(False, "--paused", help="Start with the simulation paused."),
        robot: str = ROBOT_OPTION,
    ) -> None:
        """Open the operator console on the map (the IAS floor by default), robot at the start.

        Keyboard only, 80x24 or larger, works over SSH; NO_COLOR is honoured. Keys are shown
        in the footer (g GoTo, r Resume, space run/pause, +/- speed, e editor, o replay,
        q quit). With --replay the console plays that recording and nothing is simulated.
        With --robot it drives that robot at its own pace (real time; doors and obstacles
        cannot be placed). Exit 0 on quit, 2 for bad files, 3 when no robot answers.
        """
        from robias_console.tui.app import ConsoleApp

        session = None
        if robot is not None and replay is not None:
            fail("--robot drives a live robot: leave out --replay")
        if replay is None or map_dir is not None or scenario is not None:
            session = open_session(map_dir, scenario, seed, False, robot)
        if replay is not None:
            from robias_console.recording.reader import RecordingError, read_recording

            try:
                read_recording(replay)
            except RecordingError as exc:
                fail(str(exc))
            except OSError as exc:
                fail(f"{replay}: cannot read: {exc.strerror or exc}")
        if record is not None and session is None:
            fail("--record needs a live session (leave out --replay, or give --map)")
        from robias_console.arcos.signals import signals_raise

        try:
            with signals_raise():
                ConsoleApp(session, record_path=record, replay_path=replay,
                           start_paused=paused).run()
        except KeyboardInterrupt:
            fail("interrupted: the robot was stopped", 130)
        finally:
            if session is not None:
                session.close()
