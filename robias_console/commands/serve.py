"""``robias serve``: the simulated robot, headless, driven by a tour guide over a local socket."""

from __future__ import annotations

import asyncio
from pathlib import Path

import typer

from robias_console.commands._run import (
    FORCE_OPTION,
    FOXGLOVE_OPTION,
    MAP_OPTION,
    NO_LOC_OPTION,
    RECORD_OPTION,
    ROBOT_OPTION,
    SCENARIO_OPTION,
    SEED_OPTION,
    fail,
    foxglove_live,
    headless_run,
    open_session,
)

SOCKET_OPTION = typer.Option(
    None, "--socket", dir_okay=False,
    help="The tour guide's socket \\[default: $ROBIAS_GUIDE_SOCKET, else $XDG_RUNTIME_DIR/"
    "robias/guide.sock, else a private folder under the temp dir]. Its folder must be yours "
    "alone. For the console it implies --listen.")


def bind_socket(socket_path: Path | None):
    """(path, listening socket) for ``--socket`` (or the default); bad usage exits 2."""
    from robias_console.guide import endpoint

    path = Path(socket_path) if socket_path is not None else endpoint.default_socket_path()
    try:
        return path, endpoint.bind(path)
    except endpoint.EndpointError as exc:
        fail(str(exc))
        raise  # unreachable: fail() exits


def register(app: typer.Typer) -> None:
    @app.command("serve")
    def serve_cmd(
        socket_path: Path = SOCKET_OPTION,
        map_dir: Path = MAP_OPTION,
        scenario: str = SCENARIO_OPTION,
        seed: int = SEED_OPTION,
        record: Path = RECORD_OPTION,
        force: bool = FORCE_OPTION,
        speed: str = typer.Option("1", "--speed", help="Simulation speed: a factor of real "
                                  "time (1 = as a robot would) or `max` (as fast as it goes "
                                  "while navigating, real time while waiting for Resume, "
                                  "held while ready)."),
        no_localization: bool = NO_LOC_OPTION,
        foxglove: str = FOXGLOVE_OPTION,
        robot: str = ROBOT_OPTION,
    ) -> None:
        """Serve GoTo/Resume to a tour-guide program over a local socket, headless.

        JSON-RPC 2.0, one object per line (docs/guide-protocol.md); `robias guide` is a client.
        Runs until Ctrl-C or SIGTERM; commands and answers are logged on standard error.
        With --foxglove the session is streamed live to Foxglove as well (the server keeps its
        own pace); with --robot it drives a Pioneer over ARCOS instead of our simulator.
        Exit 0 when ended, 2 for bad usage, bad files or a socket already served, 3 when no
        robot answers at --robot.
        """
        from robias_console.guide.headless import parse_speed, serve, speed_text

        try:
            factor = parse_speed(speed)
        except ValueError as exc:
            fail(f"--speed: {exc}")
        session = open_session(map_dir, scenario, seed, no_localization, robot)
        path, sock = bind_socket(socket_path)

        def note(text: str, time_s: float) -> None:
            typer.echo(f"[{time_s:8.1f} s] {text}", err=True)

        def ready(server) -> None:
            import os

            typer.echo(f"robias serve: the tour guide's socket is {path} (PID {os.getpid()}, "
                       f"speed {speed_text(factor)}); Ctrl-C ends", err=True)

        with headless_run(session, record, force), foxglove_live(session, foxglove):
            server = asyncio.run(serve(session, sock, path, factor, note=note, ready=ready))
        done = f"served {server.connections} connection(s), {session.cycle} cycles " \
            f"({session.time:.1f} s simulated)"
        if record is not None:
            done += f"; recording saved: {record}"
        typer.echo(f"robias serve: {done}", err=True)
