"""Randomizers: every generated scenario parses and places nothing inside a wall or on the
robot's start; the same family and seed give the same file."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.robot import ROBOT_RADIUS
from robias_console.campaign import geometry as geo
from robias_console.campaign.randomize import scenario_text
from robias_console.campaign.spec import load_spec, parse_spec
from robias_console.mapfiles import load_map
from robias_console.paths import default_map_dir
from sim.scenario import parse_scenario
from sim.simulator import start_pose

MAP = default_map_dir()
FILES = load_map(MAP)
WALLS = FILES.world.segments
STATIONS = FILES.waypoints.stations


def _range(lo: float, hi: float, step: float = 1.0):
    return st.tuples(st.floats(lo, hi), st.floats(lo, hi)).map(
        lambda t: [round(min(t) / step) * step, round(max(t) / step) * step])


@st.composite
def families(draw) -> str:
    """A family with any mix of randomized content, as TOML."""
    base = draw(st.sampled_from(["nominal", "obstacles", "tour_mix"]))
    parts = [f'[[family]]\nname = "f"\nscenario = "{base}"\n']
    if draw(st.booleans()):
        x, y, th = draw(_range(-300, 300)), draw(_range(-300, 300)), draw(_range(-10, 10, 0.5))
        parts.append(f"[family.start_offset]\nx = {x}\ny = {y}\ntheta = {th}\n")
    if draw(st.booleans()):
        parts.append(f"[family.odometry]\nscale_error = {draw(_range(-0.05, 0.05, 0.001))}\n")
    if draw(st.booleans()):
        parts.append(f"[family.doors]\ncount = {draw(st.integers(0, 3))}\n"
                     f"close_at = {draw(_range(0, 300))}\nreopen_after = [10, 60]\n")
    if draw(st.booleans()):
        parts.append(f"[family.boxes]\ncount = [0, {draw(st.integers(0, 3))}]\n"
                     f"size = {draw(_range(200, 900))}\n")
    if draw(st.booleans()):
        near = draw(st.lists(st.sampled_from(STATIONS), min_size=1, max_size=3))
        parts.append(f"[family.chairs]\ncount = {draw(st.integers(0, 3))}\nnear = {near}\n"
                     f"radius = {draw(_range(150, 300))}\ndistance = [700, 1500]\n")
    if draw(st.booleans()):
        where = draw(st.sampled_from(["", "where = [1, 37]\n", "where = [2, 10]\n"]))
        parts.append(f"[family.people]\ncount = {draw(st.integers(0, 3))}\n"
                     f"paths = {draw(st.sampled_from([['across'], ['along'], ['across', 'along']]))}\n"  # noqa: E501
                     f"radius = {draw(_range(150, 350))}\n{where}")
    return "".join(parts)


def _check_placed(text: str) -> None:
    sc = parse_scenario(text, FILES.waypoints, "generated.toml")  # it parses
    nominal = start_pose(sc, FILES.waypoints, FILES.world)
    dx, dy, _ = sc.start_offset
    start = (nominal.x + dx, nominal.y + dy)
    assert geo.point_clearance(WALLS, start) > ROBOT_RADIUS, "robot starts in a wall"
    base = parse_base(text)
    for o in sc.obstacles[len(base.obstacles):]:  # what the randomizer placed
        if o.kind == "box":
            assert geo.box_clearance(WALLS, o.geometry) > 0, f"{o.name} is inside a wall"
        else:
            x, y, r = o.geometry
            assert geo.point_clearance(WALLS, (x, y)) > r, f"{o.name} is inside a wall"
        assert geo.footprint_distance(o.kind, o.geometry, start) > ROBOT_RADIUS, \
            f"{o.name} is on the start"
    for p in sc.people[len(base.people):]:
        ring = [*p.path, p.path[0]]
        for a, b in zip(ring[:-1], ring[1:], strict=True):
            assert geo.segment_clearance(WALLS, a, b) > p.radius, "a person walks in a wall"
        assert geo.path_distance(ring, start) > p.radius + ROBOT_RADIUS, \
            "a person walks over the start"


def parse_base(text: str):
    """The base scenario the generated one was made from (its name is in the new name)."""
    name = text.split("(from ", 1)[1].rsplit(")", 1)[0]
    for base in (MAP / "scenarios").glob("*.toml"):
        sc = parse_scenario(base.read_text(), FILES.waypoints, str(base))
        if sc.name == name:
            return sc
    raise AssertionError(f"no base scenario named {name!r}")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(family=families(), seed=st.integers(0, 2**32))
def test_every_generated_scenario_parses_and_places_nothing_in_a_wall_or_on_the_start(
        family, seed):
    spec = parse_spec('name = "h"\nseeds = [1]\ntour = [2, 9]\n' + family, FILES, MAP,
                      "h.toml")
    _check_placed(scenario_text(spec.families[0], seed, FILES))


def test_every_nightly_family_places_its_content_for_its_first_seeds():
    spec = load_spec(MAP / "campaigns" / "nightly.toml", FILES, MAP)
    for fam in spec.families:
        for seed in fam.seeds[:5]:
            _check_placed(scenario_text(fam, seed, FILES))


def test_the_same_family_and_seed_give_the_same_file_and_another_seed_another():
    spec = load_spec(MAP / "campaigns" / "nightly.toml", FILES, MAP)
    fam = next(f for f in spec.families if f.name == "people")
    a, b, c = (scenario_text(fam, s, FILES) for s in (7, 7, 8))
    assert a == b and a != c


def _corridor_boxes():
    """A spec of one family: three boxes 0.6-0.9 m a side along the corridor, 1.2 m left free."""
    return parse_spec('name = "b"\nseeds = [1]\ngoto = 2\n[[family]]\nname = "b"\n'
                      'scenario = "nominal"\n[family.boxes]\ncount = 3\nsize = [600, 900]\n'
                      'free = 1200\nwhere = [1, 37]\n', FILES, MAP, "b.toml")


def test_a_box_leaves_the_free_width_beside_it_in_the_corridor():
    spec = _corridor_boxes()
    for seed in range(10):
        sc = parse_scenario(scenario_text(spec.families[0], seed, FILES), FILES.waypoints)
        for o in sc.obstacles:
            x1, y1, x2, y2 = o.geometry
            # the corridor runs along x between its walls at y = 8.4 m and y = 10.8 m
            assert max(y1 - 8.4, 10.8 - y2) >= 1.2 - 1e-3, (seed, o.geometry)


def _widest_gap_across_the_corridor(boxes, x: float) -> float:
    """The widest free interval (m) of y between the corridor walls (8.4, 10.8) at ``x``."""
    cuts = sorted((y1, y2) for x1, y1, x2, y2 in boxes if x1 <= x <= x2)
    widest, y = 0.0, 8.4
    for y1, y2 in cuts:
        widest, y = max(widest, y1 - y), max(y, y2)
    return max(widest, 10.8 - y)


def test_boxes_leave_the_free_width_beside_them_together_not_only_each_alone():
    spec = _corridor_boxes()
    for seed in range(40):
        sc = parse_scenario(scenario_text(spec.families[0], seed, FILES), FILES.waypoints)
        boxes = [o.geometry for o in sc.obstacles]
        for x in np.arange(1.0, 21.0, 0.05):
            assert _widest_gap_across_the_corridor(boxes, x) >= 1.2 - 1e-3, (seed, x, boxes)


def test_chairs_stand_near_the_points_they_are_drawn_for():
    spec = parse_spec('name = "c"\nseeds = [1]\ngoto = 9\n[[family]]\nname = "c"\n'
                      'scenario = "nominal"\n[family.chairs]\ncount = 2\n'
                      'distance = [700, 1000]\n', FILES, MAP, "c.toml")
    st9 = FILES.waypoints.points[9]
    for seed in range(10):
        sc = parse_scenario(scenario_text(spec.families[0], seed, FILES), FILES.waypoints)
        for o in sc.obstacles:
            d = math.hypot(o.geometry[0] - st9.x, o.geometry[1] - st9.y)
            assert 0.7 - 1e-3 <= d <= 1.0 + 1e-3


def test_ray_distance_and_clearances_against_a_unit_square_room():
    room = np.array([[0, 0, 1, 0], [1, 0, 1, 1], [1, 1, 0, 1], [0, 1, 0, 0]], dtype=float)
    assert geo.ray_distance(room, (0.25, 0.5), (1.0, 0.0)) == 0.75
    assert geo.point_clearance(room, (0.5, 0.4)) == 0.4
    assert geo.box_clearance(room, (0.2, 0.2, 0.7, 0.9)) == 0.1 or \
        math.isclose(geo.box_clearance(room, (0.2, 0.2, 0.7, 0.9)), 0.1)
    assert geo.box_clearance(room, (0.5, 0.5, 1.5, 0.6)) == 0.0
    assert geo.segment_clearance(room, (0.5, 0.5), (2.0, 0.5)) == 0.0
