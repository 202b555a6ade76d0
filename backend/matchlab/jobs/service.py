"""Submitting, listing, cancelling and recovering jobs (used by the API, the CLI and workers)."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from datetime import datetime, timedelta, timezone

from pydantic import ValidationError
from sqlalchemy.orm import Session

from matchlab.errors import MatchlabError
from matchlab.jobs.kinds import get_kind, load_kinds
from matchlab.jobs.runner import TERMINAL
from matchlab.settings import Settings
from matchlab.store import jobs as job_store
from matchlab.store.db import session_scope
from matchlab.store.models import JobRow

log = logging.getLogger(__name__)


class JobParamsError(MatchlabError):
    """The parameters do not fit the kind; ``errors`` lists them (pydantic's format)."""

    def __init__(self, message: str, errors: list | None = None):
        self.errors = errors or []
        super().__init__(message)


def input_hash(kind: str, params: dict, inputs: list[str]) -> str:
    text = json.dumps({"kind": kind, "params": params, "inputs": sorted(inputs)}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def submit(session: Session, settings: Settings, kind_name: str, raw_params: dict | None,
           *, reuse: bool = True) -> tuple[JobRow, bool]:
    """Validate and queue a job. Returns (job, reused): an identical job (same kind, params and
    inputs) that succeeded before is returned instead of running again."""
    load_kinds(settings.job_modules)
    kind = get_kind(kind_name)
    try:
        params = kind.params.model_validate(raw_params or {})
    except ValidationError as exc:
        raise JobParamsError(f"invalid parameters for job kind '{kind_name}'",
                             json.loads(exc.json(include_url=False))) from None
    canonical = params.model_dump(mode="json")
    digest = input_hash(kind_name, canonical, kind.inputs(session, params))
    if reuse:
        earlier = job_store.reusable_job(session, digest, stale_after_s=settings.job_stale_after_s)
        if earlier is not None:
            return earlier, True
    job = job_store.add_job(session, kind=kind_name, params_json=json.dumps(canonical, sort_keys=True),
                            input_hash=digest, status="queued", time_limit_s=kind.limit_for(params),
                            max_attempts=kind.max_attempts, message="queued", progress=0.0, attempts=0,
                            cancel_requested=False)
    return job, False


def dispatch(settings: Settings, job: JobRow) -> None:
    """Put a committed queued job on the queue (call after the transaction that created it)."""
    from matchlab.jobs.queue import enqueue

    enqueue(settings, job.id)


def cancel(session: Session, job_id: int) -> JobRow:
    """Queued jobs are cancelled at once; running ones stop at their next heartbeat (< 1 s)."""
    job = job_store.get_job(session, job_id)
    if job.status in TERMINAL:
        return job
    job.cancel_requested = True
    if job.status == "queued":
        job.status, job.message = "cancelled", "cancelled before it started"
        job.finished_at = datetime.now(timezone.utc)
    else:
        job.message = "cancelling"
    return job


def reap_stale(settings: Settings) -> list[int]:
    """Re-queue running jobs whose worker stopped beating (killed, machine lost), and queued jobs
    whose queue message is gone (a worker took it and failed to claim the job, or it was never
    sent). Returns the ids queued again."""
    from matchlab.jobs.queue import pending_job_ids

    url = settings.resolved_database_url
    cutoff = datetime.now(timezone.utc) - timedelta(seconds=settings.job_stale_after_s)
    requeued = []
    with session_scope(url) as s:
        queued = [j for j in job_store.queued_jobs(s) if _aware(j.heartbeat_at or j.created_at) < cutoff]
        if queued:
            on_queue = pending_job_ids(settings)
            for job in queued:
                if job.id not in on_queue:
                    job.message = "queued again (its queue message was lost)"
                    job.heartbeat_at = datetime.now(timezone.utc)  # not again before another cutoff
                    requeued.append(job.id)
        for job in job_store.running_jobs(s):
            beat = _aware(job.heartbeat_at)
            if beat is None or beat < cutoff:
                job.message = f"worker {job.worker} lost; queued again"
                if job.attempts >= job.max_attempts:
                    job.status, job.error = "failed", f"gave up after {job.attempts} attempts (worker lost)"
                    job.finished_at = datetime.now(timezone.utc)
                else:
                    job.status = "queued"
                    requeued.append(job.id)
    for job_id in requeued:
        from matchlab.jobs.queue import enqueue

        enqueue(settings, job_id)
    return requeued


def _aware(dt: datetime | None) -> datetime | None:
    # SQLite hands back naive datetimes even for timezone-aware columns.
    return dt.replace(tzinfo=timezone.utc) if dt is not None and dt.tzinfo is None else dt


def _reap_forever(settings: Settings, interval_s: float, parent: int) -> None:
    while os.getppid() == parent:  # ends with the worker that started it, even after kill -9
        try:
            reap_stale(settings)
        except Exception as exc:  # noqa: BLE001 - keep reaping after transient DB errors
            log.warning("job reaper: stale jobs not checked (%s: %s); trying again in %g s",
                        type(exc).__name__, exc, interval_s)
        time.sleep(interval_s)


def start_reaper(settings: Settings, interval_s: float = 5.0):
    """A process calling :func:`reap_stale` at once and then every ``interval_s``.

    A process, not a thread: huey forks its workers from the consumer process (at start, and
    again whenever one died), and a child forked while a thread of its parent was inside a
    SQLite transaction inherits SQLite's record of that lock and waits for it forever. So the
    consumer's process never opens the app database; the reaper does, in a fresh interpreter."""
    import multiprocessing

    proc = multiprocessing.get_context("spawn").Process(
        target=_reap_forever, args=(settings, interval_s, os.getpid()), daemon=True, name="matchlab-job-reaper")
    proc.start()
    return proc
