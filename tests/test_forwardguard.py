"""The forward-motion guard (issue 11, "0 contacts while the robot drives forward"): the robot's
circle swept along the commanded arc stays off the laser's returns (core/forwardguard.py).

The navigation cases have their scenario files in ``tests/data/forwardguard/``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core.events import NavState
from core.forwardguard import GRAZE, SAMPLE_STEP, free_travel, guarded_command
from core.navconfig import NavConfig
from robias_console.legs import LegStats, run_leg
from robias_console.paths import default_map_dir
from robias_console.session import Session

DATA = Path(__file__).parent / "data" / "forwardguard"
MAP = default_map_dir()
R, MARGIN, DECEL, LATENCY, W_MAX = 0.27, 0.02, 0.5, 0.1, 1.0


def _config(guard: bool) -> NavConfig | None:
    """The navigator as shipped (its default configuration guards), or without the guard --
    and without the walker watch, which stands for what comes into sight close by as for
    someone walking (a box corner in sight round a turn)."""
    return None if guard else NavConfig(forward_guard=False, walker_watch=False)


def _leg(name: str, station: int, guard: bool = True):
    session = Session(MAP, DATA / f"{name}.toml", config=_config(guard))
    return run_leg(session, station, max_time_s=300.0), session


# --------------------------------------------------------------------------- the robot
def test_a_box_corner_in_a_narrow_diagonal_gap_is_passed_without_touching_it():
    result, session = _leg("box_corner_in_diagonal_gap", 2)
    assert result.ok, result.events[-5:]
    assert result.bumper_contacts == 0
    assert session.navigator.forward.acted > 0       # the planned way did hug the corner


def test_without_the_guard_the_robot_creeps_into_that_box_corner():
    # what main did before the guard (obstacles seed 9202): the scenario shows the case
    result, _ = _leg("box_corner_in_diagonal_gap", 2, guard=False)
    assert result.forward_contacts >= 1


def test_a_door_narrowed_to_80_cm_is_passed_without_the_guard_stepping_in():
    result, session = _leg("door_narrowed_to_80cm", 2)
    assert result.ok, result.events[-5:]
    assert result.bumper_contacts == 0
    assert session.navigator.forward.acted == 0      # 13 cm a side: nothing to guard against


def _post_on_the_approach(guard: bool) -> LegStats:
    """GoTo(2) in the nominal scenario; when the exact approach begins, a post (0.05 m radius)
    is dropped 0.10 m beyond the robot's front on its heading, on its way to the station."""
    session = Session(MAP, MAP / "scenarios" / "nominal.toml", seed=3,
                      config=_config(guard))
    stats = LegStats()
    session.add_listener(lambda rec: stats(rec, session))
    session.goto(2)
    dropped = False
    for _ in range(1500):
        rec = session.step()
        if not dropped and rec.output.state is NavState.CORRECTING:
            p, ahead = rec.truth.pose, R + 0.10 + 0.05
            session.add_obstacle(circle=(p.x + ahead * math.cos(p.theta),
                                         p.y + ahead * math.sin(p.theta), 0.05), name="post")
            dropped = True
        if rec.output.outcome is not None:
            break
    assert dropped
    return stats


def test_the_exact_approach_to_a_station_stops_before_what_steps_into_its_way():
    assert _post_on_the_approach(guard=True).forward_contacts == 0


def test_without_the_guard_the_exact_approach_drives_into_that_post():
    assert _post_on_the_approach(guard=False).forward_contacts >= 1


# --------------------------------------------------------------------------- the functions
_points = st.lists(st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)), min_size=1,
                   max_size=12)


def _arc(v: float, w: float, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if abs(w) < 1e-9:
        return s, np.zeros_like(s)
    k = w / v
    return np.sin(k * s) / k, (1.0 - np.cos(k * s)) / k


@settings(max_examples=200, deadline=None)
@given(_points, st.floats(0.02, 0.4), st.floats(-1.0, 1.0))
def test_from_the_guarded_command_the_robot_stops_before_touching_what_it_sees(pts, v, w):
    points = np.array(pts, dtype=float)
    points = points[np.hypot(points[:, 0], points[:, 1]) > R + MARGIN]   # none touching now
    gv, gw = guarded_command(points, v, w, R, MARGIN, DECEL, LATENCY, W_MAX)
    assert 0.0 <= gv <= v
    if gv == 0.0 or points.shape[0] == 0:
        return                                  # standing or turning on the spot: no sweep
    # go on at (gv, gw) for the latency, then brake at DECEL along the same arc
    stop = gv * LATENCY + gv * gv / (2.0 * DECEL)
    x, y = _arc(gv, gw, np.linspace(0.0, stop, 200))
    d = np.hypot(x[:, None] - points[:, 0], y[:, None] - points[:, 1])
    # the sweep is checked SAMPLE_STEP apart: between two checks it dips at most half of it
    assert d.min() >= R + GRAZE - SAMPLE_STEP / 2 - 1e-9


@given(st.floats(0.0, 1.0), st.floats(-0.27, 0.27))
def test_the_free_travel_straight_ahead_stops_the_margin_short_of_touching_a_point(ax, lat):
    reach = R + GRAZE
    point = np.array([[reach + MARGIN + ax, lat]])
    travel = float(free_travel(point, 0.2, np.zeros(1), R, MARGIN, 2.0)[0])
    exact = point[0, 0] - math.sqrt(reach * reach - lat * lat) - MARGIN
    assert exact - SAMPLE_STEP - 1e-9 <= travel <= exact + 1e-9


def test_a_wall_the_robot_drives_along_closer_than_the_margin_is_no_obstacle():
    wall = np.column_stack((np.arange(-0.3, 1.0, 0.01), np.full(130, 0.285)))  # 1.5 cm off
    assert guarded_command(wall, 0.3, 0.0, R, MARGIN, DECEL, LATENCY, W_MAX) == (0.3, 0.0)


def test_a_point_beside_the_robot_is_no_obstacle_to_driving_on_past_it():
    beside = np.array([[0.0, -0.28], [-0.1, 0.285]])  # within the margin, not ahead
    assert guarded_command(beside, 0.3, 0.0, R, MARGIN, DECEL, LATENCY, W_MAX) == (0.3, 0.0)


def test_a_corner_just_ahead_turns_the_robot_on_the_spot_away_from_it():
    corner = np.array([[0.22, -0.17]])                # to the right, 4 mm from the circle
    v, w = guarded_command(corner, 0.06, 0.0, R, MARGIN, DECEL, LATENCY, W_MAX)
    assert v == 0.0 and w > 0.0
