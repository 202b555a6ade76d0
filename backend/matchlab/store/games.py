"""Stored results of the spatial games (thesis §3.2-3.5): one row per game, tournament or series."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from matchlab.store.models import GameRunRow
from matchlab.store.rows import require_row


def add_game_run(session: Session, *, game: str, params_json: str, input_hash: str, results_json: str,
                 match_id: int | None = None) -> GameRunRow:
    run = GameRunRow(game=game, params_json=params_json, input_hash=input_hash, results_json=results_json,
                     match_id=match_id)
    session.add(run)
    session.flush()
    return run


def get_game_run(session: Session, run_id: int) -> GameRunRow:
    return require_row(session, GameRunRow, run_id, "game run")


def list_game_runs(session: Session, *, game: str | None = None, offset: int = 0, limit: int = 50) -> list[GameRunRow]:
    """Runs newest first, optionally of one game."""
    q = select(GameRunRow)
    if game:
        q = q.where(GameRunRow.game == game)
    return list(session.scalars(q.order_by(GameRunRow.id.desc()).offset(offset).limit(limit)))
