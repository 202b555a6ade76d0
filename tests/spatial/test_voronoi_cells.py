"""Bounded Voronoi areas on hand-built frames whose answers follow from the geometry."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from matchlab.spatial.reference import shapely_areas
from matchlab.errors import AnalysisError
from matchlab.model import ROBOCUP_2D_PITCH
from matchlab.spatial import cell_areas, cell_polygons, diagram, team_cell_areas, team_share

BOX = (-50.0, -30.0, 50.0, 30.0)  # 100 x 60 = 6000


def areas(*pts):
    return cell_areas(np.array([pts], dtype=float), BOX)[0]


def test_two_players_split_at_their_bisector():
    np.testing.assert_allclose(areas((-10, 0), (10, 0)), [3000, 3000], atol=1e-9)
    # bisector x = 10: 60 m of length on the left, 40 on the right, 60 m wide
    np.testing.assert_allclose(areas((0, 0), (20, 0)), [3600, 2400], atol=1e-9)


def test_symmetric_square_gives_four_quarters_and_no_diagonal_neighbours():
    pts = np.array([[(-10, -10), (10, -10), (10, 10), (-10, 10)]], dtype=float)
    d = diagram(pts, BOX)
    np.testing.assert_allclose(d.areas[0], 1500, atol=1e-9)
    # the four cells meet in one point: the diagonal pairs share no edge of positive length
    expected = np.array([[0, 1, 0, 1], [1, 0, 1, 0], [0, 1, 0, 1], [1, 0, 1, 0]], dtype=bool)
    assert (d.adjacent[0] == expected).all()
    np.testing.assert_allclose(d.edge_length[0, 0, 1], 30.0, atol=1e-9)  # from (0,-30) to (0,0)


def test_collinear_players_get_strips():
    np.testing.assert_allclose(areas((-30, 0), (0, 0), (30, 0)), [35 * 60, 30 * 60, 35 * 60], atol=1e-9)
    # collinear along a diagonal too (no bisector is axis-aligned)
    pts = np.array([[(-20, -12), (0, 0), (20, 12)]], dtype=float)
    np.testing.assert_allclose(cell_areas(pts, BOX), shapely_areas(pts, BOX), atol=1e-9)


def test_player_on_the_touch_line_is_an_ordinary_player():
    # bisector y = 10: the player on y = 30 owns the top 20 m
    np.testing.assert_allclose(areas((0, 30), (0, -10)), [2000, 4000], atol=1e-9)
    np.testing.assert_allclose(areas((50, 30), (-50, -30)).sum(), 6000, atol=1e-9)


def test_players_outside_keep_their_position():
    # 4 m off the touch line, bisector y = 17: he still owns the 13 m strip next to it
    np.testing.assert_allclose(areas((0, 34), (0, 0)), [100 * 13, 100 * 47], atol=1e-9)
    # mirror images across the touch line: the bisector is the line itself, the outside one owns nothing
    np.testing.assert_allclose(areas((0, 35), (0, 25)), [0, 6000], atol=1e-9)
    # far off the pitch behind another player: no area at all
    np.testing.assert_allclose(areas((0, 80), (0, 20)), [0, 6000], atol=1e-9)


def test_coincident_players_share_their_cell():
    a = areas((5, 5), (5, 5), (-20, 0))
    single = areas((5, 5), (-20, 0))
    np.testing.assert_allclose(a, [single[0] / 2, single[0] / 2, single[1]], atol=1e-9)
    d = diagram(np.array([[(5, 5), (5, 5), (-20, 0)]], dtype=float), BOX)
    assert d.adjacent[0, 0, 1] and d.adjacent[0, 1, 0] and d.adjacent[0, 1, 2]


def test_absent_players_are_left_out():
    a = areas((0, 0), (np.nan, np.nan), (20, 0))
    assert np.isnan(a[1])
    np.testing.assert_allclose(a[[0, 2]], [3600, 2400], atol=1e-9)
    np.testing.assert_allclose(areas((1, 2)), [6000], atol=1e-9)
    assert np.isnan(cell_areas(np.full((3, 4, 2), np.nan), BOX)).all()


def test_small_layouts_in_bulk_match_shapely():
    # the Voronoi-game use: thousands of candidate layouts of a few pieces in a 64 x 48 arena
    rng = np.random.default_rng(7)
    arena = (0.0, 0.0, 64.0, 48.0)
    for P in (2, 3, 5, 10):
        pts = rng.uniform((0, 0), (64, 48), size=(400, P, 2)).round(0)  # integer grid: ties happen
        pts[::7, 0] = pts[::7, 1]  # some exact duplicates
        ours = cell_areas(pts, arena)
        np.testing.assert_allclose(np.nansum(ours, axis=1), 64 * 48, atol=1e-8)
        distinct = np.array([len(np.unique(p, axis=0)) == P for p in pts])
        np.testing.assert_allclose(ours[distinct], shapely_areas(pts[distinct], arena), atol=1e-6)


def test_random_frames_sum_to_the_pitch():
    rng = np.random.default_rng(3)
    pts = rng.uniform((-56, -37), (56, 37), size=(300, 22, 2))  # some off the pitch
    pts[rng.random((300, 22)) < 0.1] = np.nan
    a = cell_areas(pts, ROBOCUP_2D_PITCH.bounds)
    np.testing.assert_allclose(np.nansum(a, axis=1), ROBOCUP_2D_PITCH.area, atol=1e-7)
    np.testing.assert_allclose(a, shapely_areas(pts, ROBOCUP_2D_PITCH.bounds), atol=1e-6)


def test_polygons_are_the_cells():
    rng = np.random.default_rng(5)
    pts = rng.uniform((-50, -30), (50, 30), size=(9, 2))
    pts[3] = (0, 40)  # off the pitch, owns a strip
    pts[4] = (0, 120)  # far off: no cell
    polys = cell_polygons(pts, BOX)
    a = cell_areas(pts[None], BOX)[0]
    assert polys[4] is None
    for p, area in zip(polys, a):
        if p is None:
            continue
        poly = shapely.Polygon(p)
        assert poly.is_valid and poly.exterior.is_ccw
        assert abs(poly.area - area) < 1e-6


def test_team_functions_and_shapes():
    players = np.full((2, 2, 3, 2), np.nan)
    players[:, 0, 0] = (-20, 0)
    players[:, 1, 0] = (20, 0)
    players[1, 1, 2] = (-40, 30)  # in the left player's space: takes some of it
    a = team_cell_areas(players, ROBOCUP_2D_PITCH)
    assert a.shape == (2, 2, 3)
    np.testing.assert_allclose(a[0, :, 0], [ROBOCUP_2D_PITCH.area / 2] * 2)
    share = team_share(a, ROBOCUP_2D_PITCH)
    np.testing.assert_allclose(share.sum(axis=1), 1.0)
    np.testing.assert_allclose(team_share(players, ROBOCUP_2D_PITCH, percent=True), 100 * share)
    assert share[1, 1] > 0.5


def test_bad_input_raises_the_domain_error():
    with pytest.raises(AnalysisError):
        cell_areas(np.zeros((3, 2)), BOX)
    with pytest.raises(AnalysisError):
        cell_areas(np.zeros((1, 3, 2)), (0, 0, -1, 1))
