"""The ten Space-Time Possession Game strategies of thesis §3.2.2.

A strategy is a function ``(board, p, rng) -> k``: player ``p`` is about to move, and the
strategy returns the index of its choice among ``board.candidates(p)`` (0 = stay, then the
free 8-neighbours). Strategies are asked one player at a time, in the tick's random order, and
see the board as the earlier movers of the tick left it. Scores are counts of cells, so the
look-ahead over the nine moves is one (9, C) integer comparison.

Vocabulary used below (all at the current board):

- *player area*: cells strictly nearer to the player than to every other player, team mates
  included (Greedy "owning the largest area" competes with team mates, §3.2.2);
- *team area*: cells the team owns exclusively (the game score, see :mod:`.grid`);
- *contended cells* of a player: cells where it ties for nearest with another player
  ("perimeter of their own area").

Readings of the one-line descriptions, each from the thesis text:

1. Stationary — never moves.
2. Random — a uniformly random choice among the *available* moves (free neighbours and stay):
   the thesis explains herding by Cooperative players that "block one of their possible
   moves" so that Random players are "more likely" to move away, which only holds if blocked
   moves are excluded rather than turned into "stay".
3. Avoid — "move away from neighbours and pitch edges": the move minimising an inverse-square
   repulsion from every other player (team mates and opponents, "repulsed by their opponents,
   team mates, and pitch edges") and from the four edges.
4. Mark — each player moves one step toward "an opponent player": its partner in a one-to-one
   assignment of the two teams minimising total distance, recomputed at every move, so that no
   opponent is left unmarked while another is marked twice.
5. Advanced Mark — as Mark, but the target is the free cell adjacent to the partner that gives
   the largest team area were the player there.
6. Reinforce — one step toward the closest cell shared between the teams ('c' in Fig. 3.5).
7. Grow — the move that captures (becomes strictly nearest to) the most of the player's
   contended cells, team mates included; losses elsewhere are not counted.
8. Greedy — the move giving the largest player area; stay when nothing improves.
9. Team Grow — as Grow, but only cells contended with an opponent count ("cells shared
   between players on the same team are ignored"); a cell is captured when it becomes the
   team's.
10. Cooperative — the move giving the largest team area; stay when nothing improves.

Ties between equally good moves go to "stay" when it is among them, else to a random one
(:func:`.board.prefer_stay`). "One step toward" a cell picks the move with the smallest
chessboard distance to it, then the smallest Euclidean distance.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.optimize import linear_sum_assignment

from matchlab.games.board import NEIGHBOURS, Board, prefer_stay
from matchlab.games.naming import canonical_name

Strategy = Callable[[Board, int, np.random.Generator], int]


def stationary(board: Board, p: int, rng: np.random.Generator) -> int:
    return 0


def random_move(board: Board, p: int, rng: np.random.Generator) -> int:
    return int(rng.integers(len(board.candidates(p))))


def avoid(board: Board, p: int, rng: np.random.Generator) -> int:
    cands = board.xy(board.candidates(p)).astype(float)  # (K, 2)
    others = board.xy(np.delete(board.cells, p)).astype(float)  # (P-1, 2)
    d2 = ((cands[:, None, :] - others[None, :, :]) ** 2).sum(-1)
    # Distance from a cell centre to each edge line (cells are unit squares).
    edges = np.stack([cands[:, 0] + 0.5, board.width - cands[:, 0] - 0.5,
                      cands[:, 1] + 0.5, board.height - cands[:, 1] - 0.5], axis=1)
    potential = (1.0 / d2).sum(1) + (1.0 / edges**2).sum(1)
    return prefer_stay(-potential, rng)


def _step_toward(board: Board, p: int, target: int, rng: np.random.Generator) -> int:
    cands = board.xy(board.candidates(p))
    goal = board.xy(target)
    cheb = np.abs(cands - goal).max(1)
    eucl = np.sqrt(((cands - goal) ** 2).sum(1))
    return prefer_stay(-(cheb * 1000.0 + eucl), rng)


def _partner(board: Board, p: int) -> int:
    """The opponent p marks: p's partner in the distance-minimising one-to-one assignment."""
    mates = np.concatenate([[p], board.mates(p)])
    opps = board.opponents(p)
    a, b = board.xy(board.cells[mates]), board.xy(board.cells[opps])
    cost = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))
    rows, cols = linear_sum_assignment(cost)
    return int(opps[cols[rows == 0][0]])


