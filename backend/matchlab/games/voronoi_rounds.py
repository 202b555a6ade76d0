"""The N-round Voronoi game (thesis §3.3, "our multi-round Voronoi game", and §3.5).

"Players place pieces simultaneously, with only knowledge of their opponents' previous
positions, and pieces have a limited movement between turns; they must remain within moving
distance of their last position." Each round, each team's strategy (any one-round placement
of :mod:`.voronoi_strategies`) proposes targets against the opponents' positions at the end of
the previous round; the team's pieces are matched to the targets (the assignment minimising
total distance) and each moves straight towards its target by at most ``max_step``. Both
teams move at once, then the arena is divided by the bounded Voronoi diagram.

§3.5 hypothesises that "while our strong marking strategies perform best in these games, a
combination of the strong and weak marking configurations will be more appropriate for the
N-round game": :func:`compare_rounds` plays strong marking (One-on-one, Two-on-one), weak
marking (Radius, Overlap) and the Mix of both against each other over many rounds and
returns the home team's area round by round.

Choices where the thesis is silent: the teams start at uniformly random points of their own
halves (home left), the same for every pairing of a game; 50 rounds; a maximum move of 2
units a round (a piece crosses the 64-unit arena in 32 rounds).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from matchlab.errors import AnalysisError
from matchlab.games.voronoi_game import default_cell_areas
from matchlab.games.voronoi_strategies import AreasFn, Arena, get_strategy, strategy_name

STRONG_WEAK_MIX = ("One-on-one", "Two-on-one", "Radius", "Overlap", "Mix")


@dataclass(frozen=True)
class RoundsConfig:
    rounds: int = 50
    max_step: float = 2.0
    players: int = 5
    arena: Arena = Arena()

    def __post_init__(self) -> None:
        if self.rounds < 1 or self.max_step <= 0 or self.players < 1:
            raise AnalysisError("rounds and players must be >= 1 and max_step > 0, got "
                                f"{self.rounds}, {self.players}, {self.max_step}")


def starting_positions(seed: int, game: int, config: RoundsConfig = RoundsConfig()
                       ) -> np.ndarray:
    """(2, n, 2): home uniformly at random in the left half, away in the right half."""
    xmin, ymin, xmax, ymax = config.arena.bounds
    mid = (xmin + xmax) / 2
    rng = np.random.default_rng([seed, game])
    home = rng.uniform([xmin, ymin], [mid, ymax], size=(config.players, 2))
    away = rng.uniform([mid, ymin], [xmax, ymax], size=(config.players, 2))
    return np.stack([home, away])


def move_towards(current: np.ndarray, targets: np.ndarray, max_step: float) -> np.ndarray:
    """(n, 2) new positions: pieces matched to targets, each moving at most ``max_step``."""
    cost = np.sqrt(((current[:, None, :] - targets[None, :, :]) ** 2).sum(-1))
    rows, cols = linear_sum_assignment(cost)
    goal = np.empty_like(current)
    goal[rows] = targets[cols]
    delta = goal - current
    dist = np.hypot(delta[:, 0], delta[:, 1])
    scale = np.minimum(1.0, max_step / np.maximum(dist, 1e-12))
    return current + delta * scale[:, None]


@dataclass(frozen=True, eq=False)
class RoundsGame:
    """positions (R + 1, 2, n, 2), index 0 = start, team 0 = home; home_pct (R + 1,) %."""

    home: str
    away: str
    seed: int
    game: int
    config: RoundsConfig
    positions: np.ndarray
    home_pct: np.ndarray

    @property
    def won(self) -> bool:
        return bool(self.home_pct[-1] > 50.0)


def play_rounds(home: str, away: str, seed: int = 0, game: int = 0,
                config: RoundsConfig = RoundsConfig(), areas: AreasFn | None = None
                ) -> RoundsGame:
    """Play one N-round game between two placement strategies."""
    areas = areas or default_cell_areas()
    names = (strategy_name(home), strategy_name(away))
    place = (get_strategy(names[0]), get_strategy(names[1]))
    rngs = (np.random.default_rng([seed, game, 1]), np.random.default_rng([seed, game, 2]))
    n, arena = config.players, config.arena
    pos = starting_positions(seed, game, config)
    history = [pos]
    for _ in range(config.rounds):
        targets = [np.asarray(place[t](pos[1 - t], n, arena, rngs[t], areas), float)
                   for t in (0, 1)]
        pos = np.stack([arena.clip(move_towards(pos[t], targets[t], config.max_step))
                        for t in (0, 1)])
        history.append(pos)
    positions = np.stack(history)
    a = areas(positions.reshape(len(positions), 2 * n, 2), arena.bounds)
    home_pct = np.nansum(a[:, :n], axis=1) * 100.0 / arena.area
    return RoundsGame(names[0], names[1], seed, game, config, positions, home_pct)


@dataclass(frozen=True)
class RoundsTask:
    home: str
    away: str
    seed: int
    game: int
    config: RoundsConfig
    areas: AreasFn | None = None


def play_rounds_task(task: RoundsTask) -> RoundsGame:
    return play_rounds(task.home, task.away, task.seed, task.game, task.config, task.areas)


@dataclass(frozen=True, eq=False)
class RoundsComparison:
    """mean_pct (S, O, R + 1): home area % per round, averaged over games, for each home
    strategy against each opponent; wins (S, O): games where home held more than half at
    the end."""

    strategies: tuple[str, ...]
    opponents: tuple[str, ...]
    games: int
    mean_pct: np.ndarray
    wins: np.ndarray

    @property
    def overall_pct(self) -> np.ndarray:
        """(S, R + 1) each strategy's area per round averaged over its opponents."""
        return self.mean_pct.mean(axis=1)

    def ranking(self) -> list[str]:
        """Strategies by area averaged over opponents and rounds 1..R (best first)."""
        score = self.overall_pct[:, 1:].mean(axis=1)
        return [self.strategies[i] for i in np.argsort(-score, kind="stable")]

    def to_dict(self) -> dict:
        return {
            "strategies": list(self.strategies),
            "opponents": list(self.opponents),
            "games": self.games,
            "wins": self.wins.tolist(),
            "final_pct": np.round(self.mean_pct[:, :, -1], 2).tolist(),
            "mean_pct_by_round": np.round(self.overall_pct, 2).tolist(),
            "ranking": self.ranking(),
        }


def compare_rounds(strategies: Sequence[str] = STRONG_WEAK_MIX,
                   opponents: Sequence[str] | None = None, games: int = 10, seed: int = 0,
                   config: RoundsConfig = RoundsConfig(), areas: AreasFn | None = None,
                   map: Callable[..., Iterable] = map,
                   progress: Callable[[Iterable], Iterable] | None = None
                   ) -> RoundsComparison:
    """Every strategy against every opponent (default: the strategies themselves), ``games``
    N-round games each, all through ``map``; game g of every pairing starts the same way."""
    names = tuple(strategy_name(s) for s in strategies)
    opps = tuple(strategy_name(s) for s in (opponents or names))
    tasks = [RoundsTask(h, a, seed, g, config, areas)
             for h in names for a in opps for g in range(games)]
    results: Iterable[RoundsGame] = map(play_rounds_task, tasks)
    if progress is not None:
        results = progress(results)
    played = list(results)
    R = config.rounds + 1
    pct = np.array([g.home_pct for g in played]).reshape(len(names), len(opps), games, R)
    wins = (pct[..., -1] > 50.0).sum(axis=2)
    return RoundsComparison(names, opps, games, pct.mean(axis=2), wins)
