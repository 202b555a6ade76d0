"""The STPG engine, tournaments and replays."""

import numpy as np
import pytest

from matchlab.errors import AnalysisError
from matchlab.games import (
    StpgConfig,
    WinCondition,
    play_task,
    run_game,
    stpg_match,
    tournament,
    tournament_tasks,
)

SMALL = StpgConfig(width=15, height=9, ticks=30)


def test_openings_mirror_each_other_in_their_own_halves():
    pos = StpgConfig().opening_positions()
    assert pos.shape == (2, 5, 2)
    assert (pos[0, :, 0] < 31 // 2).all() and (pos[1, :, 0] > 31 // 2).all()
    assert np.array_equal(pos[1, :, 0], 30 - pos[0, :, 0])
    assert np.array_equal(pos[1, :, 1], pos[0, :, 1])
    assert set(pos[0, :, 1].tolist()) == {5, 10, 15}  # symmetric about the centre row


def test_moves_are_legal_every_tick():
    g = run_game(SMALL, "Random", "Cooperative", seed=3)
    steps = np.abs(np.diff(g.positions.astype(int), axis=0)).max(-1)
    assert steps.max() == 1  # one cell at most, diagonals included
    flat = g.positions.reshape(len(g.positions), -1, 2)
    for frame in flat:
        assert len({tuple(p) for p in frame.tolist()}) == len(frame)  # never two on a cell
    assert (flat[..., 0] < SMALL.width).all() and (flat[..., 1] < SMALL.height).all()


def test_same_seed_same_game_other_seed_other_game():
    a = run_game(SMALL, "Random", "Greedy", seed=11)
    b = run_game(SMALL, "Random", "Greedy", seed=11)
    c = run_game(SMALL, "Random", "Greedy", seed=12)
    assert np.array_equal(a.positions, b.positions) and a.winner == b.winner
    assert not np.array_equal(a.positions, c.positions)


def test_stationary_teams_draw_on_a_symmetric_pitch():
    g = run_game(SMALL, "Stationary", "Stationary", seed=0)
    assert g.winner is None and g.areas[-1, 0] == g.areas[-1, 1]
    assert g.end_tick == SMALL.ticks


def test_a_first_to_condition_ends_the_game_early():
    # Mark closes in on Stationary and takes most of the 135 cells within a few ticks.
    cfg = StpgConfig(width=15, height=9, ticks=60, condition=WinCondition("iii", cells=75))
    g = run_game(cfg, "Mark", "Stationary", seed=0)
    assert g.winner == 0 and g.end_tick < 60
    assert g.areas[-1, 0] >= 75 and (g.areas[1:-1, 0] < 75).all()


def test_bad_openings_are_refused():
    with pytest.raises(AnalysisError):
        StpgConfig(openings=(((0, 0),) * 5, ((1, 1),) * 5)).opening_positions()


def test_cooperative_beats_stationary_as_in_table_3_3():
    # Table 3.3: Cooperative won all ten of its games against Stationary.
    r = tournament(["Stationary", "Cooperative"], games=3, seed=0)
    assert r.wins[1, 0] == 3 and r.wins[0, 1] == 0


def test_unordered_tables_are_complementary_and_map_independent():
    names = ["Random", "Greedy", "Mark"]
    r = tournament(names, games=2, seed=5, config=SMALL)
    total = r.wins + r.wins.T + r.draws
    assert (total[~np.eye(3, dtype=bool)] == 2).all()
    assert np.isnan(np.diag(r.areas)).all()

    def backwards(fn, items):  # run the tasks in reverse, hand the results back in order
        return list(reversed([fn(t) for t in reversed(list(items))]))

    again = tournament(names, games=2, seed=5, config=SMALL, map=backwards)
    assert np.array_equal(r.wins, again.wins) and np.allclose(r.areas, again.areas, equal_nan=True)


def test_ordered_pairing_plays_both_directions():
    tasks = tournament_tasks(["Random", "Greedy"], games=3, pairing="ordered", config=SMALL)
    assert sorted({(t.home, t.away) for t in tasks}) == [("Greedy", "Random"), ("Random", "Greedy")]
    assert len(tasks) == 6 and len({t.seed for t in tasks}) == 6
    outcome = play_task(tasks[0])
    assert 0 <= outcome.home_pct <= 100 and outcome.home_pct + outcome.away_pct <= 100


def test_replay_is_a_valid_match_in_centred_units():
    g = run_game(SMALL, "Mark", "Avoid", seed=2)
    m = stpg_match(g)
    m.validate()
    assert m.meta.league == "stpg" and m.n_frames == len(g.positions)
    assert m.players.shape == (len(g.positions), 2, 5, 2)
    # cell (0, 0) is drawn at (-W/2 + 0.5, -H/2 + 0.5)
    x0, y0 = g.positions[0, 0, 0]
    assert m.players[0, 0, 0].tolist() == [x0 + 0.5 - 7.5, y0 + 0.5 - 4.5]
    assert np.abs(m.players[..., 0]).max() < 7.5 and np.isnan(m.ball).all()
    assert m.meta.params["areas_cells"][-1] == g.areas[-1].tolist()
