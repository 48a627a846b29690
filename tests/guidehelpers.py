"""A real ``robias serve`` process on a temporary socket, and a raw socket client written here
(not the project's client), for the tour-guide protocol tests."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

ROBIAS = str(Path(sys.executable).with_name("robias"))


class Served:
    """``robias serve --socket PATH --speed max ARGS`` until :meth:`close` (SIGTERM)."""

    def __init__(self, path: Path | None, *args: str, env: dict | None = None,
                 speed: str = "max"):
        self.path = path
        cmd = [ROBIAS, "serve", "--speed", speed, *args]
        if path is not None:
            cmd += ["--socket", str(path)]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env={**os.environ, **(env or {})})

    def wait_ready(self, path: Path | None = None, timeout_s: float = 60.0) -> Served:
        path = path or self.path
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise AssertionError(f"robias serve ended ({self.proc.returncode}): "
                                     f"{self.proc.stderr.read()}")
            try:  # a round trip: the kernel accepts connections before the server serves
                c = RawClient(path, timeout_s=timeout_s)
                c.call("status")
                c.close()
                return self
            except OSError:
                time.sleep(0.05)
        raise AssertionError(f"no server at {path} after {timeout_s} s")

    def close(self) -> tuple[int, str]:
        """End it (SIGTERM) and return its exit code and standard error."""
        if self.proc.poll() is None:
            self.proc.terminate()
        try:
            _out, err = self.proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _out, err = self.proc.communicate()
        return self.proc.returncode, err


class RawClient:
    """JSON-RPC by hand: bytes out, one JSON object per line in."""

    def __init__(self, path: Path, timeout_s: float = 60.0):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout_s)
        self.sock.connect(os.fspath(path))
        self._buf = b""
        self._id = 0

    def close(self) -> None:
        self.sock.close()

    def send_bytes(self, data: bytes) -> None:
        self.sock.sendall(data)

    def send(self, method: str, params=None, id_=None) -> int:
        if id_ is None:
            self._id += 1
            id_ = self._id
        msg = {"jsonrpc": "2.0", "id": id_, "method": method}
        if params is not None:
            msg["params"] = params
        self.sock.sendall(json.dumps(msg).encode() + b"\n")
        return id_

    def recv(self) -> dict:
        while b"\n" not in self._buf:
            data = self.sock.recv(65536)
            if not data:
                raise ConnectionError("the server closed the connection")
            self._buf += data
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line)

    def recv_response(self) -> dict:
        """The next message that is a response (notifications are skipped)."""
        while True:
            msg = self.recv()
            if "id" in msg:
                return msg

    def call(self, method: str, params=None) -> dict:
        """Send and wait for the response with this id (the whole response object)."""
        rid = self.send(method, params)
        while True:
            msg = self.recv_response()
            if msg["id"] == rid:
                return msg

    def wait_busy(self, timeout_s: float = 30.0) -> dict:
        """Poll ``status`` until a navigation runs; its status."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            s = self.call("status")["result"]
            if s["busy"]:
                return s
            time.sleep(0.005)
        raise AssertionError("no navigation started")
