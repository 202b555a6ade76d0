"""Computed results kept so they are computed once, keyed by kind and the hash of their inputs."""

from __future__ import annotations

import hashlib
import json

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from matchlab.store.models import ArtifactRow
from matchlab.store.rows import get_row


def artifact_key(*parts: object) -> str:
    """Stable hash of an artifact's inputs (input sha256s, parameters, code version)."""
    text = json.dumps(parts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def get_artifact(session: Session, kind: str, key: str) -> ArtifactRow | None:
    return session.scalar(select(ArtifactRow).where(ArtifactRow.kind == kind, ArtifactRow.key == key))


def put_artifact(
    session: Session, kind: str, key: str, *, payload: dict | list | None = None, blob: bytes | None = None,
    match_id: int | None = None,
) -> ArtifactRow:
    """Insert (or return the identical existing) artifact; idempotent under concurrency."""
    existing = get_artifact(session, kind, key)
    if existing is not None:
        return existing
    row = ArtifactRow(kind=kind, key=key, match_id=match_id,
                      payload=None if payload is None else json.dumps(payload), blob=blob)
    try:
        with session.begin_nested():
            session.add(row)
            session.flush()
    except IntegrityError:
        existing = get_artifact(session, kind, key)
        if existing is None:
            raise
        return existing
    return row


def list_artifacts(session: Session, kind: str, *, offset: int = 0, limit: int = 100) -> list[ArtifactRow]:
    """Artifacts of one kind, newest first."""
    q = select(ArtifactRow).where(ArtifactRow.kind == kind).order_by(ArtifactRow.id.desc())
    return list(session.scalars(q.offset(offset).limit(limit)))


def get_artifact_by_id(session: Session, kind: str, artifact_id: int) -> ArtifactRow | None:
    row = get_row(session, ArtifactRow, artifact_id)
    return row if row is not None and row.kind == kind else None
