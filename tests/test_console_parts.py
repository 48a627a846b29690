"""The console's pure parts: command line, pacing, map layers, view, status, footer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core.events import LocalizationFix
from core.frames import LASER_ANGLES, LaserScan
from core.geometry import Pose
from core.interpoints import parse_interpoints
from core.truth import TrueObstacle
from core.world import parse_world
from robias_console.mapview import Canvas
from robias_console.tui.command_parser import CommandError, parse_command
from robias_console.tui.driver import SimDriver
from robias_console.tui.key_footer import layout_keys
from robias_console.tui.overlays import MapStyle, canvas_strips, draw_map
from robias_console.tui.status_panel import ConsoleInfo, status_rows
from robias_console.tui.view import RobotView, scan_points

# -- command line -------------------------------------------------------------------------


@pytest.mark.parametrize("text, name, args", [
    ("goto 5", "goto", {"station": 5}),
    ("G 12", "goto", {"station": 12}),
    ("resume continue", "resume", {"proceed": True}),
    ("r a", "resume", {"proceed": False}),
    ("speed max", "speed", {"factor": math.inf}),
    ("speed 20x", "speed", {"factor": 20.0}),
    ("speed +", "speed", {"step": 1}),
    ("door open 16200 8350", "door", {"open": True, "at": (16.2, 8.35)}),
    ("door close", "door", {"open": False}),
    ("obstacle 9000 9600", "obstacle", {"at": (9.0, 9.6)}),
    ("remove", "remove", {}),
    ("record off", "record", {"on": False}),
    ("seek 12.5", "seek", {"time": 12.5}),
    ("step", "step", {"cycles": 1}),
    ("q", "quit", {}),
])
def test_command_line_parses_each_command(text, name, args):
    cmd = parse_command(text)
    assert (cmd.name, cmd.args) == (name, args)


@pytest.mark.parametrize("text, says", [
    ("goto", "station number"),
    ("goto five", "whole number"),
    ("resume maybe", "continue"),
    ("speed 0.5", "at least 1"),
    ("door 1 2", "open"),
    ("fly", "unknown command"),
    ("", "empty"),
])
def test_command_line_explains_what_it_expected(text, says):
    with pytest.raises(CommandError, match=says):
        parse_command(text)


@given(st.text(max_size=40))
def test_command_line_never_fails_with_anything_but_a_command_error(text):
    try:
        parse_command(text)
    except CommandError:
        pass


# -- pacing -------------------------------------------------------------------------------


class _Counter:
    def __init__(self):
        self.n = 0

    def step(self):
        self.n += 1
        return self.n


class _Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_driver_runs_one_cycle_per_tenth_of_a_second_at_real_time():
    clock, sess = _Clock(), _Counter()
    d = SimDriver(sess, clock=clock)
    d.advance()
    for _ in range(10):
        clock.t += 0.1
        d.advance()
    assert sess.n == 10


def test_driver_runs_k_cycles_per_tick_at_speed_k():
    clock, sess = _Clock(), _Counter()
    d = SimDriver(sess, clock=clock)
    d.speed = 20
    d.advance()
    clock.t += 0.1
    assert len(d.advance()) == 20


def test_driver_at_max_speed_fills_its_time_budget():
    ticks = iter(np.arange(0.0, 100.0, 0.001))
    d = SimDriver(_Counter(), clock=lambda: float(next(ticks)))
    d.speed = math.inf
    assert len(d.advance(budget_s=0.05)) == 50


def test_driver_runs_nothing_while_paused():
    clock, sess = _Clock(), _Counter()
    d = SimDriver(sess, clock=clock)
    d.toggle_pause()
    clock.t += 5
    assert d.advance() == [] and sess.n == 0


def test_driver_speeds_go_from_real_time_to_max():
    d = SimDriver(_Counter())
    seen = [d.speed] + [d.faster() for _ in range(12)]
    assert seen[0] == 1.0 and seen[-1] == math.inf and d.slower() < math.inf
    assert [d.slower() for _ in range(12)][-1] == 1.0


# -- map layers ---------------------------------------------------------------------------

WORLD = parse_world("width 6000\nheight 3000\n0 0 6000 0\n0 3000 6000 3000\n"
                    "3000 0 3000 1000\n3000 2000 3000 3000")
WAYPOINTS = parse_interpoints("2 1000 1500 0\n3 5000 1500 0\nEDGE 2 3 1.0 DOOR 3000 1500 "
                              "VERTICAL")


def _rows(view, **kw):
    kw.setdefault("center", (3.0, 1.5))
    kw.setdefault("scale", 0.1)
    return draw_map(WORLD, WAYPOINTS, view, 60, 15, **kw).lines()


def test_map_shows_the_estimate_with_its_heading_and_the_truth_beside_it():
    text = "\n".join(_rows(RobotView(estimate=Pose(2.0, 1.5, math.pi / 2),
                                     truth=Pose(1.5, 1.5, 0.0), sonar_ok=False)))
    assert "@" in text and "T" in text
    rows = _rows(RobotView(estimate=Pose(2.0, 1.5, math.pi / 2), sonar_ok=False))
    r = next(i for i, row in enumerate(rows) if "@" in row)
    assert "^" in rows[r - 1]


def test_map_shows_a_closed_door_with_hashes_and_an_open_one_with_equals():
    closed = "".join(_rows(RobotView(doors={(3.0, 1.5): False}, sonar_ok=False)))
    opened = "".join(_rows(RobotView(doors={(3.0, 1.5): True}, sonar_ok=False)))
    assert "#" in closed and "#" not in opened and "=" in opened


def test_map_draws_the_plan_and_the_reach_and_clearance_circles_of_the_next_point():
    view = RobotView(estimate=Pose(1.0, 1.5, 0.0), sequence=(2, 3), waypoint=3, sonar_ok=False)
    text = "".join(_rows(view))
    assert "~" in text and "," in text and "`" in text


def test_map_labels_stations_with_their_numbers():
    assert "2" in "".join(_rows(RobotView(sonar_ok=False))) and "3" in "".join(
        _rows(RobotView(sonar_ok=False)))


def test_map_draws_people_and_obstacles():
    box = TrueObstacle(1, "box", (4.0, 0.5, 4.5, 1.0), laser=True, sonar=True)
    view = RobotView(people=((1.0, 0.5, 0.25),), obstacles=(box,), sonar_ok=False)
    text = "".join(_rows(view))
    assert "P" in text and "%" in text


def test_map_in_braille_mode_draws_walls_as_dots_and_keeps_text():
    rows = _rows(RobotView(estimate=Pose(2.0, 1.5, 0.0), sonar_ok=False), braille=True)
    text = "".join(rows)
    assert any(0x2800 < ord(ch) <= 0x28FF for ch in text) and "@" in text and "-" not in text


def test_map_panel_strips_carry_the_styles_in_runs():
    from rich.style import Style

    cv = Canvas(6, 1)
    cv.text(1, 0, "ab", 1)
    strip = canvas_strips(cv, [Style(), Style(bold=True)])[0]
    assert [seg.text for seg in strip] == [" ", "ab", "   "]
    assert strip.cell_length == 6


def test_door_boxes_come_from_the_gap_in_the_wall():
    boxes = MapStyle().door_boxes(WORLD, WAYPOINTS)
    (centre, (x1, y1, x2, y2)), = boxes
    assert centre == (3.0, 1.5) and (y1, y2) == pytest.approx((1.0, 2.0))


# -- view ---------------------------------------------------------------------------------


def test_laser_returns_are_placed_with_the_estimate_not_the_odometry():
    ranges = np.full(LASER_ANGLES.shape, np.inf)
    ranges[180] = 2.0  # straight ahead
    scan = LaserScan(ranges, 0.0, Pose(0.0, 0.0, 0.0))
    pts = scan_points(scan, odometry=Pose(0.0, 0.0, 0.0), estimate=Pose(10.0, 5.0, math.pi / 2))
    assert pts.ravel().tolist() == pytest.approx([10.0, 7.0])


def test_an_old_scan_is_moved_by_the_motion_since_it_was_taken():
    ranges = np.full(LASER_ANGLES.shape, np.inf)
    ranges[180] = 1.0
    scan = LaserScan(ranges, 0.0, Pose(0.0, 0.0, 0.0))  # taken 0.5 m before the odometry now
    pts = scan_points(scan, odometry=Pose(0.5, 0.0, 0.0), estimate=Pose(3.5, 0.0, 0.0))
    assert pts.ravel().tolist() == pytest.approx([4.0, 0.0])


def test_status_shows_the_error_against_the_truth_in_simulation():
    view = RobotView(estimate=Pose(1.0, 1.0, 0.0), truth=Pose(1.3, 1.4, 0.0))
    rows = {label: value for label, value, _ in status_rows(view, ConsoleInfo())}
    assert rows["Error"].startswith("0.50 m")


def test_status_names_the_last_fix_and_the_closed_doors():
    fix = LocalizationFix(7, 34, "corridor", Pose(1, 1, 0), Pose(1, 1.1, 0))
    view = RobotView(fix=fix, doors={(16.2, 8.35): False, (1.8, 8.35): True})
    rows = {label: value for label, value, _ in status_rows(view, ConsoleInfo())}
    # in metres, the console's one unit (issue 12; was "16200,8350")
    assert rows["Fix"].startswith("corridor @34 0.10") and "16.20,8.35" in rows["Doors"]


def test_status_shows_speed_factor_pause_and_recording():
    rows = {label: value for label, value, _ in status_rows(
        RobotView(time=12.3), ConsoleInfo(speed=math.inf, paused=True, recording="a.mcap"))}
    assert rows["Time"] == "12.3 s max paused" and rows["Rec"] == "on a.mcap"


def test_footer_wraps_keys_without_splitting_a_pair():
    keys = tuple((k, "Label") for k in "abcdefghij")
    lines = layout_keys(keys, 30)
    assert sum(len(line) for line in lines) == 10
    assert all(sum(len(k) + 1 + len(v) for k, v in line) + len(line) - 1 <= 30 for line in lines)
