"""The tour-guide socket: round-trip latency of ``status``, and what serving a GoTo costs.

    python benchmarks/bench_guide.py [--status N] [--station S] [--reps R]

Starts ``robias serve --speed max`` on a private temporary socket and prints:

- ``status`` round trips (a raw socket client, one request at a time): median, p99 and max, in
  microseconds. They are measured twice: with the robot idle, and while another connection's
  GoTo makes the server step the simulation as fast as it goes. The second figure is what a
  guide waits for while the robot drives.
- GoTo(S) from the start pose, served over the socket against the same GoTo in-process
  (``core.tourguide.goto`` on a fresh ``Session``): wall seconds for each (median of R fresh
  runs) and the overhead of serving. The served GoTo is timed at the client, from the request
  sent to the answer read. Both runs must end on the same simulated time (the server at
  ``max`` is deterministic), or the figures are not compared.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from core import tourguide
from robias_console.session import Session

ROBIAS = str(Path(sys.executable).with_name("robias"))


class Raw:
    """A raw JSON-RPC client: one request at a time."""

    def __init__(self, path: Path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.connect(os.fspath(path))
        self.f = self.sock.makefile("rb")
        self.n = 0

    def call(self, method: str, params: dict | None = None) -> dict:
        self.n += 1
        msg = {"jsonrpc": "2.0", "id": self.n, "method": method}
        if params is not None:
            msg["params"] = params
        self.sock.sendall(json.dumps(msg).encode() + b"\n")
        while True:
            reply = json.loads(self.f.readline())
            if reply.get("id") == self.n:
                return reply

    def close(self) -> None:
        self.f.close()
        self.sock.close()


def start_server(path: Path) -> subprocess.Popen:
    proc = subprocess.Popen([ROBIAS, "serve", "--speed", "max", "--socket", str(path)],
                            stderr=subprocess.DEVNULL)
    end = time.monotonic() + 60
    while time.monotonic() < end:
        try:
            c = Raw(path)
            c.call("status")
            c.close()
            return proc
        except OSError:
            time.sleep(0.05)
    proc.kill()
    raise SystemExit(f"robias serve did not come up at {path}")


def stop_server(proc: subprocess.Popen) -> None:
    proc.terminate()
    proc.wait(30)


def percentile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))]


def status_latency(path: Path, n: int) -> list[float]:
    c = Raw(path)
    for _ in range(20):  # warm up
        c.call("status")
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        c.call("status")
        out.append(time.perf_counter() - t0)
    c.close()
    return out


def print_latency(label: str, xs: list[float]) -> None:
    us = [x * 1e6 for x in xs]
    print(f"  {label:34s} median {statistics.median(us):8.0f} us   p99 "
          f"{percentile(us, 0.99):8.0f} us   max {max(us):8.0f} us   (n={len(us)})")


def while_driving(path: Path, n: int) -> list[float]:
    """Status latencies measured while another connection's GoTo runs (back and forth)."""
    stop = threading.Event()

    def drive() -> None:
        c = Raw(path)
        stations = [10, 2]
        i = 0
        while not stop.is_set():
            c.call("goto", {"station": stations[i % 2]})
            i += 1
        c.close()

    t = threading.Thread(target=drive, daemon=True)
    t.start()
    c = Raw(path)
    while not c.call("status")["result"]["busy"]:
        time.sleep(0.001)
    out = []
    while len(out) < n:
        t0 = time.perf_counter()
        s = c.call("status")["result"]
        dt = time.perf_counter() - t0
        if s["busy"]:
            out.append(dt)
    stop.set()
    c.close()
    t.join(120)
    return out


def served_goto(tmp: Path, station: int) -> tuple[float, float]:
    path = tmp / f"goto{time.monotonic_ns()}.sock"
    proc = start_server(path)
    try:
        c = Raw(path)
        t0 = time.perf_counter()
        answer = c.call("goto", {"station": station})["result"]
        wall = time.perf_counter() - t0
        c.close()
    finally:
        stop_server(proc)
    return wall, answer["time"]


def inprocess_goto(station: int) -> tuple[float, float]:
    session = Session()
    session.step()  # as the server does before it serves: the first cycle, then the GoTo
    t0 = time.perf_counter()
    tourguide.goto(session, station)
    wall = time.perf_counter() - t0
    return wall, round(session.last.frame.time, 3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--status", type=int, default=2000, help="status round trips per figure")
    ap.add_argument("--station", type=int, default=2, help="the GoTo's station")
    ap.add_argument("--reps", type=int, default=3, help="fresh GoTo runs of each kind")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="robias-bench-") as d:
        tmp = Path(d)
        os.chmod(tmp, 0o700)
        print("status round trip (robias serve --speed max, raw socket client)")
        path = tmp / "guide.sock"
        proc = start_server(path)
        try:
            print_latency("robot idle", status_latency(path, args.status))
            print_latency("while a GoTo runs at max speed", while_driving(path, args.status))
        finally:
            stop_server(proc)
        print(f"GoTo({args.station}) from the start, --speed max, {args.reps} fresh runs each")
        served = [served_goto(tmp, args.station) for _ in range(args.reps)]
        local = [inprocess_goto(args.station) for _ in range(args.reps)]
    sim_served, sim_local = {s for _, s in served}, {s for _, s in local}
    if sim_served != sim_local:
        raise SystemExit(f"served and in-process GoTo ended at different simulated times "
                         f"({sorted(sim_served)} vs {sorted(sim_local)}): not comparable")
    w_served = statistics.median(w for w, _ in served)
    w_local = statistics.median(w for w, _ in local)
    sim = sim_local.pop()
    print(f"  in-process (core.tourguide.goto)   {w_local:7.3f} s wall   "
          f"({sim:.1f} s simulated, {sim / w_local:5.0f}x real time)")
    print(f"  over the socket (robias serve)     {w_served:7.3f} s wall   "
          f"({sim:.1f} s simulated, {sim / w_served:5.0f}x real time)")
    print(f"  overhead of serving                {w_served - w_local:+7.3f} s   "
          f"({(w_served / w_local - 1) * 100:+.1f} %)")


if __name__ == "__main__":
    main()
