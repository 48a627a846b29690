"""Helpers for the console's Pilot tests: running an ``async`` test, waiting for the app."""

from __future__ import annotations

import asyncio
import functools
import time


def sync(fn):
    """Run an ``async`` test on its own event loop (no async pytest plugin is installed)."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        asyncio.run(fn(*args, **kwargs))
    return wrapper


async def wait_until(pilot, predicate, timeout_s: float = 30.0) -> bool:
    """Let the app run until ``predicate()`` holds (or the time is up); whether it holds."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not predicate():
        await pilot.pause(0.05)
    return predicate()
