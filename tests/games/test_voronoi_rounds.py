"""The N-round Voronoi game: limited simultaneous moves, per-round areas (thesis §3.3, §3.5)."""

import numpy as np
import pytest

from matchlab.errors import AnalysisError
from matchlab.games import RoundsConfig, compare_rounds, play_rounds, rounds_match
from matchlab.games.voronoi_rounds import move_towards, starting_positions
from matchlab.spatial.voronoi import cell_areas

CFG = RoundsConfig(rounds=6, max_step=2.0)


def test_pieces_go_to_the_nearer_target_by_at_most_the_step():
    cur = np.array([[0.0, 0.0], [10.0, 0.0]])
    new = move_towards(cur, np.array([[10.0, 1.0], [0.0, 5.0]]), max_step=2.0)
    assert np.allclose(new, [[0.0, 2.0], [10.0, 1.0]])  # matched by distance, step capped


def test_moves_are_limited_and_areas_add_up():
    g = play_rounds("One-on-one", "Radius", seed=1, game=0, config=CFG, areas=cell_areas)
    assert g.positions.shape == (7, 2, 5, 2)
    step = np.hypot(*np.moveaxis(np.diff(g.positions, axis=0), -1, 0))
    assert step.max() <= 2.0 + 1e-9
    start = starting_positions(1, 0, CFG)
    assert np.array_equal(g.positions[0], start)
    assert (start[0, :, 0] <= 0).all() and (start[1, :, 0] >= 0).all()
    away = cell_areas(g.positions.reshape(7, 10, 2), CFG.arena.bounds)[:, 5:].sum(1)
    assert np.allclose(g.home_pct + away * 100 / 3072, 100)


def test_one_on_one_cannot_beat_the_grid():
    # Each grid piece sits on its cell's centroid, where "there is no position for which the
    # portion of A closer to h is greater" (§3.3.2): the markers settle 1 unit to the +x side
    # of the pieces at x = -25.6 + 12.8 k and hold 4 strips 6.4 wide and one 5.9 wide.
    g = play_rounds("One-on-one", "Grid", seed=0, game=0,
                    config=RoundsConfig(rounds=30, max_step=2.0), areas=cell_areas)
    assert g.home_pct[-1] == pytest.approx(100 * (4 * 6.4 + 5.9) * 48 / 3072)


def test_rounds_are_deterministic_by_seed():
    a = play_rounds("Random", "Mix", seed=4, game=2, config=CFG, areas=cell_areas)
    b = play_rounds("Random", "Mix", seed=4, game=2, config=CFG, areas=cell_areas)
    assert np.array_equal(a.positions, b.positions)


def test_comparison_returns_per_round_areas_for_every_pairing():
    r = compare_rounds(["One-on-one", "Mix"], games=2, seed=0, config=CFG, areas=cell_areas)
    assert r.mean_pct.shape == (2, 2, 7) and r.wins.shape == (2, 2)
    # Game g of every pairing starts from the same positions, so round 0 agrees everywhere.
    assert np.allclose(r.mean_pct[..., 0], r.mean_pct[0, 0, 0])
    assert sorted(r.ranking()) == ["Mix", "One-on-one"]
    assert len(r.to_dict()["mean_pct_by_round"][0]) == 7


def test_rounds_replay_has_one_frame_per_round():
    g = play_rounds("Two-on-one", "Overlap", seed=0, game=0, config=CFG, areas=cell_areas)
    m = rounds_match(g)
    m.validate()
    assert m.n_frames == 7 and np.array_equal(m.players, g.positions)


def test_bad_round_settings_are_refused():
    with pytest.raises(AnalysisError):
        RoundsConfig(max_step=0)
