"""Property tests: any text, and any mutation of the IAS files, gives diagnostics, never an
exception -- for the waypoint language, its checks against a world, and the planner."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.interpoints import parse_interpoints
from core.planner import PlanError, build_graph, plan
from core.world import parse_world

MAP = Path(__file__).resolve().parent.parent / "maps" / "ias"
IAS_POINTS = (MAP / "interpoints.txt").read_text()
IAS_WORLD_TEXT = (MAP / "Ias.wld").read_text()
IAS_WORLD = parse_world(IAS_WORLD_TEXT)

TOKENS = st.sampled_from([
    "EDGE", "CORNER", "CORRIDOR", "WALL", "DOOR", "HORIZONTAL", "VERTICAL", "CONCAVE",
    "CONVEX", "edge", "corner", "1", "2", "32", "0", "-1", "1.2", "1.0", "0.0", "360", "400",
    "1e309", "1e300", "-0", "nan", "inf", ".", "+", "9999999999999999999999", "21600",
    "9600", "8350", ";", "; x", "\t", "ü", "\x00", "12.5e3",
])
LINE = st.lists(TOKENS, max_size=9).map(" ".join)
TOKEN_SOUP = st.lists(LINE, max_size=25).map("\n".join)
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def assert_well_formed(wp, text: str) -> None:
    n_lines = max(len(text.splitlines()), 1)
    for d in wp.diagnostics:
        assert 1 <= d.line <= n_lines
        assert 1 <= d.col <= d.end_col
        assert d.code[0] in "EW" and d.message and d.hint
        assert d.is_error == (d.code[0] == "E")
    assert wp.ok == (not any(d.is_error for d in wp.diagnostics))


def mutate(text: str, data) -> str:
    lines = text.splitlines()
    for _ in range(data.draw(st.integers(1, 6), label="edits")):
        if not lines:
            lines = [""]
        i = data.draw(st.integers(0, len(lines) - 1), label="line")
        op = data.draw(st.sampled_from(["delete", "duplicate", "token", "insert", "swap",
                                        "truncate"]), label="op")
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "token":
            toks = lines[i].split() or [""]
            k = data.draw(st.integers(0, len(toks) - 1), label="token")
            toks[k] = data.draw(TOKENS | st.text(max_size=6), label="new")
            lines[i] = " ".join(toks)
        elif op == "insert":
            lines.insert(i, data.draw(LINE, label="inserted"))
        elif op == "swap":
            j = data.draw(st.integers(0, len(lines) - 1), label="other")
            lines[i], lines[j] = lines[j], lines[i]
        else:
            lines[i] = lines[i][: data.draw(st.integers(0, len(lines[i])), label="cut")]
    return "\n".join(lines)


def plan_all_stations(wp) -> None:
    g = build_graph(wp)
    for s in wp.stations[:4]:
        try:
            plan(g, 1, s)
        except PlanError:
            pass


@SETTINGS
@given(st.text(max_size=400))
def test_arbitrary_text_gives_diagnostics_not_exceptions(text):
    assert_well_formed(parse_interpoints(text, IAS_WORLD), text)


@SETTINGS
@given(TOKEN_SOUP)
def test_token_soup_gives_diagnostics_not_exceptions(text):
    wp = parse_interpoints(text, IAS_WORLD)
    assert_well_formed(wp, text)
    plan_all_stations(wp)


@SETTINGS
@given(st.data())
def test_mutated_ias_waypoints_give_diagnostics_not_exceptions(data):
    text = mutate(IAS_POINTS, data)
    wp = parse_interpoints(text, IAS_WORLD)
    assert_well_formed(wp, text)
    plan_all_stations(wp)


@SETTINGS
@given(st.data())
def test_ias_waypoints_against_a_mutated_world_never_raise(data):
    world = parse_world(mutate(IAS_WORLD_TEXT, data))
    assert_well_formed(parse_interpoints(IAS_POINTS, world), IAS_POINTS)


@SETTINGS
@given(st.data())
def test_mutated_waypoints_without_a_world_never_raise(data):
    text = mutate(IAS_POINTS, data)
    assert_well_formed(parse_interpoints(text), text)


COORD = st.one_of(st.integers(0, 40000), st.floats(0, 1e300, allow_nan=False),
                  st.sampled_from([0, 1e-300, 1e299, 5e307]))
POINT_NO = st.integers(-2, 40)


@st.composite
def plausible_files(draw) -> str:
    """Well-formed lines with arbitrary numbers: points, edges, corners, any magnitude."""
    lines = []
    for _ in range(draw(st.integers(0, 12))):
        kind = draw(st.sampled_from(["point", "edge", "corner"]))
        if kind == "point":
            loc = draw(st.sampled_from(["", " CORNER", " CORRIDOR {} HORIZONTAL",
                                        " WALL {} VERTICAL"]))
            lines.append(f"{draw(POINT_NO)} {draw(COORD)} {draw(COORD)} "
                         f"{draw(st.integers(0, 360))}" + loc.format(draw(COORD)))
        elif kind == "edge":
            door = draw(st.sampled_from(["", " DOOR {} {} HORIZONTAL", " DOOR {} {} VERTICAL"]))
            lines.append(f"EDGE {draw(POINT_NO)} {draw(POINT_NO)} "
                         f"{draw(st.floats(0.01, 1e6))}" + door.format(draw(COORD), draw(COORD)))
        else:
            lines.append(f"CORNER {draw(COORD)} {draw(COORD)} {draw(st.integers(0, 360))} "
                         f"{draw(st.sampled_from(['CONVEX', 'CONCAVE']))}")
    return "\n".join(lines)


@SETTINGS
@given(plausible_files())
def test_numbers_of_any_magnitude_give_diagnostics_not_exceptions(text):
    wp = parse_interpoints(text, IAS_WORLD)
    assert_well_formed(wp, text)
    assert_well_formed(parse_interpoints(text), text)
    plan_all_stations(wp)


@st.composite
def plausible_worlds(draw) -> str:
    lines = [f"width {draw(st.floats(1, 1e300))}", f"height {draw(st.floats(1, 1e300))}"]
    for _ in range(draw(st.integers(0, 10))):
        lines.append(" ".join(str(draw(COORD)) for _ in range(4)))
    return "\n".join(lines)


@SETTINGS
@given(plausible_worlds(), plausible_files())
def test_any_world_with_any_waypoints_gives_diagnostics_not_exceptions(wtext, ptext):
    wp = parse_interpoints(ptext, parse_world(wtext))
    assert_well_formed(wp, ptext)
