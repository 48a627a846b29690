"""``robias guide ...``: a tour guide at the command line, a client of ``robias serve`` or of
``robias console --listen``. Exit codes as ``robias goto``: 0 OK, 1 ERROR, 2 bad usage or no
server (or a request the server refused, such as ``busy``)."""

from __future__ import annotations

import json
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import typer

from robias_console.commands._run import JSON_OPTION, fail
from robias_console.commands.serve import SOCKET_OPTION

guide_app = typer.Typer(
    name="guide", no_args_is_help=True,
    help="Play the tour guide over the local socket of `robias serve` or `robias console "
    "--listen`: goto, resume, status, stop, tour. Exit 0 OK, 1 ERROR, 2 bad usage or no server.")

PROCEED = {"continue": True, "c": True, "yes": True, "true": True,
           "abort": False, "a": False, "no": False, "false": False}


@contextmanager
def _client(socket_path: Path | None):
    from robias_console.guide.client import GuideClient, GuideError, GuideUnavailable

    try:
        with GuideClient(socket_path) as client:
            yield client
    except GuideUnavailable as exc:
        fail(str(exc))
    except GuideError as exc:
        fail(f"the server refused: {exc.message}" +
             (f" ({json.dumps(exc.data)})" if exc.data is not None else ""))


@contextmanager
def _progress(socket_path: Path | None, what: str):
    """On a terminal, a status line (state, waypoint, simulated time) while a call blocks:
    a second connection asks ``status`` twice a second."""
    from rich.console import Console

    err = Console(stderr=True)
    if not err.is_terminal:
        yield lambda text: None
        return
    import threading

    from robias_console.guide.client import GuideClient, GuideError, GuideUnavailable

    done, label = threading.Event(), [what]

    def poll(status) -> None:
        try:
            with GuideClient(socket_path, timeout_s=5) as c:
                while not done.wait(0.5):
                    s = c.status()
                    wp = f", to point {s['waypoint']}" if s.get("waypoint") else ""
                    status.update(f"{label[0]}: {s['state']}{wp}, {s['time']:.0f} s simulated")
        except (GuideUnavailable, GuideError):
            pass

    with err.status(what) as status:
        t = threading.Thread(target=poll, args=(status,), daemon=True)
        t.start()
        try:
            yield lambda text: label.__setitem__(0, text)
        finally:
            done.set()
            t.join(2)


def _line(what: str, answer: dict) -> str:
    return f"{what}: {answer['outcome']} ({answer['reason']}) -- \"{answer['message']}\""


def _answer(what: str, answer: dict, as_json: bool) -> None:
    typer.echo(json.dumps(answer) if as_json else _line(what, answer))
    raise typer.Exit(0 if answer["outcome"] == "OK" else 1)


@guide_app.command("goto")
def goto_cmd(station: int = typer.Argument(..., help="Station number (2..31)."),
             socket_path: Path = SOCKET_OPTION, as_json: bool = JSON_OPTION) -> None:
    """GoTo(STATION); answers when the navigation ends.

    Exit 0 OK, 1 ERROR, 2 no server or busy.
    """
    with _client(socket_path) as c, _progress(socket_path, f"GoTo({station})"):
        answer = c.goto(station)
    _answer(f"GoTo({station})", answer, as_json)


@guide_app.command("resume")
def resume_cmd(action: str = typer.Argument(..., help="continue or abort."),
               socket_path: Path = SOCKET_OPTION, as_json: bool = JSON_OPTION) -> None:
    """Resume(continue | abort) after an ERROR; answers when that navigation ends.

    Abort answers ERROR "aborted". Exit 0 OK, 1 ERROR, 2 bad usage, no server, nothing to resume.
    """
    proceed = PROCEED.get(action.lower())
    if proceed is None:
        fail(f"resume takes `continue` or `abort`, not {action!r}")
    with _client(socket_path) as c, _progress(socket_path, f"Resume({action})"):
        answer = c.resume(bool(proceed))
    _answer(f"Resume({'continue' if proceed else 'abort'})", answer, as_json)


