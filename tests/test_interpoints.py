"""The waypoint language: every grammar rule of the thesis' user manual, every syntax code."""

from __future__ import annotations

import math

import pytest

from core.diagnostics import Severity
from core.interpoints import LocalizationKind, Orientation, parse_interpoints


def codes(text: str) -> list[str]:
    return [d.code for d in parse_interpoints(text).diagnostics]


def only(text: str):
    """The one diagnostic of ``text`` after a valid start point (line 2 is the test)."""
    diags = [d for d in parse_interpoints("1 1000 1000\n" + text).diagnostics
             if d.code not in ("W310",)]
    assert len(diags) == 1, diags
    return diags[0]


# ------------------------------------------------------------------ points


def test_point_coordinates_are_millimetres_converted_to_metres():
    p = parse_interpoints("1 21600 9600").points[1]
    assert (p.x, p.y) == pytest.approx((21.6, 9.6))


def test_final_angle_is_degrees_converted_to_radians():
    assert parse_interpoints("1 0 0 180").points[1].final_angle == pytest.approx(math.pi)


def test_final_angle_defaults_to_zero():
    assert parse_interpoints("1 0 0").points[1].final_angle == 0.0


def test_number_one_is_the_start_two_to_31_stations_32_up_intermediate():
    wp = parse_interpoints("1 0 0\n2 0 0\n31 0 0\n32 0 0\n")
    assert wp.points[1].is_start
    assert wp.points[2].is_station and wp.points[31].is_station
    assert wp.points[32].is_intermediate and not wp.points[32].is_station
    assert wp.stations == [2, 31]


def test_corner_localization_needs_no_parameters():
    loc = parse_interpoints("1 0 0 90 CORNER").points[1].localization
    assert loc.kind is LocalizationKind.CORNER


def test_corridor_localization_has_width_and_orientation():
    loc = parse_interpoints("1 0 0 180 CORRIDOR 2400 HORIZONTAL").points[1].localization
    assert loc.kind is LocalizationKind.CORRIDOR
    assert loc.width == pytest.approx(2.4)
    assert loc.orientation is Orientation.HORIZONTAL


def test_wall_localization_has_coordinate_and_orientation():
    loc = parse_interpoints("1 0 0 90 WALL 14450 VERTICAL").points[1].localization
    assert loc.kind is LocalizationKind.WALL
    assert loc.coord == pytest.approx(14.45)
    assert loc.orientation is Orientation.VERTICAL


def test_keywords_are_accepted_in_any_case():
    wp = parse_interpoints("1 0 0 0 corridor 2400 horizontal\n2 0 2000 0 Wall 0 Horizontal\n"
                           "edge 1 2 1.0 door 0 1000 horizontal\ncorner 0 0 45 convex\n")
    assert wp.points[1].localization.kind is LocalizationKind.CORRIDOR
    assert wp.edges[0].door.orientation is Orientation.HORIZONTAL
    assert wp.corners[0].convex


def test_comments_after_a_semicolon_are_ignored_anywhere():
    wp = parse_interpoints("; a comment\n1 0 0 ; start; here\n  ;; indented\n")
    assert list(wp.points) == [1] and wp.ok


def test_decimal_coordinates_are_accepted():
    assert parse_interpoints("1 1500.5 .5").points[1].x == pytest.approx(1.5005)


def test_points_remember_their_line():
    assert parse_interpoints("\n\n1 0 0").points[1].line == 3


# ------------------------------------------------------------------ edges


def test_edge_cost_defaults_to_one():
    e = parse_interpoints("1 0 0\n2 1000 0\nEDGE 1 2").edges[0]
    assert (e.a, e.b, e.cost, e.door) == (1, 2, 1.0, None)


def test_edge_with_relative_cost():
    assert parse_interpoints("1 0 0\n2 1000 0\nEDGE 1 2 1.2").edges[0].cost == 1.2


def test_edge_with_door_centre_and_orientation():
    e = parse_interpoints("1 0 0\n2 0 2000\nEDGE 1 2 1.0 DOOR 0 1000 HORIZONTAL").edges[0]
    assert (e.door.x, e.door.y) == pytest.approx((0.0, 1.0))
    assert e.door.orientation is Orientation.HORIZONTAL


def test_edge_key_is_undirected():
    wp = parse_interpoints("1 0 0\n2 1000 0\nEDGE 2 1")
    assert wp.edges[0].key == frozenset((1, 2))
    assert wp.edge(1, 2) is wp.edges[0]


