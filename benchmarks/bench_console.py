"""Console figures: cost of drawing a map frame, and CPU use of the console at 1x speed.

    .venv/bin/python benchmarks/bench_console.py            # all figures
    .venv/bin/python benchmarks/bench_console.py --cpu-seconds 10

1. Map frame: :func:`robias_console.tui.overlays.render_map` (every layer drawn, then turned into
   Textual strips, i.e. what the map panel does when its view changes) for a panel of 80x24 and
   200x60 cells, ASCII and Braille, at the default zoom (0.25 m per cell, following the robot)
   and fitted to the whole floor (all 153 walls in view); CPU time (``time.process_time``), so
   that other work on the machine does not count. The views are real ones: the embedded
   simulator on its way to station 5, cycle after cycle, with a laser scan, sonar, the plan
   and its circles; one panel draws them in turn, its caches warm (the walls' raster of a view
   that did not move, the strips of rows that did not change).
2. CPU at 1x: the whole app headless (Textual's ``run_test``) for N wall seconds, GoTo 5 at real
   time; process CPU time / wall time.
3. Bandwidth (``--pty``): ``robias console`` in a pseudo-terminal of 80x24 and 200x60, as over
   SSH; the bytes it writes per second, after a warm-up, while idle (running, robot at rest),
   paused (``--paused``), and driving to station 5 at 1x. ``--python`` runs another checkout's
   console (``PYTHONPATH`` of the caller is kept), to measure before and after a change.
"""

from __future__ import annotations

import argparse
import asyncio
import fcntl
import gc
import os
import pty
import select
import signal
import statistics
import struct
import sys
import termios
import time

from robias_console.session import Session
from robias_console.tui.overlays import MapStyle, render_map
from robias_console.tui.view import ViewBuilder

FRAME_GOAL_MS = 5.0
"""Issue 15: a Braille map frame at 200x60 in at most 5 ms."""


def real_views(frames: int):
    """The embedded simulator on its way to station 5: after 15 s (in the corridor, laser and
    sonar on walls and doors), the views of ``frames`` consecutive cycles."""
    s = Session()
    s.goto(5)
    b = ViewBuilder()
    for _ in range(150):
        b.update(s.step())
    views = []
    for _ in range(frames):
        b.update(s.step())
        views.append(b.view)
    return s, views


def bench_frames(frames: int) -> list[tuple]:
    """Each panel size, mode and zoom: the CPU time (ms) of a frame, drawing the views of
    consecutive cycles one after the other into one panel (its caches warm, as in the
    console: what did not move is not redrawn)."""
    s, views = real_views(frames)
    gc.collect()
    gc.freeze()  # as the console does once it has started
    world, wp = s.world, s.waypoints
    out = []
    for w, h in ((80, 24), (200, 60)):
        for braille in (False, True):
            for zoom in ("0.25 m/cell", "whole floor"):
                style = MapStyle()
                times = []
                for k, view in enumerate([views[0], *views]):
                    if zoom == "whole floor":
                        scale = max(world.width / w, world.height / (2 * h)) * 1.02
                        center = (world.width / 2, world.height / 2)
                    else:
                        scale, center = 0.25, (view.estimate.x, view.estimate.y)
                    t0 = time.process_time()
                    render_map(world, wp, view, w, h, center=center, scale=scale,
                               braille=braille, style=style)
                    if k:  # the first frame warms the door cache, as the panel does
                        times.append((time.process_time() - t0) * 1000)
                times.sort()
                out.append((f"{w}x{h}", "braille" if braille else "ascii", zoom,
                            statistics.median(times), times[int(0.95 * (len(times) - 1))],
                            times[-1]))
    return out


async def _cpu(seconds: float) -> tuple[float, float, int, int]:
    from robias_console.tui.app import ConsoleApp

    app = ConsoleApp(Session(), start_paused=False)
    async with app.run_test(size=(120, 40)) as pilot:
        app.goto(5)
        await pilot.pause(0.2)
        c0, w0, n0, f0 = time.process_time(), time.perf_counter(), app.cycles_run, \
            app.map.frames_drawn
        await asyncio.sleep(seconds)
        c1, w1 = time.process_time(), time.perf_counter()
        return (c1 - c0) / (w1 - w0), w1 - w0, app.cycles_run - n0, app.map.frames_drawn - f0


def _drain(fd: int, seconds: float) -> int:
    """Read everything the child writes for ``seconds``; returns the byte count."""
    end, n = time.monotonic() + seconds, 0
    while (left := end - time.monotonic()) > 0:
        ready, _, _ = select.select([fd], [], [], left)
        if ready:
            try:
                n += len(os.read(fd, 65536))
            except OSError:  # the child has gone
                break
    return n


def pty_bytes(cols: int, rows: int, case: str, seconds: float, python: str,
              warmup_s: float = 6.0) -> float:
    """Bytes per second ``robias console`` writes to a ``cols`` x ``rows`` pty in ``case``
    (``idle``, ``paused`` or ``driving``), measured over ``seconds`` after ``warmup_s``."""
    argv = [python, "-c", "from robias_console.cli import main; main()", "console"]
    if case == "paused":
        argv.append("--paused")
    pid, fd = pty.fork()
    if pid == 0:  # the child: a terminal of that size, as an SSH client would set it
        fcntl.ioctl(0, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        os.environ.update(TERM="xterm-256color", COLUMNS=str(cols), LINES=str(rows))
        os.execvp(argv[0], argv)
    try:
        fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        _drain(fd, warmup_s)
        if case == "driving":
            os.write(fd, b"g")
            _drain(fd, 1.0)
            os.write(fd, b"5\r")
            _drain(fd, 2.0)
        return _drain(fd, seconds) / seconds
    finally:
        os.kill(pid, signal.SIGTERM)
        _drain(fd, 0.5)
        os.waitpid(pid, 0)
        os.close(fd)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--cpu-seconds", type=float, default=10.0)
    ap.add_argument("--pty", action="store_true", help="measure only the bytes per second "
                    "written to a pseudo-terminal")
    ap.add_argument("--pty-seconds", type=float, default=10.0)
    ap.add_argument("--python", default=sys.executable,
                    help="the Python that runs the console (default: this one)")
    args = ap.parse_args()
    if args.pty:
        print(f"bytes per second written to the terminal, over {args.pty_seconds:g} s")
        for cols, rows in ((80, 24), (200, 60)):
            for case in ("idle", "paused", "driving"):
                bps = pty_bytes(cols, rows, case, args.pty_seconds, args.python)
                print(f"  {cols}x{rows:<3} {case:8} {bps / 1024:8.2f} KiB/s", flush=True)
        return
    print(f"map frame (render_map: all layers + strips), CPU ms (time.process_time) over "
          f"{args.frames} consecutive cycles")
    print(f"  {'panel':8} {'mode':8} {'zoom':12} {'median':>7} {'p95':>7} {'max':>7}")
    for size, mode, zoom, med, p95, mx in bench_frames(args.frames):
        goal = f"  (goal {FRAME_GOAL_MS:g})" if size == "200x60" and mode == "braille" else ""
        print(f"  {size:8} {mode:8} {zoom:12} {med:7.2f} {p95:7.2f} {mx:7.2f}{goal}")
    share, wall, cycles, frames = asyncio.run(_cpu(args.cpu_seconds))
    print(f"console at 1x, headless 120x40, GoTo 5: CPU {share * 100:.1f} % of one core over "
          f"{wall:.1f} s wall ({cycles} cycles = {cycles / wall:.1f} cycles/s, "
          f"{frames} map frames = {frames / wall:.1f} frames/s)")


if __name__ == "__main__":
    main()
