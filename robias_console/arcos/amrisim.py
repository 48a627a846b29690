"""Starting AMRISim (the continuation of MobileSim) on loopback, for tests and figures.

``../shared/tools/build-amrisim.sh`` builds it into ``${XDG_CACHE_HOME:-~/.cache}/robias-amrisim``
(or ``$ROBIAS_AMRISIM`` names the binary). It needs a display even without its GUI, so it
runs under ``xvfb-run``. :func:`start` exports our map with ``robias export aria`` (the robot's
home at point 1), starts AMRISim listening on 127.0.0.1 only, and waits (bounded) until it
accepts connections; :meth:`Amrisim.stop` ends the process group it started.

Example
-------
>>> with start(tmp_dir) as sim:                      # doctest: +SKIP
...     robot = ArcosRobot(sim.address)
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

MODEL = "peoplebot-sh"


def binary() -> Path | None:
    """The AMRISim binary, or ``None`` when it has not been built."""
    env = os.environ.get("ROBIAS_AMRISIM")
    if env:
        p = Path(env)
        return p if p.is_file() and os.access(p, os.X_OK) else None
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    p = cache / "robias-amrisim" / "AMRISim" / "AMRISim"
    return p if p.is_file() and os.access(p, os.X_OK) else None


def unavailable() -> str | None:
    """Why AMRISim cannot run here (``None`` when it can)."""
    if binary() is None:
        return ("AMRISim is not built: run ../shared/tools/build-amrisim.sh "
                "(or set ROBIAS_AMRISIM to the binary)")
    if shutil.which("xvfb-run") is None:
        return "xvfb-run is missing (AMRISim needs a display even with --no-gui)"
    return None


def free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def export_map(map_dir: Path | None, out: Path) -> Path:
    """Our map as an ARIA .map (what ``robias export aria`` writes: home at point 1)."""
    from robias_console import mapfiles
    from robias_console.interop.aria import aria_from_map
    from robias_console.interop.aria_file import format_aria
    from robias_console.paths import default_map_dir

    files = mapfiles.load_map(map_dir if map_dir is not None else default_map_dir())
    text = format_aria(aria_from_map(files))
    # AriaCoda's ArArgumentBuilder::getArgUInt takes only values > 0, so at this commit
    # ArMapScan rejects "NumPoints: 0" and AMRISim cannot load the map: leave the line out
    # (a map without points needs none)
    text = "".join(line for line in text.splitlines(keepends=True)
                   if line.strip() != "NumPoints: 0")
    out.write_text(text, encoding="ascii", errors="replace")
    return out


@dataclass
class Amrisim:
    """A running AMRISim: its ``address`` (``tcp:127.0.0.1:PORT``), process and log file."""

    address: str
    process: subprocess.Popen
    log: Path

    def kill(self) -> None:
        """SIGKILL the process group at once (the link drops as a crash would drop it)."""
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        try:
            self.process.wait(5)
        except subprocess.TimeoutExpired:
            pass

    def stop(self) -> None:
        if self.process.poll() is not None:
            return
        try:
            os.killpg(self.process.pid, signal.SIGTERM)
            self.process.wait(2)
        except ProcessLookupError:
            return
        except subprocess.TimeoutExpired:
            self.kill()

    def __enter__(self) -> Amrisim:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def start(work: Path, *, map_dir: Path | None = None, model: str = MODEL,
          ready_timeout: float = 30.0, odometry_error_mode: str | None = None) -> Amrisim:
    """Start AMRISim on our map in ``work`` (a folder for the map and the log).

    It runs in real time: its SIPs go out every 100 ms of wall time whatever its
    ``--update-sim-time`` (a faster simulation only puts more of its time between two SIPs,
    so our 100 ms cycles would no longer be 100 ms of its time). ``odometry_error_mode`` is
    AMRISim's ``--odom-error-mode`` (``random_init``: a systematic error drawn at start;
    ``random_each_update``, its default: noise only; ``none``).
    """
    why = unavailable()
    if why is not None:
        raise RuntimeError(why)
    exe = binary()
    assert exe is not None
    work.mkdir(parents=True, exist_ok=True)
    m = export_map(map_dir, work / "floor.map")
    port = free_port()
    log = work / "amrisim.log"
    args = ["xvfb-run", "-a", str(exe), "--no-gui", "--bind-to-address", "127.0.0.1",
            "--no-network-discovery", "--no-crash-debug", "--no-crash-restart",
            "-m", str(m), "-r", f"{model}:robias", "-p", str(port), "--log-file", str(log)]
    if odometry_error_mode is not None:
        args += ["--odom-error-mode", odometry_error_mode]
    env = dict(os.environ, AMRISIM=str(exe.parent))
    proc = subprocess.Popen(args, cwd=work, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    sim = Amrisim(f"tcp:127.0.0.1:{port}", proc, log)
    deadline = time.monotonic() + ready_timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"AMRISim exited ({proc.returncode}) while starting; see {log}")
        if log.is_file() and f"Listening on TCP port {port}" in log.read_text(errors="replace"):
            return sim
        time.sleep(0.2)
    sim.stop()
    raise RuntimeError(f"AMRISim did not listen on port {port} within {ready_timeout:g} s; "
                       f"see {log}")
