"""What ``robias goto`` and ``robias tour`` share: options, loading a session, recording."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import typer

from core.navigator import NavConfig
from core.tourguide import NavigationTimeout
from robias_console.paths import default_map_dir
from robias_console.session import Session, SessionError

MAP_OPTION = typer.Option(None, "--map", help="Map folder with *.wld and interpoints.txt "
                          "\\[default: the embedded IAS floor].", file_okay=False)
SCENARIO_OPTION = typer.Option(None, "--scenario", help="Scenario TOML file, or the name of "
                               "one in the map's scenarios/ folder (e.g. nominal).")
SEED_OPTION = typer.Option(None, "--seed", min=0, help="Seed of the simulation (0 or more) "
                           "\\[default: the scenario's].")
JSON_OPTION = typer.Option(False, "--json", help="Print one JSON object instead of a summary.")
RECORD_OPTION = typer.Option(None, "--record", help="Record the session to this MCAP file.",
                             dir_okay=False)
NO_LOC_OPTION = typer.Option(False, "--no-localization",
                             help="Switch localization off (to see odometry drift).")
FOXGLOVE_OPTION = typer.Option(None, "--foxglove", metavar="[HOST:PORT]",
                               help="Stream the session live to Foxglove over its WebSocket "
                               "protocol (ws://127.0.0.1:8765 when no address is given; "
                               "headless runs then go at real time).")
MAX_TIME_OPTION = typer.Option(900.0, "--max-time", help="Give up a leg after this many "
                               "simulated seconds.", min=1.0)


def fail(message: str, code: int = 2) -> None:
    typer.echo(f"robias: error: {message}", err=True)
    raise typer.Exit(code)


def resolve_scenario(map_dir: Path, scenario: str | None) -> Path | None:
    if scenario is None:
        return None
    path = Path(scenario)
    if path.exists() or path.suffix == ".toml" or "/" in scenario:
        return path
    candidate = map_dir / "scenarios" / f"{scenario}.toml"
    if candidate.exists():
        return candidate
    names = sorted(p.stem for p in (map_dir / "scenarios").glob("*.toml"))
    fail(f"no scenario file {scenario!r}; the map has: {', '.join(names) or 'none'}")
    return None


def open_session(map_dir: Path | None, scenario: str | None, seed: int | None,
                 no_localization: bool) -> Session:
    md = map_dir if map_dir is not None else default_map_dir()
    config = NavConfig(localization=False) if no_localization else NavConfig()
    try:
        return Session(md, resolve_scenario(md, scenario), seed, config)
    except SessionError as exc:
        fail(str(exc))
        raise  # unreachable: fail() exits


@contextmanager
def headless_run(session: Session, record: Path | None,
                 foxglove: str | None = None) -> Iterator[None]:
    """Run legs on ``session``: recorded to ``record`` when given (closed whatever happens),
    streamed live to Foxglove at real time when ``foxglove`` (an address) is given; a
    navigation that does not end in time is an ERROR (exit 1) with its message."""
    recorder = None
    if record is not None:
        from robias_console.recording.writer import Recorder

        try:
            recorder = Recorder(record, session.meta)
        except OSError as exc:
            fail(f"{record}: cannot write the recording: {exc.strerror or exc}")
        session.add_listener(recorder.write)
    try:
        with foxglove_live(session, foxglove, pace=1.0):
            yield
    except NavigationTimeout as exc:
        fail(str(exc), 1)
    finally:
        if recorder is not None:
            recorder.close(session.outcomes)


@contextmanager
def foxglove_live(session: Session | None, address: str | None,
                  pace: float | None = None) -> Iterator[None]:
    """Stream ``session`` live to Foxglove at ``address`` while the block runs (nothing
    when ``address`` is None); a bad address or a busy port is a usage error (exit 2)."""
    if address is None:
        yield
        return
    if session is None:
        fail("--foxglove needs a live session (leave out --replay, or give --map)")
    from robias_console.interop.foxglove_live import LiveError, attach_live

    try:
        live = attach_live(session, address, pace=pace)
    except LiveError as exc:
        fail(str(exc))
    typer.echo(f"Foxglove live: {live.url}" + (" (real time)" if pace == 1.0 else ""),
               err=True)
    try:
        yield
    finally:
        live.close()


def fmt(x: float | None, spec: str, unit: str = "") -> str:
    """``x`` in format ``spec`` followed by ``unit``, or ``-`` when it is missing (None, NaN:
    the station is not in the waypoint file)."""
    return "-" if x is None or math.isnan(x) else f"{x:{spec}}{unit}"
