"""Games as :class:`matchlab.model.Match` values, so the viewer can replay them.

Frames are ticks (Space-Time Possession Game) or rounds (Voronoi games); frame 0 is the
opening. Coordinates follow the model's convention: origin at the centre of the pitch, x along
its length, one unit per grid cell (STPG) or per arena unit (Voronoi games). Team 0 (left) is
the home team. There is no ball: ``ball`` is NaN. Per-frame areas, the strategies and the rules
travel in ``meta.params`` (JSON-safe); ``final_score`` is 1-0, 0-1 or 0-0 for the result.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from matchlab.model import LeagueConstants, Match, MatchMeta, Pitch, TeamInfo
from matchlab.games.stpg import StpgGame
from matchlab.games.voronoi_game import OneRoundGame
from matchlab.games.voronoi_rounds import RoundsGame

_PLAYMODES = ("play_on",)


def _match(league: str, names: tuple[str, str], players: np.ndarray, pitch: Pitch,
           winner: int | None, params: dict, step_speed: float) -> Match:
    """players (T, 2, n, 2) in model coordinates."""
    T, _, n, _ = players.shape
    score = (0, 0) if winner is None else ((1, 0) if winner == 0 else (0, 1))
    teams = (TeamInfo(names[0], tuple(range(1, n + 1))), TeamInfo(names[1], tuple(range(1, n + 1))))
    constants = LeagueConstants(player_radius=0.5, ball_radius=0.0, kickable_distance=0.0,
                                player_max_speed=step_speed, player_max_accel=0.0)
    meta = MatchMeta(league=league, format="matchlab-game", format_version="1", teams=teams,
                     final_score=score, pitch=pitch, constants=constants, frame_rate_hz=1.0,
                     source_name=f"{names[0]} v {names[1]}", params=params)
    match = Match(
        meta=meta,
        frame=np.arange(T, dtype=np.int64),
        t=np.arange(T, dtype=np.float64),
        ball=np.full((T, 2), np.nan),
        players=players.astype(np.float64),
        playmode=np.zeros(T, dtype=np.int16),
        score=np.zeros((T, 2), dtype=np.int16),
        stopped=np.zeros(T, dtype=bool),
        playmode_names=_PLAYMODES,
    )
    match.validate()
    return match


def stpg_match(game: StpgGame) -> Match:
    """A Space-Time Possession Game: cell (x, y) is drawn at its centre
    (x + 0.5 - W/2, y + 0.5 - H/2)."""
    cfg = game.config
    offset = np.array([cfg.width / 2 - 0.5, cfg.height / 2 - 0.5])
    players = game.positions.astype(np.float64) - offset
    params = {
        "home": game.home, "away": game.away, "seed": game.seed, "end_tick": game.end_tick,
        "grid": [cfg.width, cfg.height], "ticks": cfg.ticks,
        "condition": asdict(cfg.condition),
        "areas_cells": game.areas.tolist(),
    }
    pitch = Pitch(length=float(cfg.width), width=float(cfg.height), goal_width=0.0)
    return _match("stpg", (game.home, game.away), players, pitch, game.winner, params,
                  step_speed=float(np.sqrt(2.0)))


def _voronoi_pitch(width: float, height: float) -> Pitch:
    return Pitch(length=float(width), width=float(height), goal_width=0.0)


def one_round_match(game: OneRoundGame) -> Match:
    """Two frames: the random opponents alone (home pieces absent), then both teams."""
    n, m = len(game.home), len(game.away)
    N = max(n, m)
    players = np.full((2, 2, N, 2), np.nan)
    players[:, 1, :m] = game.away
    players[1, 0, :n] = game.home
    params = {"strategy": game.strategy, "seed": game.seed, "game": game.game,
              "home_pct": round(game.home_pct, 4), "areas_home": game.areas_home.tolist(),
              "areas_away": game.areas_away.tolist()}
    winner = 0 if game.won else 1
    return _match("voronoi-game", (game.strategy, "Random opponents"), players,
                  _voronoi_pitch(game.arena.width, game.arena.height), winner, params,
                  step_speed=0.0)


def rounds_match(game: RoundsGame) -> Match:
    """One frame per round (frame 0 = the starting positions)."""
    cfg = game.config
    params = {"home": game.home, "away": game.away, "seed": game.seed, "game": game.game,
              "rounds": cfg.rounds, "max_step": cfg.max_step,
              "home_pct": np.round(game.home_pct, 4).tolist()}
    winner = None if game.home_pct[-1] == 50.0 else (0 if game.won else 1)
    return _match("voronoi-game", (game.home, game.away), game.positions,
                  _voronoi_pitch(cfg.arena.width, cfg.arena.height), winner, params,
                  step_speed=cfg.max_step)