# ------------------------------------------------------------------ corners


def test_corner_position_orientation_and_type():
    c = parse_interpoints("CORNER 16800 7700 45 CONVEX").corners[0]
    assert (c.x, c.y) == pytest.approx((16.8, 7.7))
    assert c.orientation == pytest.approx(math.pi / 4)
    assert c.convex


def test_concave_corner():
    assert not parse_interpoints("CORNER 0 0 225 CONCAVE").corners[0].convex


# ------------------------------------------------------------------ diagnostics


def test_diagnostic_has_line_column_span_code_message_and_hint():
    d = only("2 1000 abc")
    assert (d.line, d.col, d.end_col, d.code) == (2, 8, 11, "E202")
    assert d.severity is Severity.ERROR
    assert "abc" in d.message and d.hint


@pytest.mark.parametrize(("text", "code"), [
    ("FOO 1 2", "E201"),
    ("2 1000 x", "E202"),
    ("2 1000", "E203"),
    ("EDGE 1", "E203"),
    ("CORNER 1 2 45", "E203"),
    ("2 1000 1000 0 CORNER extra", "E204"),
    ("CORNER 1000 1000 45 CONVEX extra", "E204"),
    ("2.5 1000 1000", "E205"),
    ("EDGE 1 a", "E205"),
    ("2 1000 1000 0 DOORWAY", "E206"),
    ("2 1000 1000 0 CORRIDOR 2400 DIAGONAL", "E207"),
    ("2 1000 1000 0 WALL 0 UP", "E207"),
    ("CORNER 1000 1000 45 ROUND", "E208"),
    ("EDGE 1 1 1.0 GATE 0 0 HORIZONTAL", "E209"),
    ("2 -5 1000", "E210"),
    ("2 1000 1000 400", "E211"),
    ("CORNER 1000 1000 -45 CONVEX", "E211"),
    ("EDGE 1 1 0", "E212"),
    ("EDGE 1 1 -1.2", "E212"),
    ("2 1000 1000 0 CORRIDOR 0 HORIZONTAL", "E213"),
    ("2 1000 1000 CORNER", "E214"),
    ("EDGE 1 1 DOOR 0 0 HORIZONTAL", "E215"),
    ("9" * 5000 + " 1000 1000 0", "E216"),
    ("EDGE 1 " + "7" * 4400, "E216"),
])
def test_syntax_code(text, code):
    d = only(text)
    assert d.code == code and d.line == 2 and d.is_error


def test_unknown_command_spans_the_word():
    d = only("  FOO 1 2")
    assert (d.col, d.end_col) == (3, 6)


def test_missing_parameter_points_past_the_end_of_the_line():
    d = only("EDGE 1")
    assert d.col == len("EDGE 1") + 1


def test_only_the_first_missing_parameter_of_a_line_is_reported():
    assert only("2 1000 1000 0 CORRIDOR").code == "E203"


def test_parsing_goes_on_after_an_error():
    wp = parse_interpoints("1 0 0\nBAD\n2 1000 0\nEDGE 1 x\nEDGE 1 2\n")
    assert sorted(wp.points) == [1, 2] and len(wp.edges) == 1
    assert [d.code for d in wp.diagnostics] == ["E201", "E205"]


def test_a_line_with_an_error_adds_nothing_to_the_model():
    wp = parse_interpoints("1 0 0\n2 1000 0 0 WALL 5 UP\n")
    assert 2 not in wp.points


def test_diagnostics_are_sorted_by_line_and_column():
    ds = parse_interpoints("X\n1 0 0\nY\nEDGE 1 9\n").diagnostics
    assert [(d.line, d.col) for d in ds] == sorted((d.line, d.col) for d in ds)


def test_errors_make_the_file_not_ok_and_warnings_do_not():
    assert not parse_interpoints("1 0 0\nFOO").ok
    warn = parse_interpoints("1 0 0\n2 500 0\nEDGE 1 2 2.0\n")
    assert warn.diagnostics and all(not d.is_error for d in warn.diagnostics)
    assert warn.ok


def test_empty_file_only_lacks_the_start_point():
    assert codes("") == ["E303"]


def test_latin1_umlauts_in_comments_are_harmless():
    assert parse_interpoints("; Prozeßlabor, Ä\n1 0 0\n").ok


def test_decimal_comma_gets_a_hint():
    d = only("EDGE 1 1 1,2")
    assert d.code == "E202" and "1.2, not 1,2" in d.hint
