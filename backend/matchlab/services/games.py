"""Playing the spatial games of thesis chapter 3 and keeping their results: what ``matchlab game``
and the game job kinds (``stpg-game``, ``stpg-tournament``, ``voronoi-series``,
``voronoi-rounds``) share.

Every series takes a ``map``-like callable for its games (the CLI's process pool, a job's
``ctx.map`` over Dask) and an optional ``progress`` wrapper of the stream of results, so the same
call runs in a terminal and in a worker. A single STPG is stored as a match the viewer replays,
under an identity derived from its parameters (a game is a pure function of them).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterable, Sequence
from dataclasses import replace

from matchlab.games import (
    StpgConfig,
    StpgGame,
    WinCondition,
    compare_rounds,
    one_round_series,
    run_game,
    stpg_match,
    tournament,
    tournament_tasks,
)
from matchlab.games.reference import TABLE_3_3_TOTAL_WINS, TABLE_3_4_AVERAGE_AREA, TABLE_3_5
from matchlab.games.voronoi_strategies import Arena
from matchlab.model.match import Match

MapLike = Callable[[Callable, Iterable], Iterable]
Progress = Callable[[Iterable], Iterable] | None


def stpg_config(*, width: int, height: int, players: int, ticks: int, condition: str, cells: int = 0,
                hold: int = 0) -> StpgConfig:
    """The board and winning condition of a Space-Time Possession Game (§3.2.1)."""
    return StpgConfig(width=width, height=height, players=players, ticks=ticks,
                      condition=WinCondition(kind=condition, cells=cells, hold=hold))


def play_stpg(config: StpgConfig, home: str, away: str, seed: int) -> StpgGame:
    """One Space-Time Possession Game (§3.2)."""
    return run_game(config, home, away, seed)


def stpg_replay(game: StpgGame, params: dict, *, home: str, away: str, seed: int) -> Match:
    """``game`` as a match for the viewer; its sha256 is that of ``params`` (the game's identity)."""
    match = stpg_match(game)
    digest = hashlib.sha256(json.dumps({"stpg": params}, sort_keys=True).encode()).hexdigest()
    return replace(match, meta=replace(match.meta, source_sha256=digest,
                                       source_name=f"STPG {home} v {away} (seed {seed})"))


def tournament_size(strategies: Sequence[str] | None, games: int, seed: int, config: StpgConfig,
                    pairing: str) -> int:
    """How many games :func:`stpg_tournament` plays (for a progress bar)."""
    return len(tournament_tasks(strategies, games, seed, config, pairing))


def stpg_tournament(strategies: Sequence[str] | None, games: int, seed: int, config: StpgConfig, pairing: str,
                    *, map: MapLike = map, progress: Progress = None):
    """Every pairing of STPG strategies: Tables 3.3 (wins) and 3.4 (areas)."""
    return tournament(strategies, games, seed, config, pairing, map=map, progress=progress)


def thesis_tables_3_3_3_4() -> dict:
    return {"total_wins": TABLE_3_3_TOTAL_WINS, "average_area_pct": TABLE_3_4_AVERAGE_AREA}


def voronoi_series(names: Sequence[str], games: int, seed: int, *, players: int = 5, arena: Arena | None = None,
                   map_for: Callable[[int, str], MapLike] = lambda _i, _name: map,
                   progress_for: Callable[[str], Progress] = lambda _name: None) -> list:
    """One-round Voronoi games of each strategy in ``names`` against random opponents (Table 3.5,
    Fig. 3.16); ``map_for(i, name)`` and ``progress_for(name)`` run the games of the i-th."""
    arena = arena or Arena()
    return [one_round_series(name, games, seed, players, arena, map=map_for(i, name), progress=progress_for(name))
            for i, name in enumerate(names)]


def table_3_5_row(strategy: str) -> dict | None:
    """The thesis's wins, mean and median % for ``strategy`` (None when Table 3.5 has no row)."""
    thesis = TABLE_3_5.get(strategy)
    return dict(zip(("wins", "mean_pct", "median_pct"), thesis)) if thesis else None


def voronoi_rounds(strategies: Sequence[str], opponents: Sequence[str] | None, games: int, seed: int, config, *,
                   map: MapLike = map, progress: Progress = None):
    """N-round Voronoi games of ``strategies`` against ``opponents`` (None: against each other, §3.5)."""
    return compare_rounds(strategies, opponents, games, seed, config, map=map, progress=progress)


def store_game_run(session, game: str, params: dict, results: dict, match: Match | None = None,
                   match_blob: bytes | None = None) -> dict:
    """Keep a game's results (and the replayable match of a single game, ``match_blob`` its
    ``to_npz_bytes()`` made before the transaction); returns their ids."""
    from matchlab.store import games as game_store, matches

    match_id = None
    if match is not None:
        row, _ = matches.add_match(session, match, name=match.meta.source_name, blob=match_blob)
        match_id = row.id
    text = json.dumps(params, sort_keys=True)
    run = game_store.add_game_run(session, game=game, params_json=text,
                                  input_hash=hashlib.sha256(f"{game}:{text}".encode()).hexdigest(),
                                  results_json=json.dumps(results), match_id=match_id)
    return {"game_run_id": run.id, "match_id": match_id}
