"""The map frame redraws what moves: the walls' raster is kept per view (MapStyle.walls) and
the strips of rows that did not change are reused (StripCache); the frame stays the same."""

from __future__ import annotations

from core.geometry import Pose
from core.interpoints import parse_interpoints
from core.world import parse_world
from robias_console.mapview import Viewport
from robias_console.tui.overlays import PALETTE, MapStyle, StripCache, canvas_strips, draw_map
from robias_console.tui.view import RobotView

WORLD = parse_world("width 6000\nheight 3000\n0 0 6000 0\n0 3000 6000 3000\n"
                    "0 0 0 3000\n6000 0 6000 3000\n3000 0 3000 1000\n3000 2000 3000 3000")
WAYPOINTS = parse_interpoints("2 1000 1500 0\n3 5000 1500 0\nEDGE 2 3 1.0")


def _frame(x: float, style: MapStyle, braille: bool = True):
    view = RobotView(estimate=Pose(x, 0.8, 0.0), sonar_ok=False)
    return draw_map(WORLD, WAYPOINTS, view, 60, 12, center=(3.0, 1.5), scale=0.11,
                    braille=braille, style=style)


def _cells(strips):
    return [[(seg.text, seg.style) for seg in strip] for strip in strips]


def test_rows_that_did_not_change_keep_their_strips_and_the_others_are_rebuilt():
    style, cache = MapStyle(), StripCache()
    first = cache.strips(_frame(1.5, style), PALETTE)
    cv = _frame(4.5, style)  # the robot moved along its row
    second = cache.strips(cv, PALETTE)
    same = [a is b for a, b in zip(first, second, strict=True)]
    assert any(same) and not all(same)
    assert _cells(second) == _cells(canvas_strips(cv, PALETTE))


def test_the_strips_of_another_palette_are_not_reused():
    style, cache = MapStyle(), StripCache()
    cv = _frame(1.5, style)
    first = cache.strips(cv, PALETTE)
    other = list(PALETTE)
    assert not any(a is b for a, b in zip(first, cache.strips(cv, other), strict=True))


def test_the_walls_raster_is_kept_while_the_view_stays_and_made_again_when_it_moves():
    style, cv = MapStyle(), _frame(1.5, MapStyle())
    vp = Viewport(60, 12, 3.0, 1.5, 0.11)
    kept = style.walls(WORLD, vp, cv)
    assert style.walls(WORLD, vp, cv) is kept
    assert style.walls(WORLD, vp.pan(1, 0), cv) is not kept
    assert style.walls(parse_world("width 6000\nheight 3000\n0 0 6000 0"), vp, cv) is not kept


def test_a_frame_drawn_with_warm_caches_is_the_frame_drawn_without():
    warm = MapStyle()
    for braille in (False, True):
        _frame(2.0, warm, braille)
        a, b = _frame(2.5, warm, braille), _frame(2.5, MapStyle(), braille)
        assert (a.codes == b.codes).all() and (a.styles == b.styles).all()
