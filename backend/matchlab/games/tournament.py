"""Space-Time Possession Game tournaments: Tables 3.3 (wins) and 3.4 (average areas).

A tournament is a list of independent :class:`GameTask` values; :func:`play_task` plays one
and returns a small :class:`GameOutcome`. Both are picklable, so ``tournament(map=...)`` can
fan the games out over any ``map``-like callable (builtin ``map``, ``Executor.map``, a Dask
wrapper); results do not depend on the order or place the tasks run in, because each task
carries its own seed, spawned from the tournament seed and the task's (home, away, game) key.

Pairing (documented reading). §3.2.2 says "there are forty five game combinations" of ten
strategies, each played ten times, and Table 3.3 is complementary: in 44 of its 45 pairs the
two entries sum to exactly 10 (Cooperative v Mark, 10 + 1, is the exception). So the thesis
played each *unordered* pair ten times and read both directions of the table off the same
games; that is ``pairing="unordered"`` (the default). ``pairing="ordered"`` plays every
ordered (home, away) pair K times instead and fills cell (i, j) only from games where i was
home. Mirror-image openings and a random move order make home and away equivalent, so both
measure the same thing; ordered costs twice as many games. Self-pairings are not played.

Entry (i, j) of ``wins`` counts games strategy i won against j; ``draws`` the drawn ones;
``areas`` (Table 3.4) is the mean over those games of i's final exclusively owned area, % of
the grid (shared cells count for neither side, see :mod:`.grid`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.games.stpg import StpgConfig, run_game
from matchlab.games.stpg_strategies import STRATEGIES, strategy_name

MapLike = Callable[..., Iterable]


@dataclass(frozen=True)
class GameTask:
    config: StpgConfig
    home: str
    away: str
    game: int  # 0 .. K-1 within its pairing
    seed: int


@dataclass(frozen=True)
class GameOutcome:
    home: str
    away: str
    game: int
    seed: int
    winner: int | None  # 0 home, 1 away, None draw
    home_pct: float
    away_pct: float
    end_tick: int


@dataclass(frozen=True, eq=False)
class TournamentResult:
    """wins, draws (S, S) int; areas (S, S) float % (NaN on the diagonal); totals (S,) int."""

    strategies: tuple[str, ...]
    wins: np.ndarray
    draws: np.ndarray
    areas: np.ndarray
    games_per_pair: int
    pairing: str
    outcomes: tuple[GameOutcome, ...]

    @property
    def totals(self) -> np.ndarray:
        return self.wins.sum(1)

    @property
    def mean_areas(self) -> np.ndarray:
        """(S,) Table 3.4's "Average" column: mean of each row over the opponents."""
        return np.nanmean(self.areas, axis=1)

    def ranking(self) -> list[str]:
        """Strategies by total wins, then mean area (best first)."""
        order = np.lexsort((-self.mean_areas, -self.totals))
        return [self.strategies[i] for i in order]

    def to_dict(self) -> dict:
        return {
            "strategies": list(self.strategies),
            "games_per_pair": self.games_per_pair,
            "pairing": self.pairing,
            "wins": self.wins.tolist(),
            "draws": self.draws.tolist(),
            "totals": self.totals.tolist(),
            "areas_pct": [[None if np.isnan(v) else round(float(v), 2) for v in row]
                          for row in self.areas],
            "average_area_pct": [round(float(v), 2) for v in self.mean_areas],
            "ranking": self.ranking(),
        }


def tournament_tasks(strategies: Sequence[str] | None = None, games: int = 10, seed: int = 0,
                     config: StpgConfig | None = None, pairing: str = "unordered"
                     ) -> list[GameTask]:
    """Every game of a tournament as an independent task (see the module docstring)."""
    names = [strategy_name(s) for s in (strategies or list(STRATEGIES))]
    if len(set(names)) != len(names):
        raise AnalysisError("tournament: a strategy is listed twice")
    if pairing not in ("unordered", "ordered"):
        raise AnalysisError(f"pairing must be 'unordered' or 'ordered', got {pairing!r}")
    config = config or StpgConfig()
    tasks = []
    for i, home in enumerate(names):
        for j, away in enumerate(names):
            if i == j or (pairing == "unordered" and j < i):
                continue
            for k in range(games):
                ss = np.random.SeedSequence(seed, spawn_key=(i, j, k))
                task_seed = int(ss.generate_state(1, np.uint64)[0] >> np.uint64(1))
                tasks.append(GameTask(config, home, away, k, task_seed))
    return tasks


def play_task(task: GameTask) -> GameOutcome:
    """Play one tournament game (a pure function of the task)."""
    g = run_game(task.config, task.home, task.away, task.seed)
    home_pct, away_pct = g.final_area_pct
    return GameOutcome(g.home, g.away, task.game, task.seed, g.winner, home_pct, away_pct,
                       g.end_tick)


def tabulate(strategies: Sequence[str], outcomes: Iterable[GameOutcome], games: int,
             pairing: str) -> TournamentResult:
    """Tables 3.3 and 3.4 from played games."""
    names = tuple(strategy_name(s) for s in strategies)
    index = {n: i for i, n in enumerate(names)}
    S = len(names)
    wins, draws = np.zeros((S, S), int), np.zeros((S, S), int)
    area_sum, area_n = np.zeros((S, S)), np.zeros((S, S))
    outcomes = tuple(outcomes)
    for o in outcomes:
        i, j = index[o.home], index[o.away]
        sides = [(i, j, 0, o.home_pct)]
        if pairing == "unordered":
            sides.append((j, i, 1, o.away_pct))
        for r, c, side, pct in sides:
            if o.winner is None:
                draws[r, c] += 1
            elif o.winner == side:
                wins[r, c] += 1
            area_sum[r, c] += pct
            area_n[r, c] += 1
    with np.errstate(invalid="ignore"):
        areas = np.where(area_n > 0, area_sum / np.maximum(area_n, 1), np.nan)
    return TournamentResult(names, wins, draws, areas, games, pairing, outcomes)


def tournament(strategies: Sequence[str] | None = None, games: int = 10, seed: int = 0,
               config: StpgConfig | None = None, pairing: str = "unordered",
               map: MapLike = map, progress: Callable[[Iterable], Iterable] | None = None
               ) -> TournamentResult:
    """Play a tournament, every game through ``map(play_task, tasks)``.

    ``progress`` optionally wraps the stream of outcomes (e.g. a progress bar); it must yield
    them unchanged.
    """
    names = [strategy_name(s) for s in (strategies or list(STRATEGIES))]
    tasks = tournament_tasks(names, games, seed, config, pairing)
    results: Iterable[GameOutcome] = map(play_task, tasks)
    if progress is not None:
        results = progress(results)
    return tabulate(names, list(results), games, pairing)
