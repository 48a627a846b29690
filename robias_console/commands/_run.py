"""What ``robias goto`` and ``robias tour`` share: options, loading a session, recording."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from robias_console.paths import default_map_dir

if TYPE_CHECKING:  # the navigator and the simulator load when a session opens, not before:
    # `robias guide` and `robias serve --help` import this module for its options
    from robias_console.session import Session

MAP_OPTION = typer.Option(None, "--map", help="Map folder with *.wld and interpoints.txt "
                          "\\[default: the embedded IAS floor].", file_okay=False)
SCENARIO_OPTION = typer.Option(None, "--scenario", help="Scenario TOML file, or the name of "
                               "one in the map's scenarios/ folder (e.g. nominal).")
MAX_SEED = 2**63 - 1
SEED_OPTION = typer.Option(None, "--seed", min=0, max=MAX_SEED,
                           help="Seed of the simulation (0 .. 2**63-1) "
                           "\\[default: the scenario's].")
JSON_OPTION = typer.Option(False, "--json", help="Print one JSON object instead of a summary.")
RECORD_OPTION = typer.Option(None, "--record", help="Record the session to this MCAP file "
                             "(written as FILE.partial, renamed when closed; an existing FILE "
                             "is kept unless --force).", dir_okay=False)
FORCE_OPTION = typer.Option(False, "--force", help="Let --record replace an existing file "
                            "(never a file of the map or the scenario).")
NO_LOC_OPTION = typer.Option(False, "--no-localization",
                             help="Switch localization off (to see odometry drift).")
FOXGLOVE_OPTION = typer.Option(None, "--foxglove", metavar="[HOST:PORT]",
                               help="Stream the session live to Foxglove over its WebSocket "
                               "protocol (ws://127.0.0.1:8765 when no address is given; "
                               "headless runs then go at real time).")
ROBOT_OPTION = typer.Option(None, "--robot", metavar="ADDRESS",
                            help="Drive a Pioneer over ARCOS instead of our simulator: "
                            "tcp:HOST:PORT (AMRISim, MobileSim) or a serial port "
                            "/dev/ttyS0[:BAUD] (9600 by default). Exit 3 when no robot "
                            "answers there. See docs/arcos.md.")
MAX_LEG_S = 86_400.0
"""The largest ``--max-time`` (simulated seconds: one day)."""


def finite_between(lo: float, hi: float):
    """A Typer/Click callback that accepts a finite number in ``[lo, hi]`` (not inf, nan)."""

    def check(ctx: typer.Context, param: typer.CallbackParam, value: float | None):
        if value is not None and not (math.isfinite(value) and lo <= value <= hi):
            raise typer.BadParameter(f"{value!r} is not a finite number of seconds between "
                                     f"{lo:g} and {hi:g}")
        return value
    return check


MAX_TIME_OPTION = typer.Option(900.0, "--max-time", help="Give up a leg (resumes included) "
                               "after this many simulated seconds (1 .. 86400).",
                               callback=finite_between(1.0, MAX_LEG_S))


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
    from core.navigator import NavConfig
    from robias_console.session import Session, SessionError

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


def say(message: str) -> None:
    """``robias: MESSAGE`` on stderr; quietly nothing when stderr is gone (SIGHUP)."""
    try:
        typer.echo(f"robias: {message}", err=True)
    except OSError:
        pass


@contextmanager
def headless_run(session: Session, record: Path | None, force: bool = False,
                 foxglove: str | None = None) -> Iterator[None]:
    """Run legs on ``session``: recorded to ``record`` when given (closed whatever happens,
    see :mod:`robias_console.recording.target` for which files it refuses), streamed live to
    Foxglove at real time when ``foxglove`` (an address) is given; a navigation that
    does not end in time is an ERROR (exit 1) with its message. Ctrl-C, SIGTERM and SIGHUP
    stop the run, close the recording and exit 128 + the signal number (130, 143, 129). A
    driven robot (``--robot``) is stopped and let go first, whatever ends the run."""
    from core.tourguide import NavigationTimeout
    from robias_console.signals import Interrupted, exit_code, interrupts_as_exceptions

    with interrupts_as_exceptions() as guard:
        recorder = None
        interrupted: KeyboardInterrupt | None = None
        try:
            if record is not None:
                from robias_console.recording.writer import Recorder

                scenario = Path(session.scenario.source) if session.scenario.source else None
                try:
                    recorder = Recorder(record, session.meta, world=session.world,
                                        waypoints=session.waypoints, force=force,
                                        protect=[scenario] if scenario else [])
                except OSError as exc:
                    fail(f"{record}: cannot write the recording: {exc.strerror or exc}"
                         if exc.strerror else str(exc))

                session.add_listener(recorder.write)
            # a signal waits for the cycle's end: no cycle is recorded in part, and none
            # lands in the middle of compiled code (a numba dispatcher loading its cache
            # turns an exception raised there into a SystemError)
            session.cycle_section = guard.critical
            with foxglove_live(session, foxglove, pace=1.0):
                yield
        except NavigationTimeout as exc:
            fail(str(exc), 1)
        except KeyboardInterrupt as exc:
            interrupted = exc
        finally:
            session.cycle_section = nullcontext
            session.close()  # a driven robot: motors stopped, CLOSE sent, link closed
            if recorder is not None:
                try:
                    with guard.critical(raise_after=False):
                        recorder.close(session.outcomes)
                except OSError as exc:
                    say(f"error: {exc}")
                    raise typer.Exit(2) from None
        if interrupted is None and guard.signal is not None:  # came while closing
            interrupted = Interrupted(guard.signal)
        if interrupted is not None:
            name = interrupted.name if isinstance(interrupted, Interrupted) else "SIGINT"
            kept = f"; the recording {record} is closed ({recorder.cycles} cycles)" \
                if recorder is not None else ""
            if getattr(session.sim, "close", None) is not None:
                kept += "; the robot was stopped"
            say(f"interrupted by {name} at {session.time:.1f} s simulated{kept}")
            raise typer.Exit(exit_code(interrupted))


@contextmanager
def foxglove_live(session: Session | None, address: str | None,
                  pace: float | None = None) -> Iterator[None]:
    """Stream ``session`` live to Foxglove at ``address`` while the block runs (nothing
    when ``address`` is None); a bad address or a busy port is a usage error (exit 2)."""
    if address is None:
        yield
        return
    if session is None:
        fail("--foxglove needs a live session: not a replay alone, nor a map whose "
             "interpoints.txt has errors")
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