def status_text(s: dict) -> str:
    pose = s.get("pose")
    where = "-" if pose is None else \
        f"{pose['x_mm']:.0f} {pose['y_mm']:.0f} mm, {pose['theta_deg']:.1f} deg"
    last = s.get("last_outcome")
    lines = [f"state      {s['state']}" + (f" (target {s['target']})"
                                            if s.get("target") is not None else ""),
             f"waypoint   {s['waypoint'] if s.get('waypoint') is not None else '-'}"
             + (f"  sequence {' '.join(map(str, s['sequence']))}" if s.get("sequence") else ""),
             f"estimate   {where}",
             f"time       {s['time']:.1f} s simulated (cycle {s['cycle']})",
             "last       " + (_line(f"station {last['station']}", last) if last else "-")]
    return "\n".join(lines)


@guide_app.command("status")
def status_cmd(socket_path: Path = SOCKET_OPTION, as_json: bool = JSON_OPTION) -> None:
    """State, target, waypoint, pose estimate and simulated time, at once.

    Exit 0, or 2 with no server.
    """
    with _client(socket_path) as c:
        s = c.status()
    typer.echo(json.dumps(s) if as_json else status_text(s))


@guide_app.command("stop")
def stop_cmd(socket_path: Path = SOCKET_OPTION, as_json: bool = JSON_OPTION) -> None:
    """End the running navigation: its GoTo answers ERROR "stopped by operator".

    Exit 0 (also when nothing was running), 2 with no server.
    """
    with _client(socket_path) as c:
        r = c.stop()
    if as_json:
        typer.echo(json.dumps(r))
    elif r["stopped"]:
        typer.echo(f"stopped the navigation to station {r.get('target')} (was {r['state']})")
    else:
        typer.echo(f"nothing to stop: the navigator is {r['state']}")


@guide_app.command("tour")
def tour_cmd(
    stations: list[int] = typer.Argument(..., help="Stations to visit, in order."),
    socket_path: Path = SOCKET_OPTION,
    as_json: bool = JSON_OPTION,
    on_error: str = typer.Option("stop", "--on-error", help="After an ERROR: stop the tour "
                                 "(Resume(abort)), resume (Resume(continue) after "
                                 "--resume-after), or skip to the next station."),
    resume_after: float = typer.Option(10.0, "--resume-after", min=0.0,
                                       help="Wall seconds to wait before Resume(continue), "
                                       "while the guide asks the visitors for help."),
    max_resumes: int = typer.Option(3, "--max-resumes", min=0,
                                    help="Resume(continue) at most this often per station."),
) -> None:
    """Play the thesis' tour guide: GoTo each station, on ERROR tell the visitors, Resume.

    After an ERROR the guide says the visitor message and does what --on-error says.
    One line per station (a JSON list with --json).
    Exit 0 when every station was reached, 1 when one was not, 2 for bad usage or no server.
    """
    from robias_console.guide.tour import ON_ERROR, run_tour

    if on_error not in ON_ERROR:
        fail(f"--on-error must be one of {', '.join(ON_ERROR)}, not {on_error!r}")
    say: Callable[[str], None] = (lambda text: None) if as_json else \
        (lambda text: typer.echo(f"  guide to the visitors: \"{text}\""))

    with _client(socket_path) as c, \
            _progress(socket_path, f"tour: leg 1 of {len(stations)}") as show:
        done: list = []

        def leg_done(leg) -> None:
            done.append(leg)
            if not as_json:
                typer.echo(_line(f"GoTo({leg.station})", leg.to_dict()) +
                           (f" after {leg.resumes} resume(s)" if leg.resumes else ""))
            show(f"tour: leg {len(done) + 1} of {len(stations)}")

        legs = run_tour(c, stations, on_error=on_error, resume_after_s=resume_after,
                        max_resumes=max_resumes, say=say, on_leg=leg_done)
    reached = sum(leg.ok for leg in legs)
    if as_json:
        typer.echo(json.dumps([leg.to_dict() for leg in legs], indent=2))
    else:
        typer.echo(f"tour: {reached} of {len(stations)} station(s) reached")
    raise typer.Exit(0 if reached == len(stations) else 1)


def register(app: typer.Typer) -> None:
    app.add_typer(guide_app, name="guide")