def mark(board: Board, p: int, rng: np.random.Generator) -> int:
    return _step_toward(board, p, board.cells[_partner(board, p)], rng)


def _team_area_if(board: Board, p: int, cells: np.ndarray) -> np.ndarray:
    """(K,) team area with p moved to each of ``cells`` (everyone else where they are)."""
    mates = board.nearest(board.mates(p))
    opps = board.nearest(board.opponents(p))
    mine = np.minimum(board.table[cells], mates)  # (K, C)
    return (mine < opps).sum(1)


def advanced_mark(board: Board, p: int, rng: np.random.Generator) -> int:
    o = board.cells[_partner(board, p)]
    x, y = divmod(int(o), board.width)
    nx, ny = x + NEIGHBOURS[:, 0], y + NEIGHBOURS[:, 1]
    inside = (nx >= 0) & (nx < board.width) & (ny >= 0) & (ny < board.height)
    around = ny[inside] * board.width + nx[inside]
    free = around[~board.occupied[around] | (around == board.cells[p])]
    if len(free) == 0:  # the partner is boxed in: close in on it as Mark does
        return _step_toward(board, p, o, rng)
    score = _team_area_if(board, p, free).astype(float)
    # Among equally good target cells prefer the nearest (then the current cell).
    score -= 1e-3 * board.table[board.cells[p], free]
    return _step_toward(board, p, int(free[_pick_best(score, rng)]), rng)


def _pick_best(score: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the largest score, ties broken at random."""
    ties = np.flatnonzero(score == score.max())
    return int(ties[0] if len(ties) == 1 else rng.choice(ties))


def reinforce(board: Board, p: int, rng: np.random.Generator) -> int:
    d = board.team_distances()
    shared = np.flatnonzero(d[0] == d[1])
    if len(shared) == 0:
        return 0
    here = board.xy(board.cells[p])
    xy = board.xy(shared)
    key = np.abs(xy - here).max(1) * 1000.0 + np.sqrt(((xy - here) ** 2).sum(1))
    return _step_toward(board, p, int(shared[_pick_best(-key, rng)]), rng)


def grow(board: Board, p: int, rng: np.random.Generator) -> int:
    others = board.nearest(np.delete(np.arange(len(board.cells)), p))
    contended = board.dist[p] == others
    cands = board.candidates(p)
    gained = ((board.table[cands] < others) & contended).sum(1)
    return prefer_stay(gained, rng)


def team_grow(board: Board, p: int, rng: np.random.Generator) -> int:
    opps = board.nearest(board.opponents(p))
    mates = board.nearest(board.mates(p))
    contended = (board.dist[p] == opps) & (board.dist[p] <= mates)
    cands = board.candidates(p)
    gained = ((board.table[cands] < opps) & contended).sum(1)
    return prefer_stay(gained, rng)


def greedy(board: Board, p: int, rng: np.random.Generator) -> int:
    others = board.nearest(np.delete(np.arange(len(board.cells)), p))
    cands = board.candidates(p)
    return prefer_stay((board.table[cands] < others).sum(1), rng)


def cooperative(board: Board, p: int, rng: np.random.Generator) -> int:
    return prefer_stay(_team_area_if(board, p, board.candidates(p)), rng)


STRATEGIES: dict[str, Strategy] = {
    "Stationary": stationary,
    "Random": random_move,
    "Avoid": avoid,
    "Mark": mark,
    "Advanced Mark": advanced_mark,
    "Reinforce": reinforce,
    "Grow": grow,
    "Greedy": greedy,
    "Team Grow": team_grow,
    "Cooperative": cooperative,
}
"""The ten strategies in the order of Tables 3.3 and 3.4."""


def strategy_name(name: str) -> str:
    """The canonical name of a strategy ("team-grow" -> "Team Grow")."""
    return canonical_name(name, STRATEGIES, "STPG")


def get_strategy(name: str) -> Strategy:
    return STRATEGIES[strategy_name(name)]
