"""Each STPG strategy's move on constructed positions (thesis §3.2.2)."""

import itertools

import numpy as np
import pytest

from matchlab.games.board import Board
from matchlab.games.stpg_strategies import STRATEGIES, get_strategy, strategy_name


def _choose(name, positions, width, height, p, seed=0):
    board = Board(np.array(positions), width, height)
    k = get_strategy(name)(board, p, np.random.default_rng(seed))
    return tuple(board.xy(board.candidates(p)[k]).tolist())


def test_names_are_the_ten_of_table_3_3():
    assert list(STRATEGIES) == ["Stationary", "Random", "Avoid", "Mark", "Advanced Mark",
                                "Reinforce", "Grow", "Greedy", "Team Grow", "Cooperative"]
    assert strategy_name("team-grow") == "Team Grow"


def test_stationary_never_moves():
    assert _choose("Stationary", [[[2, 2]], [[3, 2]]], 5, 5, 0) == (2, 2)


def test_random_picks_only_available_moves():
    # Player 0 in the corner with both orthogonal neighbours taken: stay or go diagonally.
    pos = [[[0, 0], [1, 0]], [[0, 1], [4, 4]]]
    seen = {_choose("Random", pos, 5, 5, 0, seed) for seed in range(40)}
    assert seen == {(0, 0), (1, 1)}


def test_avoid_moves_away_from_the_nearest_edge():
    # One cell from the left edge, the opponent far to the right: step right, not diagonally.
    assert _choose("Avoid", [[[1, 3]], [[5, 3]]], 7, 7, 0) == (2, 3)


def test_mark_follows_the_assignment_not_the_nearest_opponent():
    # Player 1 at (0, 2) is nearest to opponent (4, 2), but the distance-minimising
    # assignment gives that opponent to player 0 at (3, 2) and (8, 4) to player 1.
    pos = [[[3, 2], [0, 2]], [[4, 2], [8, 4]]]
    assert _choose("Mark", pos, 9, 5, 1) == (1, 3)
    assert _choose("Mark", pos, 9, 5, 0) == (3, 2)  # already adjacent: stays


def test_reinforce_steps_towards_the_closest_shared_cell():
    # On a 9 x 3 pitch the column x = 2 is shared (two moves from both players).
    assert _choose("Reinforce", [[[0, 1]], [[4, 1]]], 9, 3, 0) == (1, 1)
    # An odd gap leaves no shared cell: nothing to reinforce.
    assert _choose("Reinforce", [[[0, 1]], [[5, 1]]], 9, 3, 0) == (0, 1)


# -- the look-ahead strategies against a brute-force statement of their criteria ----------
def _cheb(a, cells):
    return np.abs(cells - np.asarray(a)).max(1)


def _scores(name, pos, width, height, p):
    """Score of every candidate of player p, from the definitions in the module docstring."""
    flat = [tuple(q) for team in pos for q in team]
    n = len(pos[0])
    team = [i // n for i in range(len(flat))]
    cells = np.array(list(itertools.product(range(width), range(height))))
    dist = {i: _cheb(flat[i], cells) for i in range(len(flat))}
    others = np.min([dist[i] for i in dist if i != p], axis=0)
    mates = np.min([dist[i] for i in dist if i != p and team[i] == team[p]] or
                   [np.full(len(cells), 10**6)], axis=0)
    opps = np.min([dist[i] for i in dist if team[i] != team[p]], axis=0)
    board = Board(np.array(pos), width, height)
    cands = [tuple(c) for c in board.xy(board.candidates(p)).tolist()]
    out = []
    for q in cands:
        dq = _cheb(q, cells)
        if name == "Greedy":
            out.append(int((dq < others).sum()))
        elif name == "Cooperative":
            out.append(int((np.minimum(dq, mates) < opps).sum()))
        elif name == "Grow":
            out.append(int(((dist[p] == others) & (dq < others)).sum()))
        elif name == "Team Grow":
            contended = (dist[p] == opps) & (dist[p] <= mates)
            out.append(int((contended & (dq < opps)).sum()))
    return cands, np.array(out)


@pytest.mark.parametrize("name", ["Greedy", "Cooperative", "Grow", "Team Grow"])
def test_look_ahead_strategies_take_a_best_move(name):
    rng = np.random.default_rng(7)
    moved = 0
    for _ in range(25):
        cells = rng.choice(8 * 6, size=6, replace=False)
        pos = np.stack([cells % 8, cells // 8], axis=1).reshape(2, 3, 2).tolist()
        cands, score = _scores(name, pos, 8, 6, 0)
        choice = _choose(name, pos, 8, 6, 0, seed=1)
        assert score[cands.index(choice)] == score.max()
        if score[0] == score.max():
            assert choice == cands[0]  # no gain: the player stays
        moved += choice != cands[0]
    assert moved > 0  # the boards did offer gains


def test_team_grow_ignores_cells_shared_with_team_mates():
    # Team mate at (0, 1), player at (2, 1), opponent at (6, 1) on 11 x 3: column x = 1 is
    # shared with the team mate, column x = 4 with the opponent.
    pos = [[[2, 1], [0, 1]], [[6, 1], [10, 1]]]
    cands, grow = _scores("Grow", pos, 11, 3, 0)
    _, team_grow = _scores("Team Grow", pos, 11, 3, 0)
    left = cands.index((1, 1))
    assert grow[left] == 1 and team_grow[left] == 0  # Grow counts the team mate's cell
    assert team_grow.max() == 3  # stepping right takes the whole shared column
    assert _choose("Team Grow", pos, 11, 3, 0)[0] == 3


def test_advanced_mark_heads_for_the_best_cell_beside_its_opponent():
    from matchlab.games.grid import distributed_areas, ownership

    # 1 v 1 on 7 x 5, home at (6, 2) behind the opponent at (4, 2).
    around = [(x, y) for x in (3, 4, 5) for y in (1, 2, 3) if (x, y) != (4, 2)]
    area = {c: distributed_areas(ownership(np.array([[c], [[4, 2]]]), 7, 5))[0] for c in around}
    best = max(area.values())
    targets = [c for c, a in area.items() if a == best]
    assert all(c[0] == 3 for c in targets)  # the wider side of the pitch
    step = _choose("Advanced Mark", [[[6, 2]], [[4, 2]]], 7, 5, 0)
    assert min(max(abs(step[0] - t[0]), abs(step[1] - t[1])) for t in targets) == 2
