"""``robias console``: the operator console in the terminal (Textual)."""

from __future__ import annotations

import signal
from pathlib import Path

import typer

from robias_console.commands._run import (
    FORCE_OPTION,
    FOXGLOVE_OPTION,
    MAP_OPTION,
    ROBOT_OPTION,
    SCENARIO_OPTION,
    SEED_OPTION,
    fail,
    foxglove_live,
    open_session,
    resolve_scenario,
    say,
)
from robias_console.commands.serve import SOCKET_OPTION


def broken_waypoints(map_dir: Path | None, scenario: str | None, seed: int | None):
    """A :class:`~robias_console.tui.app.MapRepair` when ``map_dir``'s world is good but its
    ``interpoints.txt`` has errors (the console then opens the editor on it); ``None`` when
    the map is good, or broken in a way the editor cannot fix (reported as before)."""
    import functools

    from robias_console import mapfiles
    from robias_console.paths import default_map_dir
    from robias_console.session import Session
    from robias_console.textfile import FileProblem
    from robias_console.tui.app import MapRepair

    md = map_dir if map_dir is not None else default_map_dir()
    try:
        files = mapfiles.load_map(md)
    except FileProblem:
        return None
    errors = files.waypoints.errors
    if any(d.is_error for d in files.world.diagnostics) or not errors:
        return None
    problem = errors[0].format(str(files.interpoints_path))
    if len(errors) > 1:
        problem += f"\n({len(errors)} errors in all)"
    start = functools.partial(Session, md, resolve_scenario(md, scenario), seed)
    return MapRepair(files.interpoints_path, files.world, problem, start)


def console_app(map_dir: Path | None = None, scenario: str | None = None,
                record: Path | None = None, replay: Path | None = None,
                seed: int | None = None, paused: bool = False, force: bool = False,
                listen: bool = False, socket_path: Path | None = None,
                robot: str | None = None):
    """The :class:`~robias_console.tui.app.ConsoleApp` that ``robias console`` runs with these
    options (exits with a message for bad files); ``robot`` a ``--robot`` address."""
    from robias_console.tui.app import ConsoleApp

    session = repair = None
    if robot is not None and replay is not None:
        fail("--robot drives a live robot: leave out --replay")
    if replay is None or map_dir is not None or scenario is not None:
        repair = broken_waypoints(map_dir, scenario, seed)
        if repair is None:
            session = open_session(map_dir, scenario, seed, False, robot)
    if replay is not None:
        from robias_console.recording.reader import RecordingError, read_recording

        try:
            if not read_recording(replay).cycles:
                fail(f"{replay}: no complete cycle recorded: nothing to replay")
        except RecordingError as exc:
            fail(str(exc))
        except OSError as exc:
            fail(f"{replay}: cannot read: {exc.strerror or exc}")
    if repair is not None and replay is not None:
        fail(f"{repair.interpoints_path} has errors: open the console without --replay to fix "
             "it first")
    if record is not None and session is None and repair is None:
        fail("--record needs a live session (leave out --replay, or give --map)")
    if record is not None and session is not None:
        from robias_console.recording.target import RecordTargetError, check_target, map_files

        try:
            check_target(record, force=force,
                         protect=[*map_files(session.map_dir), *(
                             [Path(session.scenario.source)] if session.scenario.source
                             else [])])
        except RecordTargetError as exc:
            fail(str(exc))
    app_class = ConsoleApp
    if listen or socket_path is not None:  # the tour guide's socket (robias_console.guide)
        from robias_console.guide.console import listening_app

        app_class = listening_app(session, socket_path, fail)
    return app_class(session, record_path=record, replay_path=replay, start_paused=paused,
                     repair=repair, record_force=force)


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
        force: bool = FORCE_OPTION,
        foxglove: str = FOXGLOVE_OPTION,
        listen: bool = typer.Option(False, "--listen", help="Serve GoTo/Resume to a tour-guide "
                                    "program on a local socket (docs/guide-protocol.md)."),
        socket_path: Path = SOCKET_OPTION,
        robot: str = ROBOT_OPTION,
    ) -> None:
        """Open the operator console on the map (the IAS floor by default), robot at the start.

        Keyboard only, 80x24 or larger, works over SSH; NO_COLOR is honoured. Keys are shown
        in the footer (g GoTo, r Resume, space run/pause, +/- speed, e editor, o replay,
        q quit). With --replay the console plays that recording and nothing is simulated.
        A map whose interpoints.txt has errors opens in the editor, with navigation refused
        until the file is valid. With --robot it drives that robot at its own pace (real time;
        doors and obstacles cannot be placed), and stops it whatever ends the console. Exit 0
        on quit, 2 for bad files, 3 when no robot answers at --robot; SIGTERM or SIGHUP (a
        dropped SSH link) quit like q, closing the recording, with exit 143 or 129.
        """
        from robias_console.signals import run_app

        console = console_app(map_dir, scenario, record, replay, seed, paused, force,
                              listen, socket_path, robot)
        try:
            with foxglove_live(console.session, foxglove):
                signum = run_app(console)
        finally:
            if console.session is not None:
                console.session.close()  # a driven robot: motors stopped, link closed
        if signum is not None:  # SIGTERM or SIGHUP: the app quit and closed its recording
            say(f"stopped by {signal.Signals(signum).name}"
                + (f"; the recording {record} is closed" if record is not None else ""))
            raise typer.Exit(128 + signum)
