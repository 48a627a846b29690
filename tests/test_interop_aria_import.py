"""``robias import aria``: an ARIA map becomes a world and a starter waypoint file that
``robias validate`` checks, and ``robias export aria`` gives the same lines and goals back.

The map below is written by hand from ARIA's format description (AriaCoda ``ArMap.cpp``):
negative coordinates (ARIA maps are centred anywhere), a ``MapInfo`` line, ``Goal`` and
``GoalWithHeading`` goals, a ``RobotHome``, a ``ForbiddenLine``, a simulator box, DATA points.
"""

from __future__ import annotations

import string
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from core.interpoints import parse_interpoints
from core.world import parse_world
from robias_console.cli import app
from robias_console.interop.aria_file import (
    AriaMap,
    AriaSyntaxError,
    Cairn,
    format_aria,
    parse_aria,
)

runner = CliRunner()

HAND_MAP = """2D-Map
MinPos: -4990 -2990
MaxPos: 4990 2990
NumPoints: 3
LineMinPos: -5000 -3000
LineMaxPos: 5000 3000
NumLines: 9
MapInfo: GoalType "Name=Goal" "Label=Goal" "Color0=0x008080"
Cairn: RobotHome -4000 0 -90 "" ICON "Home"
Cairn: GoalWithHeading 3500 1500 180 "" ICON "lab"
Cairn: GoalWithHeading -1500 -2000 -45.5 "" ICON "7"
Cairn: Goal 3500 -1500 0 "" ICON "kitchen corner"
Cairn: ForbiddenLine 1000 -3000 0 "" ICON "" 1000 -3000 1000 -1200
Cairn: Sim.BoxObstacle 0 0 0 "" ICON "" 2000 2000 2300 2300
LINES
-5000 -3000 5000 -3000
5000 -3000 5000 3000
5000 3000 -5000 3000
-5000 3000 -5000 -3000
0 -3000 0 -800
0 800 0 3000
-2500 500 -1500 500
-1500 500 -1500 1500
-1500 1500 -2500 1500
DATA
-4990 -2990
4990 2990
0 2000
"""


def import_map(tmp_path: Path, text: str, name: str = "hand.map"):
    src = tmp_path / name
    src.write_text(text)
    out = tmp_path / "floor"
    r = runner.invoke(app, ["import", "aria", str(src), "--out", str(out)])
    return r, out


@pytest.fixture
def imported(tmp_path):
    r, out = import_map(tmp_path, HAND_MAP)
    assert r.exit_code == 0, r.output
    return out


def test_import_aria_writes_a_world_and_waypoints_that_validate_without_errors(imported):
    r = runner.invoke(app, ["validate", str(imported / "hand.wld"),
                            str(imported / "interpoints.txt")])
    assert r.exit_code == 0, r.output
    assert "hand.wld: 0 errors" in r.stdout


def test_import_aria_shifts_the_map_so_the_world_starts_at_the_origin(imported):
    world = parse_world((imported / "hand.wld").read_text())
    assert (world.width, world.height) == (10.0, 6.0)
    assert world.segments[:, [0, 2]].min() == 0.0 and world.segments[:, [1, 3]].min() == 0.0
    assert world.start is not None and (world.start.x, world.start.y) == (1.0, 3.0)


def test_import_aria_home_is_point_1_and_goals_are_stations(imported):
    wp = parse_interpoints((imported / "interpoints.txt").read_text())
    assert wp.points[1].xy == (1.0, 3.0)
    assert wp.points[1].final_angle == pytest.approx(3 * 3.141592653589793 / 2)
    assert wp.points[7].xy == (3.5, 1.0)  # a goal labelled with a station number keeps it
    assert wp.stations == [2, 3, 7]
    assert wp.edges == ()  # the graph is the user's to complete


def test_import_aria_forbidden_lines_are_solids_no_sensor_sees(imported):
    world = parse_world((imported / "hand.wld").read_text())
    hidden = world.segments[~(world.laser_visible | world.sonar_visible)]
    assert hidden.tolist() == [[6.0, 0.0, 6.0, 1.8]]


def test_import_then_export_aria_gives_the_same_lines_and_goals(imported, tmp_path):
    back = tmp_path / "back.map"
    r = runner.invoke(app, ["export", "aria", "--map", str(imported), "--out", str(back)])
    assert r.exit_code == 0, r.output
    a, b = parse_aria(HAND_MAP), parse_aria(back.read_text())
    assert b.lines == a.lines

    def kept(m: AriaMap) -> set[Cairn]:
        return {c for c in m.cairns if c.type in ("RobotHome", "Goal", "GoalWithHeading",
                                                   "ForbiddenLine")}

    assert kept(b) == kept(a)
    assert (b.boxes["LineMinPos"], b.boxes["LineMaxPos"]) == \
        (a.boxes["LineMinPos"], a.boxes["LineMaxPos"])
    # MinPos/MaxPos come back as the world rectangle: everything the map holds
    assert (b.boxes["MinPos"], b.boxes["MaxPos"]) == ((-5000, -3000), (5000, 3000))


def test_import_aria_reports_what_it_leaves_out(tmp_path):
    r, _ = import_map(tmp_path, HAND_MAP)
    assert "1 Sim.BoxObstacle" in r.stdout
    assert "3 DATA points" in r.stdout


