"""``robias web``: the operator console in a browser (textual-serve), for operators without
an SSH client."""

from __future__ import annotations

import errno
import socket
from pathlib import Path

import typer

from robias_console.commands._run import MAP_OPTION, SCENARIO_OPTION, SEED_OPTION, fail


def register(app: typer.Typer) -> None:
    @app.command("web")
    def web_cmd(
        port: int = typer.Option(8000, "--port", min=1, max=65535, help="Port to serve on."),
        host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on; "
                                 "0.0.0.0 opens the console to the network (no login)."),
        map_dir: Path = MAP_OPTION,
        scenario: str = SCENARIO_OPTION,
        seed: int = SEED_OPTION,
    ) -> None:
        """Serve the operator console at http://HOST:PORT until Ctrl+C.

        Every browser that opens the page gets its own console (own session, own robot).
        Exit 0 after Ctrl+C, 2 when the port is taken or the options are wrong.
        """
        from robias_console.interop.web import make_server

        args: list[str] = []
        if map_dir is not None:
            args += ["--map", str(map_dir.resolve())]
        if scenario is not None:
            args += ["--scenario", str(Path(scenario).resolve()) if Path(scenario).exists()
                     else scenario]
        if seed is not None:
            args += ["--seed", str(seed)]
        try:  # say so now rather than in an aiohttp traceback
            with socket.create_server((host, port)):
                pass
        except OSError as exc:
            why = "the port is in use" if exc.errno == errno.EADDRINUSE else exc.strerror
            fail(f"cannot serve on {host}:{port}: {why}")
        typer.echo(f"RobIAS console on http://{host}:{port} (Ctrl+C to stop)", err=True)
        make_server(args, host, port).serve()
