"""Stored matches: metadata rows and their frames, one compressed blob per match."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from sqlalchemy import func, or_, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from matchlab.errors import NotFoundError
from matchlab.model.match import Match
from matchlab.store.models import MatchFramesRow, MatchRow
from matchlab.store.rows import get_row, require_row


@dataclass(frozen=True)
class Page:
    items: list[MatchRow]
    total: int
    offset: int
    limit: int


def find_by_sha(session: Session, sha256: str) -> MatchRow | None:
    return session.scalar(select(MatchRow).where(MatchRow.sha256 == sha256))


def add_match(session: Session, match: Match, *, name: str | None = None,
              blob: bytes | None = None) -> tuple[MatchRow, bool]:
    """Store a parsed match (metadata row + compressed frames) unless its sha256 is known.

    Returns (row, created). The caller's transaction covers both rows, so a failure leaves
    nothing behind; a concurrent insert of the same file resolves to the existing row.
    ``blob`` is ``match.to_npz_bytes()`` made before the transaction began: compressing a
    RoboCup match takes ~0.7 s, and a write transaction must not hold the database that long
    (it is made here when not given).
    """
    meta = match.meta
    existing = find_by_sha(session, meta.source_sha256)
    if existing is not None:
        return existing, False
    blob = match.to_npz_bytes() if blob is None else blob
    row = MatchRow(
        sha256=meta.source_sha256,
        name=(name or meta.source_name or "match")[:255],
        league=meta.league,
        format=meta.format,
        format_version=meta.format_version,
        team_left=meta.teams[0].name,
        team_right=meta.teams[1].name,
        score_left=int(meta.final_score[0]),
        score_right=int(meta.final_score[1]),
        n_frames=match.n_frames,
        frame_rate_hz=float(meta.frame_rate_hz),
        played_at=meta.played_at,
        meta_json=meta.to_json(),
        size_bytes=len(blob),
    )
    row.frames = MatchFramesRow(npz=blob)
    try:
        with session.begin_nested():
            session.add(row)
            session.flush()
    except IntegrityError:
        existing = find_by_sha(session, meta.source_sha256)
        if existing is None:
            raise
        return existing, False
    return row, True


def get_match_row(session: Session, match_id: int) -> MatchRow:
    return require_row(session, MatchRow, match_id, "match")


def load_match(session: Session, match_id: int, arrays: tuple[str, ...] | None = None) -> Match:
    """The full :class:`Match` (arrays decompressed from the blob), or with ``arrays`` only
    those of its optional arrays (:meth:`Match.from_npz_bytes`)."""
    frames = get_row(session, MatchFramesRow, match_id)
    if frames is None:
        raise NotFoundError(f"match {match_id} not found")
    return Match.from_npz_bytes(frames.npz, arrays)


def list_matches(
    session: Session, *, offset: int = 0, limit: int = 50, league: str | None = None, team: str | None = None
) -> Page:
    q = select(MatchRow)
    if league:
        q = q.where(MatchRow.league == league)
    if team:
        pattern = f"%{team}%"
        q = q.where(or_(MatchRow.team_left.ilike(pattern), MatchRow.team_right.ilike(pattern)))
    total = session.scalar(select(func.count()).select_from(q.subquery())) or 0
    rows = session.scalars(q.order_by(MatchRow.id).offset(offset).limit(limit)).all()
    return Page(items=list(rows), total=int(total), offset=offset, limit=limit)


def delete_match(session: Session, match_id: int) -> None:
    row = get_match_row(session, match_id)
    session.delete(row)


def sha256s(session: Session, match_ids: Sequence[int]) -> list[str]:
    """The sha256 of each stored match, in the order asked (NotFoundError for an unknown id)."""
    return [get_match_row(session, i).sha256 for i in match_ids]


def match_ids(session: Session) -> list[int]:
    """Every stored match's id, ascending."""
    return list(session.scalars(select(MatchRow.id).order_by(MatchRow.id)))
