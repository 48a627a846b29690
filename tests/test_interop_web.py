"""``robias web``: the console in a browser (textual-serve).

The server runs as a real process. The page is fetched over HTTP; the console behind the
page's websocket must start and draw (its key footer arrives); and, when the machine has
Chromium, a headless Chromium opens the page, runs its JavaScript, and receives the
console's screen over the websocket (a script put in the page before it loads keeps what
the page's own WebSocket receives, read back through the DevTools protocol).
"""

from __future__ import annotations

import asyncio
import json
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import pytest
from typer.testing import CliRunner
from websockets.asyncio.client import connect

from robias_console.cli import app

ANSI = re.compile(r"\x1b\[[0-9;?<>=]*[ -/]*[@-~]|\x1b[()][0-9A-B]|\x1b[=>]")
FOOTER = "g GoTo"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def screen_text(raw: str) -> str:
    return ANSI.sub("", raw)


@pytest.fixture(scope="module")
def web_url():
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-c", "from robias_console.cli import main; main()", "web",
         "--port", str(port)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 30
    while True:
        try:
            urllib.request.urlopen(url + "/", timeout=2).close()
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail(f"robias web did not start: {proc.stdout.read().decode()}")
            time.sleep(0.2)
    yield url
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


def test_web_serves_the_console_page(web_url):
    with urllib.request.urlopen(web_url + "/", timeout=10) as r:
        assert r.status == 200
        page = r.read().decode()
    assert "RobIAS console" in page
    ws = web_url.replace("http://", "ws://") + "/ws"
    assert f'data-session-websocket-url="{ws}"' in page


def test_web_console_starts_behind_the_websocket(web_url):
    async def first_screen() -> str:
        url = web_url.replace("http://", "ws://") + "/ws?width=100&height=30"
        async with connect(url) as ws:
            raw = ""
            while FOOTER not in screen_text(raw):
                data = await ws.recv()
                raw += data.decode("utf-8", "replace") if isinstance(data, bytes) else ""
            return screen_text(raw)

    text = asyncio.run(asyncio.wait_for(first_screen(), 60))
    assert FOOTER in text and "q Quit" in text


KEEP_WEBSOCKET_TEXT = """
(() => {
  const Native = window.WebSocket;
  window.__received = "";
  function Kept(url, protocols) {
    const ws = protocols === undefined ? new Native(url) : new Native(url, protocols);
    ws.addEventListener("message", (ev) => {
      if (typeof ev.data === "string") { window.__received += ev.data; }
      else if (ev.data instanceof ArrayBuffer) {
        window.__received += new TextDecoder().decode(ev.data);
      } else if (ev.data && ev.data.text) {
        ev.data.text().then((t) => { window.__received += t; });
      }
    });
    return ws;
  }
  Kept.prototype = Native.prototype;
  for (const k of ["CONNECTING", "OPEN", "CLOSING", "CLOSED"]) { Kept[k] = Native[k]; }
  window.WebSocket = Kept;
})();
"""


class DevTools:
    """Just enough of the Chrome DevTools protocol: commands on one page session."""

    def __init__(self, ws, session: str):
        self.ws, self.session, self.next_id = ws, session, 1

    @classmethod
    async def open_page(cls, browser_ws: str) -> DevTools:
        ws = await connect(browser_ws, max_size=None)
        tools = cls(ws, "")
        target = (await tools.call("Target.createTarget", url="about:blank"))["targetId"]
        tools.session = (await tools.call("Target.attachToTarget", targetId=target,
                                          flatten=True))["sessionId"]
        return tools

    async def call(self, method: str, **params):
        mid, self.next_id = self.next_id, self.next_id + 1
        msg = {"id": mid, "method": method, "params": params}
        if self.session:
            msg["sessionId"] = self.session
        await self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(await self.ws.recv())
            if reply.get("id") == mid:
                assert "error" not in reply, reply
                return reply["result"]


@pytest.mark.skipif(shutil.which("chromium") is None, reason="no Chromium on this machine")
def test_web_console_runs_in_headless_chromium(web_url):
    profile = Path(tempfile.mkdtemp(prefix="robias-chromium-"))
    log = open(profile / "stderr.txt", "w+")  # a file, not a pipe nobody empties
    browser = subprocess.Popen(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--remote-debugging-port=0", f"--user-data-dir={profile / 'profile'}", "about:blank"],
        stderr=log)
    try:
        browser_ws = None
        deadline = time.monotonic() + 30
        while browser_ws is None and time.monotonic() < deadline:
            time.sleep(0.2)
            if m := re.search(r"DevTools listening on (ws://\S+)",
                              (profile / "stderr.txt").read_text()):
                browser_ws = m.group(1)
        assert browser_ws, "Chromium did not start its DevTools endpoint"

        async def in_browser() -> tuple[str, bool]:
            tools = await DevTools.open_page(browser_ws)
            await tools.call("Page.enable")
            await tools.call("Page.addScriptToEvaluateOnNewDocument", source=KEEP_WEBSOCKET_TEXT)
            await tools.call("Page.navigate", url=web_url + "/")
            text, connected = "", False
            for _ in range(120):
                await asyncio.sleep(0.5)
                r = await tools.call("Runtime.evaluate", returnByValue=True, expression=(
                    "[window.__received || '', !!document.querySelector("
                    "'#terminal.-connected')]"))
                raw, connected = r["result"]["value"]
                text = screen_text(raw)
                if connected and FOOTER in text:
                    break
            await tools.ws.close()
            return text, connected

        text, connected = asyncio.run(asyncio.wait_for(in_browser(), 90))
        assert connected, "the page's terminal never connected"
        assert FOOTER in text, text[-500:]
    finally:
        browser.terminate()
        browser.wait(10)
        log.close()
        shutil.rmtree(profile, ignore_errors=True)


def test_web_on_a_busy_port_exits_2():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = CliRunner().invoke(app, ["web", "--port", str(port)])
    assert r.exit_code == 2
    assert f"cannot serve on 127.0.0.1:{port}: the port is in use" in r.output