def test_import_aria_rejects_a_bad_line_with_file_line_and_column(tmp_path):
    bad = HAND_MAP.replace("0 800 0 3000", "0 800 0 3000.5")
    r, out = import_map(tmp_path, bad, "bad.map")
    assert r.exit_code == 1
    assert f"{tmp_path / 'bad.map'}:21:9: error: expected a whole number of mm" in r.output
    assert not out.exists()


def test_import_aria_rejects_a_file_that_is_not_an_aria_map(tmp_path):
    r, _ = import_map(tmp_path, "width 1000\nheight 1000\n", "world.map")
    assert r.exit_code == 1
    assert "world.map:1:1: error: expected `2D-Map`" in r.output


def test_import_aria_does_not_overwrite_an_existing_waypoint_file(imported, tmp_path):
    (imported / "interpoints.txt").write_text("1 1000 3000 270\n; my work\n")
    r = runner.invoke(app, ["import", "aria", str(tmp_path / "hand.map"), "--out",
                            str(imported)])
    assert r.exit_code == 2
    assert "--force" in r.output
    assert "my work" in (imported / "interpoints.txt").read_text()


# ------------------------------------------------------------------ the parser's properties

coord = st.integers(-10**6, 10**6)
label = st.text(string.ascii_letters + string.digits + " _-", max_size=12)
cairn = st.builds(
    Cairn,
    type=st.sampled_from(["Goal", "GoalWithHeading", "RobotHome", "Dock", "ForbiddenLine"]),
    x=coord.map(float), y=coord.map(float),
    theta=st.integers(-1799, 1800).map(lambda v: v / 10),
    desc=st.just(""), icon=st.just("ICON"), label=label,
    fromto=st.none() | st.tuples(coord, coord, coord, coord).map(
        lambda t: tuple(float(v) for v in t)),
)
aria_maps = st.builds(
    AriaMap,
    intro=st.sampled_from(["2D-Map", "2D-Map-Ex2"]),
    boxes=st.just({}),
    num_points=st.none(), num_lines=st.none(),
    cairns=st.lists(cairn, max_size=6).map(tuple),
    lines=st.lists(st.tuples(coord, coord, coord, coord), max_size=20).map(tuple),
    points=st.lists(st.tuples(coord, coord), max_size=20).map(tuple),
    other=st.just(()),
)


@settings(max_examples=150, deadline=None)
@given(aria_maps)
def test_parse_aria_reads_back_what_format_aria_writes(m):
    again = parse_aria(format_aria(m))
    assert (again.intro, again.cairns, again.lines, again.points) == \
        (m.intro, m.cairns, m.lines, m.points)


@settings(max_examples=150, deadline=None)
@given(aria_maps, st.data(), st.sampled_from(["1 2 3", "a b c d", "12 x", "0 0 0 0 0",
                                              "Cairn: Goal 1 2", "Cairn: Goal x 0 0 \"\" I \"\"",
                                              "just words"]))
def test_parse_aria_names_the_line_it_cannot_read(m, data, junk):
    rows = format_aria(m).splitlines()
    lines_at, data_at = rows.index("LINES"), rows.index("DATA")
    if junk.startswith("Cairn") or junk == "just words":
        at = data.draw(st.integers(1, lines_at))          # in the metadata
    elif junk in ("12 x",) or len(junk.split()) != 2:
        at = data.draw(st.integers(lines_at + 1, data_at))  # among the LINES
    else:
        at = data.draw(st.integers(data_at + 1, len(rows)))  # among the DATA
    rows.insert(at, junk)
    with pytest.raises(AriaSyntaxError) as exc:
        parse_aria("\n".join(rows))
    assert exc.value.problems[0].line == at + 1


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_parse_aria_of_any_text_returns_a_map_or_raises_its_syntax_error(text):
    try:
        parse_aria(text)
    except AriaSyntaxError as exc:
        lines = max(len(text.splitlines()), 1)
        assert all(1 <= p.line <= lines for p in exc.problems)


def test_import_aria_of_a_map_without_lines_or_points_says_there_is_nothing(tmp_path):
    r, out = import_map(tmp_path, '2D-Map\nCairn: Goal 0 0 0 "" ICON "a"\nLINES\nDATA\n',
                        "empty.map")
    assert r.exit_code == 1
    assert "empty.map: the map has no LINES and no DATA" in r.output
    assert not out.exists()


def test_import_aria_without_a_home_leaves_point_1_to_the_user(tmp_path):
    no_home = "\n".join(ln for ln in HAND_MAP.splitlines() if "RobotHome" not in ln) + "\n"
    r, out = import_map(tmp_path, no_home, "nohome.map")
    assert r.exit_code == 0, r.output
    assert "write point 1 (the start) yourself" in r.stdout
    wp = parse_interpoints((out / "interpoints.txt").read_text())
    assert 1 not in wp.points and "E303" in {d.code for d in wp.diagnostics}


def test_the_ias_floor_exported_imported_and_exported_again_is_the_same_file(tmp_path):
    first, again = tmp_path / "ias.map", tmp_path / "again.map"
    assert runner.invoke(app, ["export", "aria", "--out", str(first)]).exit_code == 0
    r = runner.invoke(app, ["import", "aria", str(first), "--out", str(tmp_path / "floor")])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["export", "aria", "--map", str(tmp_path / "floor"), "--out",
                            str(again)])
    assert r.exit_code == 0, r.output
    assert again.read_bytes() == first.read_bytes()
