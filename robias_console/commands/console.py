"""``robias console``: the operator console in the terminal (Textual)."""

from __future__ import annotations

from pathlib import Path

import typer

from robias_console.commands._run import (
    MAP_OPTION,
    SCENARIO_OPTION,
    SEED_OPTION,
    fail,
    open_session,
)
from robias_console.commands.serve import SOCKET_OPTION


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
        listen: bool = typer.Option(False, "--listen", help="Serve GoTo/Resume to a tour-guide "
                                    "program on a local socket (docs/guide-protocol.md)."),
        socket_path: Path = SOCKET_OPTION,
    ) -> None:
        """Open the operator console on the map (the IAS floor by default), robot at the start.

        Keyboard only, 80x24 or larger, works over SSH; NO_COLOR is honoured. Keys are shown
        in the footer (g GoTo, r Resume, space run/pause, +/- speed, e editor, o replay,
        q quit). With --replay the console plays that recording and nothing is simulated.
        Exit 0 on quit, 2 for bad files.
        """
        from robias_console.tui.app import ConsoleApp

        session = None
        if replay is None or map_dir is not None or scenario is not None:
            session = open_session(map_dir, scenario, seed, False)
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
        app_class = ConsoleApp
        if listen or socket_path is not None:  # the tour guide's socket (robias_console.guide)
            from robias_console.guide.console import listening_app

            app_class = listening_app(session, socket_path, fail)
        app_class(session, record_path=record, replay_path=replay, start_paused=paused).run()
