"""The one-round Voronoi game (thesis §3.3.3, Table 3.5, Fig. 3.16).

The away team places ``players`` pieces uniformly at random on the 64 x 48 arena; the home
team then places its ``players`` pieces with a strategy (it plays second, like black in
Cheong et al.'s game). The arena is divided by the bounded Voronoi diagram of all pieces and
the home team wins when it owns more than half of it.

"The seeds for the random position generator were reproduced for each set of games, ensuring
all strategies were played against the same set of random opponents": game g of a series
with seed s always meets the opponents drawn from ``default_rng([s, g])``, whatever the
strategy; a strategy's own random choices come from a separate stream ``[s, g, 1]``.
Opponents are continuous points (the thesis does not say they were integer). Random draws
its pieces from the same distribution, so its expected share is exactly 50 % whatever the
distribution: Table 3.5's 51.9 % (and our 48.9 % on seed 0) is sampling noise, about two (one)
standard errors of a 100-game mean from 50.

Areas come from ``cell_areas(points (T, P, 2), bounds) -> (T, P)`` (NaN rows for absent
points), by default :func:`matchlab.spatial.voronoi.cell_areas`; pass ``areas=`` to use
another implementation with the same signature.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.games.voronoi_strategies import AreasFn, Arena, get_strategy, strategy_name

HISTOGRAM_BIN_PCT = 5.0  # Fig. 3.16's bars, one per 5 % of the arena


def default_cell_areas() -> AreasFn:
    """The spatial package's bulk bounded-Voronoi areas."""
    try:
        from matchlab.spatial.voronoi import cell_areas
    except ImportError as exc:  # pragma: no cover - depends on the spatial package's progress
        raise AnalysisError("matchlab.spatial.voronoi.cell_areas is not available; pass areas= "
                            "explicitly") from exc
    return cell_areas


def random_opponents(seed: int, game: int, players: int = 5, arena: Arena = Arena()
                     ) -> np.ndarray:
    """(players, 2) the random opponents of game ``game`` of a series seeded ``seed``."""
    xmin, ymin, xmax, ymax = arena.bounds
    rng = np.random.default_rng([seed, game])
    return rng.uniform([xmin, ymin], [xmax, ymax], size=(players, 2))


@dataclass(frozen=True, eq=False)
class OneRoundGame:
    """home (n, 2), away (m, 2) pieces; areas_home/areas_away per piece (units²)."""

    strategy: str
    seed: int
    game: int
    arena: Arena
    home: np.ndarray
    away: np.ndarray
    areas_home: np.ndarray
    areas_away: np.ndarray

    @property
    def home_pct(self) -> float:
        return float(self.areas_home.sum() * 100.0 / self.arena.area)

    @property
    def won(self) -> bool:
        return self.home_pct > 50.0


def play_one_round(strategy: str, seed: int = 0, game: int = 0, players: int = 5,
                   arena: Arena = Arena(), areas: AreasFn | None = None,
                   opponents: np.ndarray | None = None) -> OneRoundGame:
    """Play game ``game`` of a series: random opponents, then the strategy's placement."""
    areas = areas or default_cell_areas()
    name = strategy_name(strategy)
    away = random_opponents(seed, game, players, arena) if opponents is None else opponents
    away = np.asarray(away, dtype=float)
    rng = np.random.default_rng([seed, game, 1])
    home = np.asarray(get_strategy(name)(away, players, arena, rng, areas), dtype=float)
    if home.shape != (players, 2):
        raise AnalysisError(f"{name} placed {home.shape} pieces, expected ({players}, 2)")
    a = areas(np.concatenate([home, away])[None], arena.bounds)[0]
    return OneRoundGame(name, seed, game, arena, home, away, a[:players], a[players:])


@dataclass(frozen=True)
class OneRoundTask:
    strategy: str
    seed: int
    game: int
    players: int
    arena: Arena
    areas: AreasFn | None = None  # a module-level function, so the task stays picklable


def play_one_round_task(task: OneRoundTask) -> OneRoundGame:
    return play_one_round(task.strategy, task.seed, task.game, task.players, task.arena,
                          task.areas)


@dataclass(frozen=True, eq=False)
class OneRoundSeries:
    """A strategy's series of games: home_pct (G,) %, one per game, in game order."""

    strategy: str
    seed: int
    home_pct: np.ndarray
    games: tuple[OneRoundGame, ...]

    @property
    def wins(self) -> int:
        return int((self.home_pct > 50.0).sum())

    @property
    def mean_pct(self) -> float:
        return float(self.home_pct.mean())

    @property
    def median_pct(self) -> float:
        return float(np.median(self.home_pct))

    def histogram(self, bin_pct: float = HISTOGRAM_BIN_PCT) -> tuple[np.ndarray, np.ndarray]:
        """Fig. 3.16: games per area bin. Returns counts (B,) and edges (B + 1,) in %."""
        edges = np.arange(0.0, 100.0 + bin_pct / 2, bin_pct)
        counts, _ = np.histogram(self.home_pct, bins=edges)
        return counts, edges

    def to_dict(self) -> dict:
        counts, edges = self.histogram()
        return {
            "strategy": self.strategy,
            "games": len(self.home_pct),
            "seed": self.seed,
            "wins": self.wins,
            "mean_pct": round(self.mean_pct, 2),
            "median_pct": round(self.median_pct, 2),
            "histogram": {"edges_pct": edges.tolist(), "counts": counts.tolist()},
        }


def one_round_series(strategy: str, games: int = 100, seed: int = 0, players: int = 5,
                     arena: Arena = Arena(), areas: AreasFn | None = None,
                     map: Callable[..., Iterable] = map,
                     progress: Callable[[Iterable], Iterable] | None = None) -> OneRoundSeries:
    """Table 3.5's row for one strategy: ``games`` games through ``map``."""
    name = strategy_name(strategy)
    tasks = [OneRoundTask(name, seed, g, players, arena, areas) for g in range(games)]
    results: Iterable[OneRoundGame] = map(play_one_round_task, tasks)
    if progress is not None:
        results = progress(results)
    played = tuple(results)
    return OneRoundSeries(name, seed, np.array([g.home_pct for g in played]), played)
