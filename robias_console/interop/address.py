"""Where a live server listens: ``HOST:PORT`` on the command line (no Foxglove import
here, so that the command line starts fast).

Examples
--------
>>> parse_address(None), parse_address("0.0.0.0:9000"), parse_address("9001")
(('127.0.0.1', 8765), ('0.0.0.0', 9000), ('127.0.0.1', 9001))
"""

from __future__ import annotations

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class LiveError(Exception):
    """The live stream cannot start (bad address, port in use)."""


def parse_address(text: str | None) -> tuple[str, int]:
    """``HOST:PORT``, ``HOST``, ``PORT`` or ``:PORT`` (None: 127.0.0.1:8765).

    Raises
    ------
    LiveError
        When the port is not a number in 0..65535 (0: any free port).
    """
    if text is None or not text.strip():
        return DEFAULT_HOST, DEFAULT_PORT
    t = text.strip()
    host, sep, port = t.rpartition(":")
    if not sep:
        host, port = ("", t) if t.isdigit() else (t, str(DEFAULT_PORT))
    host = host.strip("[]") or DEFAULT_HOST
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise LiveError(f"--foxglove {text!r}: expected HOST:PORT with a port 0..65535, "
                        f"e.g. 127.0.0.1:8765")
    return host, int(port)


def optional_address(argv: list[str], option: str = "--foxglove",
                     default: str = f"{DEFAULT_HOST}:{DEFAULT_PORT}") -> list[str]:
    """Give ``option`` its optional value on a command line: ``--foxglove`` followed by a
    word without a colon (or by nothing) becomes ``--foxglove=127.0.0.1:8765``; an address
    is written ``HOST:PORT`` or ``:PORT``. (Typer has no options with an optional value.)

    >>> optional_address(["tour", "--foxglove", "2", "3"])
    ['tour', '--foxglove=127.0.0.1:8765', '2', '3']
    >>> optional_address(["goto", "2", "--foxglove", ":9000"])
    ['goto', '2', '--foxglove', ':9000']
    """
    out = list(argv)
    for i, tok in enumerate(out):
        if tok == "--":
            break
        if tok == option and (i + 1 == len(out) or ":" not in out[i + 1]
                              or out[i + 1].startswith("-")):
            out[i] = f"{option}={default}"
    return out
