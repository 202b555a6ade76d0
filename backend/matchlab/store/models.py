"""ORM models. Frame arrays live compressed in one blob per match, not a row per player."""

from __future__ import annotations

from datetime import datetime, timezone

from sqlalchemy import (
    Boolean, DateTime, Float, ForeignKey, Index, Integer, LargeBinary, String, Text, UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


def utcnow() -> datetime:
    return datetime.now(timezone.utc)


class Base(DeclarativeBase):
    pass


class MatchRow(Base):
    __tablename__ = "matches"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    sha256: Mapped[str] = mapped_column(String(64), unique=True, nullable=False)
    name: Mapped[str] = mapped_column(String(255), nullable=False)
    league: Mapped[str] = mapped_column(String(32), nullable=False, index=True)
    format: Mapped[str] = mapped_column(String(32), nullable=False)
    format_version: Mapped[str] = mapped_column(String(16), nullable=False)
    team_left: Mapped[str] = mapped_column(String(128), nullable=False, index=True)
    team_right: Mapped[str] = mapped_column(String(128), nullable=False, index=True)
    score_left: Mapped[int] = mapped_column(Integer, nullable=False)
    score_right: Mapped[int] = mapped_column(Integer, nullable=False)
    n_frames: Mapped[int] = mapped_column(Integer, nullable=False)
    frame_rate_hz: Mapped[float] = mapped_column(Float, nullable=False)
    played_at: Mapped[str | None] = mapped_column(String(32), nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)
    meta_json: Mapped[str] = mapped_column(Text, nullable=False)
    size_bytes: Mapped[int] = mapped_column(Integer, nullable=False)

    frames: Mapped["MatchFramesRow"] = relationship(
        back_populates="match", cascade="all, delete-orphan", passive_deletes=True, uselist=False
    )


class MatchFramesRow(Base):
    __tablename__ = "match_frames"

    match_id: Mapped[int] = mapped_column(ForeignKey("matches.id", ondelete="CASCADE"), primary_key=True)
    npz: Mapped[bytes] = mapped_column(LargeBinary, nullable=False)

    match: Mapped[MatchRow] = relationship(back_populates="frames")


class ArtifactRow(Base):
    """A computed result kept so it is computed once: keyed by kind and the hash of its inputs."""

    __tablename__ = "artifacts"
    __table_args__ = (UniqueConstraint("kind", "key", name="uq_artifacts_kind_key"),
                      Index("ix_artifacts_match", "match_id"))

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    kind: Mapped[str] = mapped_column(String(64), nullable=False)
    key: Mapped[str] = mapped_column(String(64), nullable=False)
    match_id: Mapped[int | None] = mapped_column(ForeignKey("matches.id", ondelete="CASCADE"), nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)
    payload: Mapped[str | None] = mapped_column(Text, nullable=True)
    blob: Mapped[bytes | None] = mapped_column(LargeBinary, nullable=True)


class JobRow(Base):
    """One unit of off-request work (analysis run, tournament...). See matchlab.jobs."""

    __tablename__ = "jobs"
    __table_args__ = (Index("ix_jobs_input_hash", "input_hash"), Index("ix_jobs_status", "status"))

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    kind: Mapped[str] = mapped_column(String(64), nullable=False)
    params_json: Mapped[str] = mapped_column(Text, nullable=False)
    input_hash: Mapped[str] = mapped_column(String(64), nullable=False)
    status: Mapped[str] = mapped_column(String(16), nullable=False, default="queued")
    progress: Mapped[float] = mapped_column(Float, nullable=False, default=0.0)
    message: Mapped[str] = mapped_column(Text, nullable=False, default="")
    attempts: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    max_attempts: Mapped[int] = mapped_column(Integer, nullable=False, default=3)
    cancel_requested: Mapped[bool] = mapped_column(Boolean, nullable=False, default=False)
    time_limit_s: Mapped[float] = mapped_column(Float, nullable=False, default=3600.0)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    heartbeat_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    worker: Mapped[str | None] = mapped_column(String(128), nullable=True)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)
    traceback: Mapped[str | None] = mapped_column(Text, nullable=True)
    result_json: Mapped[str | None] = mapped_column(Text, nullable=True)
    reused_from: Mapped[int | None] = mapped_column(Integer, nullable=True)
