"""Job records: the queue carries only ids; status, progress, results and errors live here."""

from __future__ import annotations

import json
from datetime import datetime, timedelta, timezone

from pathlib import Path

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from matchlab.store.models import AnalysisRunRow, ArtifactRow, GameRunRow, JobRow, MatchRow
from matchlab.store.rows import get_row, require_row


def find_job(session: Session, job_id: int, *, for_update: bool = False) -> JobRow | None:
    """The job, or None when there is none; ``for_update`` locks its row where the database can
    (a worker claiming it)."""
    if for_update:
        return session.get(JobRow, job_id, with_for_update=True)
    return get_row(session, JobRow, job_id)


def get_job(session: Session, job_id: int) -> JobRow:
    """The job; NotFoundError when there is none."""
    return require_row(session, JobRow, job_id, "job")


def add_job(session: Session, **columns) -> JobRow:
    job = JobRow(**columns)
    session.add(job)
    session.flush()
    return job


# What a job's result points at (JobOutput.write's references): a result is alive while they
# are all stored. An analysis deleted, a match deleted (its artifacts go with it) or stored again
# under a new id leave the job's result dead, and an identical new job must run again.
_REFERENCES = {"run_id": AnalysisRunRow, "game_run_id": GameRunRow, "match_id": MatchRow, "artifact_id": ArtifactRow}


def result_alive(session: Session, job: JobRow, data_dir: Path | None = None) -> bool:
    """Whether everything the job's result points at is still stored: rows, and files in the
    data directory (``"file"``: a path relative to it, e.g. a replay clip)."""
    try:
        result = json.loads(job.result_json or "{}")
    except ValueError:
        return False
    if not isinstance(result, dict):
        return False
    refs = [(model, result[key]) for key, model in _REFERENCES.items() if result.get(key) is not None]
    artifacts = result.get("artifacts") or {}
    refs += [(ArtifactRow, i) for i in (artifacts.values() if isinstance(artifacts, dict) else [])]
    if result.get("file") is not None:
        name = result["file"]
        if data_dir is None or not isinstance(name, str) or not (Path(data_dir) / name).is_file():
            return False
    return all(isinstance(i, int) and get_row(session, model, i) is not None for model, i in refs)


def reusable_job(session: Session, input_hash: str, *, stale_after_s: float = 15.0,
                 data_dir: Path | None = None) -> JobRow | None:
    """The newest succeeded job with these inputs whose results are all still stored, else one
    that is queued or running on a live worker, else None (never a dead one)."""
    done = session.scalars(select(JobRow).where(JobRow.input_hash == input_hash, JobRow.status == "succeeded")
                           .order_by(JobRow.id.desc()).limit(5))
    for job in done:
        if result_alive(session, job, data_dir):
            return job
    cutoff = datetime.now(timezone.utc) - timedelta(seconds=stale_after_s)
    for job in session.scalars(select(JobRow).where(JobRow.input_hash == input_hash,
                                                    JobRow.status.in_(("queued", "running")))
                               .order_by(JobRow.id.desc()).limit(5)):
        beat = job.heartbeat_at
        if beat is not None and beat.tzinfo is None:
            beat = beat.replace(tzinfo=timezone.utc)
        if job.status == "queued" or (beat is not None and beat >= cutoff):
            return job
    return None


def list_jobs(session: Session, *, status: str | None = None, kind: str | None = None,
              offset: int = 0, limit: int = 50) -> list[JobRow]:
    """Jobs newest first, optionally of one status or kind."""
    q = select(JobRow)
    if status:
        q = q.where(JobRow.status == status)
    if kind:
        q = q.where(JobRow.kind == kind)
    return list(session.scalars(q.order_by(JobRow.id.desc()).offset(offset).limit(limit)))


def running_jobs(session: Session) -> list[JobRow]:
    return list(session.scalars(select(JobRow).where(JobRow.status == "running")))


def queued_jobs(session: Session) -> list[JobRow]:
    return list(session.scalars(select(JobRow).where(JobRow.status == "queued")))


def count_active(session: Session, client: str) -> int:
    """Jobs of ``client`` that are queued or running (its quota's count)."""
    return int(session.scalar(select(func.count()).select_from(JobRow)
                              .where(JobRow.client == client, JobRow.status.in_(("queued", "running")))) or 0)


def active_job(session: Session, input_hash: str) -> JobRow | None:
    """The newest queued or running job with these inputs (what a GET of its result names)."""
    return session.scalar(select(JobRow).where(JobRow.input_hash == input_hash,
                                               JobRow.status.in_(("queued", "running")))
                          .order_by(JobRow.id.desc()).limit(1))
