"""Loading an edited ``interpoints.txt`` into the running session's navigator.

The navigator builds its graph and door gaps from the waypoints when it is made, so a reload
makes a new :class:`core.navigator.Navigator` and carries over what it knows about where the
robot is: the correction that turns odometry into the estimate, the last odometry, the
localization state, the hit memory of its local grid, and the last point reached (looked up
again in the new file). Only an idle navigator (ready or done) is replaced, so no GoTo is cut.

The session and the navigator have no reload of their own yet; this belongs there, and the
console uses ``Session.reload_waypoints(waypoints, text)`` as soon as the session has it.
"""

from __future__ import annotations

import dataclasses

from core.events import NavState
from core.interpoints import Waypoints
from core.navigator import Navigator

_CARRIED = ("_correction", "_odometry", "_started", "_localized_once", "_since_fix_m",
            "_cycle", "_time", "grid")


def reload_waypoints(session, waypoints: Waypoints, text: str) -> Navigator:
    """Give ``session`` a navigator on ``waypoints`` (parsed from ``text``); returns it.

    Raises
    ------
    ValueError
        The waypoints have errors, or the navigator is not idle.
    """
    if not waypoints.ok:
        raise ValueError("the waypoint file has errors and cannot be loaded")
    if hasattr(session, "reload_waypoints"):
        session.reload_waypoints(waypoints, text)
        return session.navigator
    old = session.navigator
    if old.state not in (NavState.READY, NavState.DONE):
        raise ValueError(f"the navigator is busy ({old.state.value})")
    new = Navigator(session.world, waypoints, old.config)
    for name in _CARRIED:
        if hasattr(old, name):
            setattr(new, name, getattr(old, name))
    new.state = old.state
    if old.last_point is not None and old.last_point in waypoints.points:
        new.last_point = old.last_point
    elif new._started:
        new.last_point = new._point_at(new.estimate, 0.5)
    session.navigator = new
    session.waypoints = waypoints
    session.meta = dataclasses.replace(session.meta, interpoints_text=text)
    return new
