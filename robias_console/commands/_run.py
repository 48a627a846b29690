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
ROBOT_OPTION = typer.Option(None, "--robot", metavar="ADDRESS",
                            help="Drive a Pioneer over ARCOS instead of our simulator: "
                            "tcp:HOST:PORT (AMRISim, MobileSim) or a serial port "
                            "/dev/ttyS0[:BAUD] (9600 by default). Exit 3 when no robot "
                            "answers there. See docs/arcos.md.")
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


NO_ROBOT_EXIT = 3
"""Exit code when nothing answers at ``--robot ADDRESS`` (2 stays bad usage or files)."""


def open_robot(address: str):
    """Connect to the robot at ``address`` (``--robot``) or exit: 2 for an address that is
    not one, 3 when no robot answers there."""
    from robias_console.arcos import AddressError, ArcosRobot, RobotError

    try:
        return ArcosRobot(address)
    except AddressError as exc:
        fail(str(exc))
    except RobotError as exc:
        fail(str(exc), NO_ROBOT_EXIT)


def open_session(map_dir: Path | None, scenario: str | None, seed: int | None,
                 no_localization: bool, robot: str | None = None) -> Session:
    """The session of a command: our simulator, or the robot at ``robot`` (an address)."""
    md = map_dir if map_dir is not None else default_map_dir()
    config = NavConfig(localization=False) if no_localization else NavConfig()
    if robot is not None and scenario is not None:
        fail("--scenario places doors, obstacles and people in our simulator; a robot's "
             "world is its own: leave out --scenario with --robot")
    try:
        scenario_path = resolve_scenario(md, scenario)
        driven = open_robot(robot) if robot is not None else None
        try:
            return Session(md, scenario_path, seed, config, robot=driven)
        except BaseException:
            if driven is not None:
                driven.close()
            raise
    except SessionError as exc:
        fail(str(exc))
        raise  # unreachable: fail() exits


@contextmanager
def headless_run(session: Session, record: Path | None) -> Iterator[None]:
    """Run legs on ``session``: recorded to ``record`` when given (closed whatever happens);
    a navigation that does not end in time is an ERROR (exit 1) with its message. A driven
    robot is stopped and let go whatever happens (also on SIGINT, SIGTERM and SIGHUP:
    exit 130)."""
    from robias_console.arcos.signals import signals_raise

    recorder = None
    if record is not None:
        from robias_console.recording.writer import Recorder

        try:
            recorder = Recorder(record, session.meta)
        except OSError as exc:
            fail(f"{record}: cannot write the recording: {exc.strerror or exc}")
        session.add_listener(recorder.write)
    try:
        with signals_raise():
            yield
    except NavigationTimeout as exc:
        fail(str(exc), 1)
    except KeyboardInterrupt:
        session.close()
        fail("interrupted: the robot was stopped", 130)
    finally:
        session.close()
        if recorder is not None:
            recorder.close(session.outcomes)


def fmt(x: float | None, spec: str, unit: str = "") -> str:
    """``x`` in format ``spec`` followed by ``unit``, or ``-`` when it is missing (None, NaN:
    the station is not in the waypoint file)."""
    return "-" if x is None or math.isnan(x) else f"{x:{spec}}{unit}"
