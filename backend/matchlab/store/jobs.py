"""Job records: the queue carries only ids; status, progress, results and errors live here."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from matchlab.store.models import JobRow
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


def reusable_job(session: Session, input_hash: str) -> JobRow | None:
    """The newest succeeded job with these inputs, else a queued or running one, else None."""
    done = session.scalar(select(JobRow).where(JobRow.input_hash == input_hash, JobRow.status == "succeeded")
                          .order_by(JobRow.id.desc()).limit(1))
    if done is not None:
        return done
    return session.scalar(select(JobRow).where(JobRow.input_hash == input_hash,
                                               JobRow.status.in_(("queued", "running"))).limit(1))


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
