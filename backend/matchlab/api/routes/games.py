"""Spatial games: the strategies and rules on offer, and the stored results of game jobs.

Games are launched as jobs (``POST /api/jobs`` with kind ``stpg-game``, ``stpg-tournament``,
``voronoi-series`` or ``voronoi-rounds``); single games are also stored as matches, so the
viewer replays them with their cells.
"""

from __future__ import annotations

import json
from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, Query
from pydantic import BaseModel

from matchlab.api.deps import Offset, SessionDep
from matchlab.store import games as game_store
from matchlab.store.models import GameRunRow

router = APIRouter(prefix="/api/games", tags=["games"])


class GameRunSummary(BaseModel):
    id: int
    game: str
    params: dict
    created_at: datetime
    match_id: int | None


class GameRunOut(GameRunSummary):
    results: dict


class GameCatalogue(BaseModel):
    stpg_strategies: list[str]
    stpg_conditions: dict[str, str]
    voronoi_strategies: list[str]
    rounds_strategies: list[str]
    thesis: dict


def _summary(r: GameRunRow) -> dict:
    return {"id": r.id, "game": r.game, "params": json.loads(r.params_json), "created_at": r.created_at,
            "match_id": r.match_id}


@router.get("/catalogue", response_model=GameCatalogue)
def catalogue():
    from matchlab.games import STPG_STRATEGIES, STRONG_WEAK_MIX, VORONOI_STRATEGIES, WINNING_CONDITIONS
    from matchlab.games import reference

    return GameCatalogue(
        stpg_strategies=list(STPG_STRATEGIES), stpg_conditions=dict(WINNING_CONDITIONS),
        voronoi_strategies=list(VORONOI_STRATEGIES), rounds_strategies=list(STRONG_WEAK_MIX),
        thesis={"table_3_3_total_wins": reference.TABLE_3_3_TOTAL_WINS,
                "table_3_4_average_area_pct": reference.TABLE_3_4_AVERAGE_AREA,
                "table_3_5": {k: dict(zip(("wins", "mean_pct", "median_pct"), v)) for k, v in reference.TABLE_3_5.items()}},
    )


@router.get("", response_model=list[GameRunSummary])
def list_runs(session: SessionDep, game: str | None = None,
              offset: Offset = 0, limit: Annotated[int, Query(ge=1, le=500)] = 50):
    return [_summary(r) for r in game_store.list_game_runs(session, game=game, offset=offset, limit=limit)]


@router.get("/{run_id}", response_model=GameRunOut)
def get_run(run_id: int, session: SessionDep):
    r = game_store.get_game_run(session, run_id)
    return {**_summary(r), "results": json.loads(r.results_json)}
