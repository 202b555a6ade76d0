"""The one-round Voronoi game: areas of known layouts, strategies, series (thesis §3.3.3)."""

import numpy as np
import pytest
import shapely

from matchlab.games import (
    TABLE_3_5_ROWS,
    Arena,
    one_round_match,
    one_round_series,
    play_one_round,
    random_opponents,
)
from matchlab.games.voronoi_strategies import _segment_picks, get_strategy
from matchlab.games.voronoi_structures import (
    Segments,
    bounded_cells,
    circumcircles,
    empty_circles,
    segments,
)
from matchlab.spatial.voronoi import cell_areas

ARENA = Arena()  # 64 x 48, bounds (-32, -24, 32, 24)
RNG = np.random.default_rng(0)


def _place(name, opp, n, arena=ARENA):
    return get_strategy(name)(np.asarray(opp, float), n, arena, RNG, cell_areas)


def test_table_3_5_lists_ten_strategies():
    assert TABLE_3_5_ROWS == ("Random", "Optimal", "One-on-one", "Two-on-one", "Radius", "Overlap",
                         "Exclusive Radius", "Exclusive Overlap", "Vertices", "Grid")


def test_one_on_one_marks_from_the_centroid_side():
    # A lone opponent at (-24, 0) owns the arena; its centroid (0, 0) lies to its right, so the
    # marker stands at (-23, 0) and the bisector x = -23.5 leaves it 55.5 x 48 units².
    g = play_one_round("One-on-one", opponents=np.array([[-24.0, 0.0]]), players=1,
                       areas=cell_areas)
    assert np.allclose(g.home, [[-23.0, 0.0]])
    assert g.areas_home.sum() == pytest.approx(55.5 * 48)
    assert g.home_pct == pytest.approx(100 * 2664 / 3072)


def test_two_on_one_takes_over_a_cell():
    # Two pieces either side of the opponent leave it the strip -24.5 < x < -23.5.
    g = play_one_round("Two-on-one", opponents=np.array([[-24.0, 0.0]]), players=2,
                       areas=cell_areas)
    assert sorted(g.home[:, 0].tolist()) == [-25.0, -23.0]
    assert g.areas_away.sum() == pytest.approx(48.0)


def test_grid_is_fekete_meijers_1_by_n_line():
    home = _place("Grid", [[0.0, 10.0]], 5)
    assert np.allclose(home[:, 1], 0.0)
    assert np.allclose(home[:, 0], -32 + 12.8 * (np.arange(5) + 0.5))
    # Alone on the arena the five pieces split it into equal 12.8 x 48 strips.
    assert np.allclose(cell_areas(home[None], ARENA.bounds)[0], 12.8 * 48)


def test_vertices_go_to_the_most_remote_corners():
    home = _place("Vertices", [[-24.0, 0.0]], 2)
    assert sorted(map(tuple, home.tolist())) == [(32.0, -24.0), (32.0, 24.0)]


def test_optimal_matches_an_independent_brute_force():
    small = Arena(width=12, height=8)
    opp = np.array([[-2.3, 0.6], [3.1, -1.7]])
    home = _place("Optimal", opp, 1, small)
    box = small.bounds
    best = max(((x, y) for x in range(-6, 7) for y in range(-4, 5)),
               key=lambda p: bounded_cells(np.vstack([opp, [p]]), box)[-1].area)
    assert tuple(home[0]) == best


def test_areas_of_a_known_layout_agree_with_shapely():
    opp = random_opponents(4, 2)
    home = _place("Two-on-one", opp, 5)
    layout = np.vstack([home, opp])
    ref = np.array([c.area for c in bounded_cells(layout, ARENA.bounds)])
    assert np.allclose(cell_areas(layout[None], ARENA.bounds)[0], ref)
    assert ref.sum() == pytest.approx(64 * 48)


def test_circumcircle_of_a_right_triangle():
    c, r = circumcircles(np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]))
    assert np.allclose(c, [[2.0, 1.5]]) and np.allclose(r, [2.5])
    assert circumcircles(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))[0].shape == (0, 2)


def test_empty_circles_of_a_lone_piece_sit_on_the_corners():
    c, r = empty_circles(np.array([[-24.0, 0.0]]), ARENA.bounds)
    assert sorted(map(tuple, c.tolist())) == [(-32, -24), (-32, 24), (32, -24), (32, 24)]
    assert np.allclose(sorted(r), sorted([np.hypot(8, 24)] * 2 + [np.hypot(56, 24)] * 2))


