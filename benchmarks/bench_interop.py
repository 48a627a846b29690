"""Exports, import and the live Foxglove stream, on the IAS floor: times, sizes, bandwidth.

- export times (map already loaded and checked; loading it is timed on its own line) and
  the size of every file written: ARIA ``.map``, ROS ``.pgm`` + ``.yaml`` at 0.05 m, Nav2
  route GeoJSON;
- import time of the exported ARIA map back into a world and waypoint file (parse,
  convert, and the self-check the import does), and the sizes of what it writes;
- what streaming live costs the session loop per cycle;
- the live stream's bandwidth at 1x: a GoTo(2) streamed at real time for ``--seconds``
  wall seconds to a WebSocket client subscribed to every channel, counting the bytes of
  the frames it receives (payloads plus the protocol's 13-byte message header; the
  WebSocket's own framing adds 2-10 bytes a message on top).

Run: ``.venv/bin/python benchmarks/bench_interop.py [--seconds 20] [--aria-map F.map]``
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from robias_console.interop.aria import aria_from_map, map_from_aria
from robias_console.interop.aria_file import format_aria, parse_aria
from robias_console.interop.foxglove_live import attach_live
from robias_console.interop.nav2_route import route_from_waypoints
from robias_console.interop.ros_map import occupancy, pgm_bytes, yaml_text
from robias_console.mapfiles import load_map
from robias_console.session import Session


def timeit(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Median and best time of ``fn`` in milliseconds."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(times), min(times)


def import_other(path: Path) -> None:
    text = path.read_text(encoding="latin-1")
    m = parse_aria(text)
    med, best = timeit(lambda: map_from_aria(parse_aria(text), path.name), 5)
    imported = map_from_aria(m, path.name)
    print(f"import aria {path.name} ({len(m.lines)} lines, {len(m.points)} points, "
          f"{len(text.encode('latin-1')):,} B): {med:.1f} ms median ({best:.1f} best); "
          f"world {len(imported.world_text.encode()):,} B")


def files_and_times() -> None:
    med, best = timeit(lambda: load_map(None), 5)
    print(f"load + check the IAS map          {med:8.1f} ms median ({best:.1f} best)")
    files = load_map(None)
    out = Path(tempfile.mkdtemp(prefix="bench-interop-"))

    aria_text = format_aria(aria_from_map(files))
    med, best = timeit(lambda: format_aria(aria_from_map(files)), 20)
    (out / "Ias.map").write_text(aria_text)
    print(f"export aria                       {med:8.1f} ms median ({best:.1f} best)  "
          f"Ias.map {len(aria_text.encode()):,} B")

    def ros():
        grid = occupancy(files.world, 0.05)
        return pgm_bytes(grid), yaml_text("Ias.pgm", 0.05)

    pgm, yml = ros()
    med, best = timeit(ros, 10)
    print(f"export ros-map (0.05 m)           {med:8.1f} ms median ({best:.1f} best)  "
          f"Ias.pgm {len(pgm):,} B, Ias.yaml {len(yml):,} B")

    def route():
        return json.dumps(route_from_waypoints(files.waypoints, "Ias"), indent=1) + "\n"

    geo = route()
    med, best = timeit(route, 20)
    print(f"export nav2-route                 {med:8.1f} ms median ({best:.1f} best)  "
          f"Ias.geojson {len(geo.encode()):,} B")

    imported = map_from_aria(parse_aria(aria_text), "Ias.map")
    med, best = timeit(lambda: map_from_aria(parse_aria(aria_text), "Ias.map"), 20)
    print(f"import aria (the exported map)    {med:8.1f} ms median ({best:.1f} best)  "
          f"Ias.wld {len(imported.world_text.encode()):,} B, interpoints.txt "
          f"{len(imported.interpoints_text.encode()):,} B")


async def _count(url: str, seconds: float, session: Session) -> tuple[int, int, float]:
    from websockets.asyncio.client import connect

    async with connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None) as ws:
        await ws.recv()  # serverInfo
        adv = json.loads(await ws.recv())
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": c["id"]} for i, c in enumerate(adv["channels"])]}))
        await asyncio.sleep(0.3)
        received = frames = 0
        loop = asyncio.get_running_loop()
        t0 = time.monotonic()
        stepping = loop.run_in_executor(None, session.run_for, seconds)
        ended: list[float] = []
        stepping.add_done_callback(lambda _: ended.append(time.monotonic()))
        while True:
            try:
                data = await asyncio.wait_for(ws.recv(), 0.5)
            except TimeoutError:
                if stepping.done():
                    break
                continue
            if isinstance(data, bytes) and data[:1] == b"\x01":
                received += len(data)
                frames += 1
        await stepping
        return received, frames, ended[0] - t0


def bandwidth(seconds: float) -> None:
    session = Session()
    live = attach_live(session, "127.0.0.1:0", pace=1.0)
    session.goto(2)
    try:
        received, frames, wall = asyncio.run(_count(live.url, seconds, session))
    finally:
        live.close()
    sim = session.time
    print(f"live stream at 1x, GoTo(2), {sim:.0f} s simulated in {wall:.1f} s wall: "
          f"{received / wall / 1000:.1f} kB/s received ({frames / wall:.0f} messages/s); "
          f"payloads {live.bytes_sent / sim / 1000:.1f} kB per simulated second")


def live_cost(seconds: float = 30.0) -> None:
    """What streaming costs the session loop: ms per cycle of a GoTo(2), bare and live (no
    client connected: the messages are built and handed to the server all the same)."""
    costs = []
    for live in (False, True):
        session = Session()
        session.goto(2)
        stream = attach_live(session, "127.0.0.1:0") if live else None
        t0 = time.perf_counter()
        session.run_for(seconds)
        costs.append((time.perf_counter() - t0) / session.cycle * 1000.0)
        if stream is not None:
            stream.close()
    print(f"session cycle, GoTo(2), {seconds:.0f} s simulated: {costs[0]:.2f} ms bare, "
          f"{costs[1]:.2f} ms streaming live (+{costs[1] - costs[0]:.2f} ms)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0,
                    help="wall (= simulated) seconds of live stream to measure")
    ap.add_argument("--aria-map", type=Path, help="also time the import of this ARIA map "
                    "(e.g. AMRISim's AMROffice.map)")
    args = ap.parse_args()
    files_and_times()
    if args.aria_map:
        import_other(args.aria_map)
    live_cost()
    bandwidth(args.seconds)


if __name__ == "__main__":
    main()
