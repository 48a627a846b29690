"""The Saphira world language (DESIGN 4.1): grammar rules and diagnostic codes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.world import parse_world

IAS_WORLD_TEXT = (Path(__file__).resolve().parent.parent / "maps" / "ias" / "Ias.wld").read_text()

HEAD = "width 10000\nheight 5000\n"
BORDER = "0 0 10000 0\n10000 0 10000 5000\n10000 5000 0 5000\n0 5000 0 0\n"


def codes(text: str) -> list[str]:
    return [d.code for d in parse_world(text).diagnostics]


def test_width_and_height_are_millimetres():
    w = parse_world(HEAD)
    assert (w.width, w.height) == (10.0, 5.0)
    assert w.bounds == (0.0, 0.0, 10.0, 5.0)


def test_a_line_starting_with_a_number_is_a_segment_in_metres():
    w = parse_world(HEAD + "0 8400 1300 8400\n")
    assert w.segments.tolist() == [[0.0, 8.4, 1.3, 8.4]]


def test_segments_remember_their_source_line():
    assert parse_world(HEAD + "\n0 0 1000 0\n").lines.tolist() == [4]


def test_comments_start_anywhere_with_a_semicolon():
    w = parse_world(";;; title\n" + HEAD + BORDER + "0 0 0 5000 ; World fronteers\n")
    assert len(w.segments) == 5 and w.diagnostics == ()


def test_directives_accept_any_case():
    assert parse_world("WIDTH 10000\nHeight 5000\nPOSITION 1 1 0\n" + BORDER).diagnostics == ()


def test_push_makes_segments_relative_to_a_rotated_frame():
    w = parse_world(HEAD + "push 1000 0 90\n0 0 500 0\npop\n")
    assert w.segments.round(9).tolist() == [[1.0, 0.0, 1.0, 0.5]]


def test_pushes_nest_and_pop_returns_to_the_previous_frame():
    w = parse_world(HEAD + "push 1000 0 0\npush 1000 0 0\n0 0 100 0\npop\n0 0 100 0\npop\n"
                    "0 0 100 0\n")
    assert w.segments[:, 0].round(9).tolist() == [2.0, 1.0, 0.0]


def test_position_is_the_start_pose_in_metres_and_radians():
    w = parse_world(HEAD + "position 2000 1000 180\n")
    assert (w.start.x, w.start.y) == (2.0, 1.0)
    assert abs(w.start.theta) == pytest.approx(math.pi)


def test_position_is_relative_to_the_current_frame():
    w = parse_world(HEAD + "push 1000 1000 90\nposition 1000 0 0\npop\n")
    assert (w.start.x, w.start.y, w.start.theta) == pytest.approx((1.0, 2.0, math.pi / 2))


def test_visible_none_marks_segments_invisible_to_both_sensors():
    w = parse_world(HEAD + ";@visible none\n0 0 1000 0\n;@visible all\n0 0 0 1000\n")
    assert w.laser_visible.tolist() == [False, True]
    assert w.sonar_visible.tolist() == [False, True]


def test_visible_laser_only():
    w = parse_world(HEAD + ";@visible laser\n0 0 1000 0\n")
    assert (w.laser_visible[0], w.sonar_visible[0]) == (True, False)


def test_arrays_are_read_only():
    w = parse_world(HEAD + "0 0 1000 0\n")
    with pytest.raises(ValueError):
        w.segments[0, 0] = 5.0


def test_contains():
    w = parse_world(HEAD)
    assert w.contains(10.0, 5.0) and not w.contains(10.1, 1.0)


@pytest.mark.parametrize(("text", "code"), [
    (HEAD + "wall 0 0 1 1\n", "E101"),
    (HEAD + "0 0 1000\n", "E102"),
    (HEAD + "push 1 2\n", "E102"),
    (HEAD + "push 1 1 1\npop now\n", "E102"),
    (HEAD + "0 0 x 1000\n", "E103"),
    (HEAD + "0 0 1e999 1000\n", "E103"),
    ("width -5\nheight 5000\n", "E104"),
    (HEAD + "pop\n", "E105"),
    (HEAD + "push 0 0 0\n", "E106"),
    ("height 5000\n", "E107"),
    ("width 5000\n", "E107"),
    (HEAD + "5 5 5 5\n", "W108"),
    (HEAD + "0 0 20000 0\n", "W109"),
    (HEAD + ";@visible people\n", "W110"),
    (HEAD + "width 8000\n", "W111"),
    (HEAD + "position 1 1 0\nposition 2 2 0\n", "W111"),
    (HEAD + "position 20000 1000 0\n", "W112"),
    (HEAD + "0 0 10000 0\n10000 0 10000 5000\n10000 5000 0 5000\n", "W113"),
    ("width 1e300\nheight 5000\n", "E116"),
    (HEAD + "0 0 1e300 0\n", "E116"),
    (HEAD + "push 300000 0 0\n0 0 200000 0\npop\n", "E116"),
    (HEAD + "push 0 0 1e308\npop\n", "E117"),
    (HEAD + "position 1000 1000 99999\n", "E117"),
    (HEAD + "0 0 200000 0\n" * 501, "E118"),
])
def test_world_code(text, code):
    assert code in codes(text)


def test_border_drawn_in_pieces_is_complete():
    pieces = "0 0 4000 0\n4000 0 10000 0\n10000 0 10000 5000\n0 5000 10000 5000\n0 0 0 5000\n"
    assert "W113" not in codes(HEAD + pieces)


def test_border_with_a_hole_is_incomplete():
    holed = BORDER.replace("0 0 10000 0\n", "0 0 4000 0\n5000 0 10000 0\n")
    assert "W113" in codes(HEAD + holed)


def test_a_size_that_is_not_positive_also_leaves_the_world_without_that_size():
    assert codes("width -5\nheight 5000\n") == ["E107", "W113", "E104"]


def test_error_codes_are_errors_and_warning_codes_warnings():
    for d in parse_world(HEAD + "foo\n5 5 5 5\n").diagnostics:
        assert d.is_error == d.code.startswith("E")


def test_diagnostic_spans_the_offending_token():
    d = parse_world(HEAD + BORDER + "0 0 abc 1000\n").diagnostics[0]
    assert (d.line, d.col, d.end_col) == (7, 5, 8)


def test_bad_lines_are_skipped_and_parsing_goes_on():
    w = parse_world(HEAD + BORDER + "0 0 x 1\n0 0 1000 0\nfoo\n0 0 0 1000\n")
    assert len(w.segments) == 6 and [d.code for d in w.diagnostics] == ["E103", "E101"]


def test_missing_size_is_derived_from_the_geometry():
    w = parse_world("0 0 3000 2000\n")
    assert (w.width, w.height) == (3.0, 2.0) and not w.ok


def test_empty_world_has_no_segments():
    w = parse_world(HEAD)
    assert w.segments.shape == (0, 4) and w.ok


def test_rotation_by_right_angles_keeps_coordinates_exact():
    w = parse_world(HEAD + "push 21600 0 90\n7200 0 7200 8300\npop\n")
    assert np.array_equal(w.segments, np.array([[21.6, 7.2, 13.3, 7.2]]))



# ------------------------------------------------------------------ property tests

WORDS = st.sampled_from(["width", "height", "push", "pop", "position", ";@visible", "none",
                         "laser", "all", "0", "-1", "90", "1e309", "1e300", "nan", "37200",
                         "8400", ";", "x", "\t", "ä", "+", ".", "99999999999999999999"])
WLINE = st.lists(WORDS, max_size=7).map(" ".join)
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def well_formed(w, text: str) -> None:
    n = max(len(text.splitlines()), 1)
    for d in w.diagnostics:
        assert 1 <= d.line <= n and 1 <= d.col <= d.end_col and d.hint
        assert d.is_error == d.code.startswith("E")
    assert w.segments.shape[1] == 4 and np.isfinite(w.segments).all()
    assert len(w.segments) == len(w.laser_visible) == len(w.sonar_visible) == len(w.lines)
    assert w.width > 0 and w.height > 0


@SETTINGS
@given(st.text(max_size=400))
def test_arbitrary_text_gives_diagnostics_not_exceptions(text):
    well_formed(parse_world(text), text)


@SETTINGS
@given(st.lists(WLINE, max_size=20).map("\n".join))
def test_directive_soup_gives_diagnostics_not_exceptions(text):
    well_formed(parse_world(text), text)


@SETTINGS
@given(st.data())
def test_mutated_ias_world_gives_diagnostics_not_exceptions(data):
    lines = IAS_WORLD_TEXT.splitlines()
    for _ in range(data.draw(st.integers(1, 5))):
        i = data.draw(st.integers(0, len(lines) - 1))
        op = data.draw(st.sampled_from(["delete", "replace", "insert", "duplicate"]))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "replace":
            toks = lines[i].split() or [""]
            toks[data.draw(st.integers(0, len(toks) - 1))] = data.draw(WORDS)
            lines[i] = " ".join(toks)
        elif op == "insert":
            lines.insert(i, data.draw(WLINE))
        else:
            lines.insert(i, lines[i])
    text = "\n".join(lines)
    well_formed(parse_world(text), text)
