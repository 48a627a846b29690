"""The console in a browser: ``textual-serve`` serves a page with a terminal, and every
browser that opens it gets its own ``robias console`` process, driven over a websocket.

Each connection is a console of its own (its own session, simulator and recording): two
operators in two browsers do not share a robot. Listen on 127.0.0.1 unless told otherwise:
the page has no login, and whoever reaches it drives the console.

Examples
--------
>>> console_command(["--scenario", "nominal"])[-3:]
['console', '--scenario', 'nominal']
"""

from __future__ import annotations

import shlex
import sys

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000


def console_command(console_args: list[str]) -> list[str]:
    """The command line of the console process each connection starts: this Python, this
    robias, ``console`` and ``console_args``."""
    return [sys.executable, "-c", "from robias_console.cli import main; main()", "console",
            *console_args]


def make_server(console_args: list[str], host: str = DEFAULT_HOST, port: int = DEFAULT_PORT):
    """A ``textual_serve.server.Server`` for the console; ``.serve()`` runs it until Ctrl+C."""
    from textual_serve.server import Server

    return Server(shlex.join(console_command(console_args)), host=host, port=port,
                  title="RobIAS console")
