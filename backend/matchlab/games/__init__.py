"""Spatial games of thesis chapter 3: the Space-Time Possession Game (§3.2) and the one- and
N-round Voronoi games (§3.3, §3.5).

Pure functions over small frozen values: play one game from a config and a seed, play a
tournament or a series through any ``map``-like callable (so the lead can fan the games out),
and turn a played game into a :class:`matchlab.model.Match` for the viewer.
"""

from matchlab.games.conditions import KINDS as WINNING_CONDITIONS
from matchlab.games.conditions import WinCondition
from matchlab.games.grid import SHARED, contiguous_area, distributed_areas, links_ends, ownership
from matchlab.games.replay import one_round_match, rounds_match, stpg_match
from matchlab.games.stpg import StpgConfig, StpgGame, run_game, symmetric_openings
from matchlab.games.stpg_strategies import STRATEGIES as STPG_STRATEGIES
from matchlab.games.tournament import (
    GameOutcome,
    GameTask,
    TournamentResult,
    play_task,
    tabulate,
    tournament,
    tournament_tasks,
)
from matchlab.games.voronoi_game import (
    OneRoundGame,
    OneRoundSeries,
    OneRoundTask,
    default_cell_areas,
    one_round_series,
    play_one_round,
    play_one_round_task,
    random_opponents,
)
from matchlab.games.voronoi_rounds import (
    STRONG_WEAK_MIX,
    RoundsComparison,
    RoundsConfig,
    RoundsGame,
    RoundsTask,
    compare_rounds,
    play_rounds,
    play_rounds_task,
)
from matchlab.games.voronoi_strategies import STRATEGIES as VORONOI_STRATEGIES
from matchlab.games.voronoi_strategies import TABLE_3_5_ROWS, Arena

__all__ = [
    "WINNING_CONDITIONS", "WinCondition", "SHARED", "ownership", "distributed_areas",
    "contiguous_area", "links_ends", "StpgConfig", "StpgGame", "run_game",
    "symmetric_openings", "STPG_STRATEGIES", "GameTask", "GameOutcome", "TournamentResult",
    "tournament_tasks", "play_task", "tabulate", "tournament", "Arena", "VORONOI_STRATEGIES",
    "TABLE_3_5_ROWS", "OneRoundGame", "OneRoundSeries", "OneRoundTask", "default_cell_areas",
    "random_opponents", "play_one_round", "play_one_round_task", "one_round_series",
    "RoundsConfig", "RoundsGame", "RoundsTask", "RoundsComparison", "STRONG_WEAK_MIX",
    "play_rounds", "play_rounds_task", "compare_rounds", "stpg_match", "one_round_match",
    "rounds_match",
]