def test_two_overlapping_circles_make_three_segments():
    seg = segments(np.array([[-5.0, 0.0], [5.0, 0.0]]), np.array([8.0, 8.0]), ARENA.bounds, 0.1)
    assert len(seg) == 3
    lens = int(np.flatnonzero(seg.cover.all(1))[0])
    # Lens of two radius-8 circles 10 apart: 2 r² acos(d / 2r) - (d / 2) sqrt(4 r² - d²).
    exact = 2 * 64 * np.arccos(10 / 16) - 5 * np.sqrt(256 - 100)
    assert seg.areas[lens] == pytest.approx(exact, rel=0.02)
    assert np.allclose(seg.centres[lens], [0.0, 0.0], atol=0.1)


def test_exclusive_weak_marking_discards_used_circles():
    # Circles of radii 10, 9, 1, 3; segment 0 lies in circles 0 and 1, the others in one each.
    cover = np.array([[1, 1, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], bool)
    seg = Segments(cover, np.ones(5), np.zeros((5, 2)), np.zeros((1, 1), int), np.zeros((1, 1, 2)))
    radii = np.array([10.0, 9.0, 1.0, 3.0])
    assert _segment_picks(seg, radii, 5, "radius", exclusive=False).tolist() == [0, 1, 2, 4, 3]
    # After segment 0, circles 0 and 1 no longer count: segment 4 (circle 3) is next.
    assert _segment_picks(seg, radii, 5, "radius", exclusive=True).tolist() == [0, 4, 3, 1, 2]
    assert _segment_picks(seg, radii, 1, "overlap", exclusive=False).tolist() == [0]


@pytest.mark.parametrize("name", ["Radius", "Overlap", "Exclusive Radius", "Exclusive Overlap"])
def test_weak_marking_places_distinct_pieces_inside_the_arena(name):
    for game in range(3):
        home = _place(name, random_opponents(0, game), 5)
        assert home.shape == (5, 2)
        assert len({tuple(p) for p in np.round(home, 9).tolist()}) == 5
        assert (np.abs(home[:, 0]) <= 32).all() and (np.abs(home[:, 1]) <= 24).all()


def test_every_strategy_meets_the_same_opponents():
    a = play_one_round("Grid", seed=3, game=7, areas=cell_areas)
    b = play_one_round("Vertices", seed=3, game=7, areas=cell_areas)
    assert np.array_equal(a.away, b.away)
    assert np.array_equal(a.away, random_opponents(3, 7))
    assert not np.array_equal(a.away, random_opponents(3, 8))


def test_series_follow_table_3_5s_order_of_strategies():
    # Table 3.5: One-on-one won all 100 games, Two-on-one all 100, Grid 73, Vertices 5.
    means = {}
    for name in ("One-on-one", "Two-on-one", "Grid", "Vertices"):
        s = one_round_series(name, games=20, seed=0, areas=cell_areas)
        means[name] = s.mean_pct
        counts, edges = s.histogram()
        assert counts.sum() == 20 and edges[0] == 0 and edges[-1] == 100
        if name in ("One-on-one", "Two-on-one"):
            assert s.wins == 20
    assert means["One-on-one"] > means["Two-on-one"] > means["Grid"] > 50 > means["Vertices"]


def test_series_are_deterministic_and_mappable():
    a = one_round_series("Random", games=6, seed=2, areas=cell_areas)
    b = one_round_series("Random", games=6, seed=2, areas=cell_areas,
                         map=lambda f, xs: [f(x) for x in reversed(list(xs))][::-1])
    assert np.array_equal(a.home_pct, b.home_pct)
    d = a.to_dict()
    assert d["games"] == 6 and d["wins"] == int((a.home_pct > 50).sum())


def test_one_round_replay_shows_the_opponents_first():
    g = play_one_round("One-on-one", seed=0, game=1, areas=cell_areas)
    m = one_round_match(g)
    m.validate()
    assert m.meta.league == "voronoi-game" and m.n_frames == 2
    assert np.isnan(m.players[0, 0]).all() and np.array_equal(m.players[1, 0], g.home)
    assert np.array_equal(m.players[0, 1], g.away) and m.pitch.length == 64


def test_shapely_cells_of_coincident_points_are_shared():
    cells = bounded_cells(np.array([[1.0, 1.0], [1.0, 1.0], [-5.0, 0.0]]), ARENA.bounds)
    assert cells[0].equals(cells[1]) and isinstance(cells[2], shapely.Polygon)
