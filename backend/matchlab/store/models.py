"""ORM models. Frame arrays live compressed in one blob per match, not a row per player."""

from __future__ import annotations

from datetime import datetime, timezone

from sqlalchemy import (
    BigInteger, Boolean, DateTime, Float, ForeignKey, Index, Integer, LargeBinary, String, Text, UniqueConstraint,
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
    __table_args__ = (Index("ix_jobs_input_hash", "input_hash"), Index("ix_jobs_status", "status"),
                      Index("ix_jobs_client_status", "client", "status"))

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
    # Who submitted it (its quota: "owner", or "anon:<address>"), and its place in the queue.
    client: Mapped[str | None] = mapped_column(String(128), nullable=True)
    priority: Mapped[int] = mapped_column(Integer, nullable=False, default=0, server_default="0")
    # What it was expected to cost (matchlab.jobs.kinds.Cost) and the peak resident memory of
    # the process that ran it, in bytes.
    estimate_json: Mapped[str | None] = mapped_column(Text, nullable=True)
    peak_rss_bytes: Mapped[int | None] = mapped_column(BigInteger, nullable=True)


class AnalysisRunRow(Base):
    """One abstraction run (thesis Fig. 4.1): a concept over a corpus with its criteria."""

    __tablename__ = "analysis_runs"
    __table_args__ = (Index("ix_analysis_runs_input_hash", "input_hash"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    concept: Mapped[str] = mapped_column(String(64), nullable=False, index=True)
    params_json: Mapped[str] = mapped_column(Text, nullable=False)
    input_hash: Mapped[str] = mapped_column(String(64), nullable=False)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)
    job_id: Mapped[int | None] = mapped_column(ForeignKey("jobs.id", ondelete="SET NULL"), nullable=True)
    match_ids_json: Mapped[str] = mapped_column(Text, nullable=False, default="[]")
    n_primitives: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    n_desirable: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    n_undesirable: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    n_variables: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    n_significant: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    n_common: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    n_hubs: Mapped[int] = mapped_column(Integer, nullable=False, default=0)
    # variable classes, validation report, multilevel tables... (JSON documents)
    summary_json: Mapped[str] = mapped_column(Text, nullable=False, default="{}")
    # the primitives x variables matrix (compressed npz) the run was computed from
    matrix_npz: Mapped[bytes | None] = mapped_column(LargeBinary, nullable=True)

    hubs: Mapped[list["HubRow"]] = relationship(back_populates="run", cascade="all, delete-orphan",
                                               passive_deletes=True)


class HubRow(Base):
    __tablename__ = "hubs"
    __table_args__ = (Index("ix_hubs_run_size", "run_id", "size"), Index("ix_hubs_run_spec", "run_id", "specificity"))

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("analysis_runs.id", ondelete="CASCADE"), nullable=False)
    source: Mapped[str] = mapped_column(String(16), nullable=False, default="closed")  # closed | ranked
    size: Mapped[int] = mapped_column(Integer, nullable=False)
    support: Mapped[int] = mapped_column(Integer, nullable=False)
    undesirable: Mapped[int | None] = mapped_column(Integer, nullable=True)
    specificity: Mapped[float | None] = mapped_column(Float, nullable=True)
    broadness: Mapped[float | None] = mapped_column(Float, nullable=True)
    rectangle_number: Mapped[int] = mapped_column(Integer, nullable=False)
    variables_json: Mapped[str] = mapped_column(Text, nullable=False)
    relations_json: Mapped[str] = mapped_column(Text, nullable=False)
    thresholds_json: Mapped[str] = mapped_column(Text, nullable=False, default="[]")

    run: Mapped[AnalysisRunRow] = relationship(back_populates="hubs")


class RepresentativeRow(Base):
    """A stored hypothesis (classifies new primitives) or representative (rebuilt by a controller)."""

    __tablename__ = "representatives"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("analysis_runs.id", ondelete="CASCADE"), nullable=False, index=True)
    hub_id: Mapped[int | None] = mapped_column(ForeignKey("hubs.id", ondelete="SET NULL"), nullable=True)
    kind: Mapped[str] = mapped_column(String(16), nullable=False)  # hypothesis | representative
    name: Mapped[str] = mapped_column(String(128), nullable=False)
    payload_json: Mapped[str] = mapped_column(Text, nullable=False)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)


class GameRunRow(Base):
    """A simulated game or tournament of the spatial games (thesis §3.2-3.3)."""

    __tablename__ = "game_runs"
    __table_args__ = (Index("ix_game_runs_input_hash", "input_hash"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    game: Mapped[str] = mapped_column(String(32), nullable=False)  # stpg | stpg-tournament | voronoi | ...
    params_json: Mapped[str] = mapped_column(Text, nullable=False)
    input_hash: Mapped[str] = mapped_column(String(64), nullable=False)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)
    job_id: Mapped[int | None] = mapped_column(ForeignKey("jobs.id", ondelete="SET NULL"), nullable=True)
    match_id: Mapped[int | None] = mapped_column(ForeignKey("matches.id", ondelete="SET NULL"), nullable=True)
    results_json: Mapped[str] = mapped_column(Text, nullable=False)


class LearnRunRow(Base):
    """A learn run (thesis Fig. 5.4 closed on our own matches): its settings and report."""

    __tablename__ = "learn_runs"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow, nullable=False)
    job_id: Mapped[int | None] = mapped_column(ForeignKey("jobs.id", ondelete="SET NULL"), nullable=True)
    params_json: Mapped[str] = mapped_column(Text, nullable=False)
    opponent: Mapped[str] = mapped_column(String(64), nullable=False)
    start: Mapped[str] = mapped_column(String(32), nullable=False)  # strategy spec: 1-5 or stored:ID
    learnt_strategy_id: Mapped[int | None] = mapped_column(ForeignKey("artifacts.id", ondelete="SET NULL"),
                                                           nullable=True)
    report_json: Mapped[str] = mapped_column(Text, nullable=False, default="{}")

    links: Mapped[list["LearnLinkRow"]] = relationship(cascade="all, delete-orphan", passive_deletes=True)


class LearnLinkRow(Base):
    """What a learn run played, abstracted and built: one stored match, analysis run, hub or
    strategy per row (``kind`` says which column holds it)."""

    __tablename__ = "learn_links"
    __table_args__ = (Index("ix_learn_links_run", "run_id", "kind"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("learn_runs.id", ondelete="CASCADE"), nullable=False)
    # match | held-out-start | held-out-learnt | analysis | hub | strategy
    kind: Mapped[str] = mapped_column(String(16), nullable=False)
    generation: Mapped[int | None] = mapped_column(Integer, nullable=True)  # 0-based; None for held-out
    seed: Mapped[int | None] = mapped_column(Integer, nullable=True)
    match_id: Mapped[int | None] = mapped_column(ForeignKey("matches.id", ondelete="CASCADE"), nullable=True)
    analysis_id: Mapped[int | None] = mapped_column(ForeignKey("analysis_runs.id", ondelete="CASCADE"), nullable=True)
    hub_id: Mapped[int | None] = mapped_column(ForeignKey("hubs.id", ondelete="CASCADE"), nullable=True)
    strategy_id: Mapped[int | None] = mapped_column(ForeignKey("artifacts.id", ondelete="CASCADE"), nullable=True)
