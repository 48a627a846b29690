"""The operator console driving an ARCOS robot (a scripted Pioneer on a pseudo-terminal)."""

from __future__ import annotations

import asyncio
import os
import time

from core.navigator import NavConfig
from robias_console.arcos import ArcosRobot
from robias_console.session import Session
from robias_console.tui.app import ConsoleApp
from tests.arcoshelpers import ScriptedPioneer


def test_a_dropped_robot_link_is_an_error_in_the_log_and_the_console_keeps_running():
    master, slave = os.openpty()
    p = ScriptedPioneer(master, name="AMRISim", laser=True, simstat=True, drop_after_sips=20)
    p.start()
    session = Session(config=NavConfig(localization=False),
                      robot=ArcosRobot(os.ttyname(slave), connect_timeout=3.0))

    async def run() -> list[str]:
        app = ConsoleApp(session)
        async with app.run_test(size=(80, 24)) as pilot:
            session.goto(5)
            end = time.monotonic() + 15
            while time.monotonic() < end and not app.driver.paused:
                await pilot.pause(0.05)
            return list(app.log_view.lines_written)

    try:
        lines = asyncio.run(run())
    finally:
        session.close()
        p.stop()
        os.close(slave)
    assert p.dropped.is_set()
    assert any("ERROR: robot lost" in line for line in lines), lines[-5:]
    assert session.cycle >= 5  # it drove before the link dropped
