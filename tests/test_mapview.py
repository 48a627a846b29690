"""The map rasteriser: Viewport (metres <-> cells) and Canvas (lines, points, text, Braille)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.world import parse_world
from robias_console.mapview import BRAILLE_BASE, Canvas, Viewport

IAS = parse_world((Path(__file__).resolve().parent.parent / "maps" / "ias" / "Ias.wld")
                  .read_text())


# ------------------------------------------------------------------ viewport


def test_fit_shows_the_whole_rectangle():
    vp = Viewport.fit((0.0, 0.0, 37.2, 30.0), 200, 60)
    x0, y0, x1, y1 = vp.bounds
    assert x0 <= 0.0 and y0 <= 0.0 and x1 >= 37.2 and y1 >= 30.0
    for x, y in ((0, 0), (37.2, 30.0), (0, 30.0), (37.2, 0)):
        c, r = vp.cell_of(x, y)
        assert 0 <= c < 200 and 0 <= r < 60


def test_a_row_covers_twice_the_metres_of_a_column():
    vp = Viewport(10, 10, 0.0, 0.0, scale=0.5)
    assert vp.row_scale == pytest.approx(1.0)
    c0, r0 = vp.to_cell(0.0, 0.0)
    c1, r1 = vp.to_cell(1.0, 1.0)
    assert (c1 - c0, r0 - r1) == pytest.approx((2.0, 1.0))


def test_row_zero_is_at_the_top():
    vp = Viewport.fit((0.0, 0.0, 10.0, 10.0), 20, 10)
    assert vp.cell_of(5.0, 9.9)[1] == 0 and vp.cell_of(5.0, 0.1)[1] == 9


def test_to_world_inverts_to_cell():
    vp = Viewport(80, 24, 12.0, 7.0, 0.3)
    c, r = vp.to_cell(np.array([1.0, 20.0]), np.array([2.0, -3.0]))
    x, y = vp.to_world(c, r)
    assert np.allclose(x, [1.0, 20.0]) and np.allclose(y, [2.0, -3.0])


def test_pan_moves_the_view_by_cells():
    vp = Viewport(80, 24, 10.0, 10.0, 0.5)
    p = vp.pan(4, 2)
    assert (p.cx, p.cy) == pytest.approx((12.0, 8.0))


def test_zoom_keeps_the_anchor_on_its_cell():
    vp = Viewport(80, 24, 10.0, 10.0, 0.5)
    z = vp.zoom(2.0, about=(14.0, 12.0))
    assert z.scale == pytest.approx(0.25)
    assert z.to_cell(14.0, 12.0) == pytest.approx(vp.to_cell(14.0, 12.0))


def test_zoom_rejects_nonsense():
    with pytest.raises(ValueError):
        Viewport(10, 10, 0, 0, 1).zoom(0.0)


def test_rows_for_keeps_the_aspect():
    assert Viewport.rows_for((0.0, 0.0, 40.0, 20.0), 80) == 20


# ------------------------------------------------------------------ canvas


def draw(segs, cols=11, rows=5, braille=False, bounds=(0.0, 0.0, 10.0, 8.0)):
    vp = Viewport.fit(bounds, cols, rows)
    c = Canvas(cols, rows, braille=braille)
    c.segments(np.array(segs, dtype=float), vp)
    return c, vp


def test_horizontal_and_vertical_lines_use_dash_and_bar():
    c, _ = draw([[0, 4, 10, 4], [5, 0, 5, 8]])
    text = c.render()
    assert "-" in text and "|" in text


def test_crossing_lines_merge_into_a_plus():
    c, vp = draw([[0, 4, 10, 4], [5, 0, 5, 8]])
    col, row = vp.cell_of(5.0, 4.0)
    assert c.lines()[row][col] == "+"


def test_diagonals_use_slashes():
    c, _ = draw([[0, 0, 10, 8]], cols=21, rows=9)
    assert "/" in c.render()
    c, _ = draw([[0, 8, 10, 0]], cols=21, rows=9)
    assert "\\" in c.render()


def test_segments_outside_the_view_draw_nothing():
    c, _ = draw([[100, 100, 200, 100], [-50, -50, -40, -60]])
    assert c.render() == "\n" * 4


def test_huge_coordinates_are_clipped_cheaply():
    c, _ = draw([[-1e12, 4, 1e12, 4]])
    assert c.lines()[2].strip() == "-" * 11


def test_lines_of_a_world_cover_its_walls():
    vp = Viewport.fit(IAS.bounds, 200, 60)
    c = Canvas(200, 60)
    c.segments(IAS.segments, vp)
    col, row = vp.cell_of(10.0, 8.4)  # the corridor wall of Prozesslabor 2
    assert c.lines()[row][col] in "-+"


def test_style_is_recorded_per_cell():
    vp = Viewport.fit((0.0, 0.0, 10.0, 8.0), 11, 5)
    c = Canvas(11, 5)
    c.segments(np.array([[0.0, 4.0, 10.0, 4.0]]), vp, style=3)
    assert set(np.unique(c.styles[2])) == {3}
    assert c.styles[0].max() == 0


def test_custom_character():
    vp = Viewport.fit((0.0, 0.0, 10.0, 8.0), 11, 5)
    c = Canvas(11, 5)
    c.segments(np.array([[0.0, 4.0, 10.0, 4.0]]), vp, char=":")
    assert c.lines()[2] == ":" * 11


def test_later_draws_paint_over_earlier_ones():
    vp = Viewport.fit((0.0, 0.0, 10.0, 8.0), 11, 5)
    c = Canvas(11, 5)
    c.segments(np.array([[0.0, 4.0, 10.0, 4.0]]), vp)
    c.points(np.array([[5.0, 4.0]]), vp, char="R", style=9)
    col, row = vp.cell_of(5.0, 4.0)
    assert c.lines()[row][col] == "R" and c.styles[row, col] == 9


def test_text_is_clipped_to_the_grid_and_wins_over_lines():
    c = Canvas(5, 2)
    c.text(3, 0, "hello")
    c.text(0, 7, "gone")
    assert c.lines() == ["   he", "     "]
    vp = Viewport.fit((0.0, 0.0, 4.0, 2.0), 5, 2)
    c.segments(np.array([[0.0, 1.5, 4.0, 1.5]]), vp)
    assert c.lines()[0][3:] == "he"


def test_text_at_a_world_point_can_be_centred():
    vp = Viewport.fit((0.0, 0.0, 10.0, 8.0), 11, 5)
    c = Canvas(11, 5)
    c.text_at(5.0, 4.0, "10", vp, centred=True)
    col, row = vp.cell_of(5.0, 4.0)
    assert c.lines()[row][col - 1:col + 1] == "10"


def test_circle_is_drawn_around_its_centre():
    vp = Viewport.fit((0.0, 0.0, 10.0, 10.0), 40, 20)
    c = Canvas(40, 20)
    c.circle(5.0, 5.0, 3.0, vp)
    col, row = vp.cell_of(5.0, 5.0)
    assert c.lines()[row][col] == " "
    assert c.lines()[row][vp.cell_of(8.0, 5.0)[0]] != " "


def test_clear_empties_the_canvas():
    c, _ = draw([[0, 4, 10, 4]])
    c.clear()
    assert c.render() == "\n" * 4


# ------------------------------------------------------------------ braille


def test_braille_cells_hold_two_by_four_dots():
    vp = Viewport(1, 1, 0.5, 1.0, scale=1.0)  # one cell: x 0..1, y 0..2
    c = Canvas(1, 1, braille=True)
    c.points(np.array([[0.25, 1.75]]), vp)  # top left dot
    assert ord(c.lines()[0]) == BRAILLE_BASE + 0x01
    c.points(np.array([[0.75, 0.25]]), vp)  # bottom right dot
    assert ord(c.lines()[0]) == BRAILLE_BASE + 0x01 + 0x80


def test_braille_vertical_line_fills_a_column_of_dots():
    vp = Viewport(1, 1, 0.5, 1.0, scale=1.0)
    c = Canvas(1, 1, braille=True)
    c.segments(np.array([[0.25, 0.0], [0.25, 2.0]]).reshape(1, 4), vp)
    assert ord(c.lines()[0]) == BRAILLE_BASE + 0x01 + 0x02 + 0x04 + 0x40


def test_braille_dots_accumulate_across_draws():
    vp = Viewport(1, 1, 0.5, 1.0, scale=1.0)
    c = Canvas(1, 1, braille=True)
    c.segments(np.array([[0.25, 0.0, 0.25, 2.0]]), vp)
    c.segments(np.array([[0.75, 0.0, 0.75, 2.0]]), vp)
    assert ord(c.lines()[0]) == BRAILLE_BASE + 0xFF


def test_braille_marks_at_least_the_cells_line_mode_marks():
    vp = Viewport.fit(IAS.bounds, 100, 30)
    text = Canvas(100, 30)
    text.segments(IAS.segments, vp)
    dots = Canvas(100, 30, braille=True)
    dots.segments(IAS.segments, vp)
    assert (dots.codes != ord(" ")).sum() >= (text.codes != ord(" ")).sum()


def test_runs_split_a_row_by_style():
    vp = Viewport.fit((0.0, 0.0, 10.0, 8.0), 11, 5)
    c = Canvas(11, 5)
    c.segments(np.array([[0.0, 4.0, 10.0, 4.0]]), vp, style=1)
    c.text(4, 2, "AB", style=2)
    assert c.runs(2) == [("----", 1), ("AB", 2), ("-----", 1)]
    assert "".join(t for t, _ in c.runs(2)) == c.lines()[2]


@pytest.mark.parametrize("braille", [False, True])
def test_painting_a_raster_draws_what_segments_draws(braille):
    w = IAS
    vp = Viewport.fit(w.bounds, 120, 40)
    direct, painted = Canvas(120, 40, braille=braille), Canvas(120, 40, braille=braille)
    for c in (direct, painted):
        c.text(10, 10, "label")
    direct.segments(w.segments, vp, 3)
    painted.paint(painted.raster(w.segments, vp), 3)
    assert np.array_equal(direct.codes, painted.codes)
    assert np.array_equal(direct.styles, painted.styles)


def test_a_raster_of_another_canvas_size_is_refused():
    vp = Viewport(10, 4, 5.0, 2.0, 1.0)
    r = Canvas(10, 4).raster([[0.0, 0.0, 9.0, 0.0]], vp)
    with pytest.raises(ValueError, match="another canvas"):
        Canvas(12, 4).paint(r)
