"""Submitting, listing, cancelling and recovering jobs (used by the API, the CLI and workers)."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone

from pydantic import ValidationError
from sqlalchemy.orm import Session

from matchlab.errors import MatchlabError
from matchlab.jobs.kinds import Cost, ParamRefused, get_kind, load_kinds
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


class QuotaExceeded(MatchlabError):
    """The client already has as many jobs queued or running as it may (HTTP 429)."""


@dataclass(frozen=True)
class Client:
    """Who submits a job: the owner (a token holder, the CLI) or an anonymous loopback client,
    one quota per ``key``; the owner's jobs are taken from the queue first."""

    key: str = "owner"
    owner: bool = True


OWNER = Client()
OWNER_PRIORITY = 10


def input_hash(kind: str, params: dict, inputs: list[str]) -> str:
    text = json.dumps({"kind": kind, "params": params, "inputs": sorted(inputs)}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _size(n: float) -> str:
    return f"{n / (1 << 20):,.0f} MB"


def _duration(s: float) -> str:
    return f"{s / 3600:.1f} h" if s >= 3600 else f"{s / 60:.1f} min" if s >= 120 else f"{s:.0f} s"


def check_cost(kind_name: str, cost: Cost, settings: Settings) -> None:
    """Refuse (JobParamsError, a 422) a job whose estimate is over a cap, naming the
    parameters it grows with, the estimate and the setting that raises the cap."""
    over = []
    if cost.memory_bytes > settings.job_memory_bytes:
        over.append(f"needs an estimated {_size(cost.memory_bytes)} of memory, over the "
                    f"{_size(settings.job_memory_bytes)} a job may use (MATCHLAB_JOB_MEMORY_BYTES)")
    if cost.seconds > settings.job_max_seconds:
        over.append(f"needs an estimated {_duration(cost.seconds)} of work, over the "
                    f"{_duration(settings.job_max_seconds)} a job may take (MATCHLAB_JOB_MAX_SECONDS)")
    if not over:
        return
    names = ", ".join(cost.grows_with) or "its parameters"
    msg = f"{cost.what} {' and '.join(over)}: make {names} smaller, or raise the setting"
    raise JobParamsError(f"job kind '{kind_name}' is over its cost caps",
                         [{"loc": list(cost.grows_with[:1]), "msg": msg, "type": "job_cost",
                           "estimate": cost.to_dict()}])


def _check_quota(session: Session, settings: Settings, client: Client) -> None:
    quota = settings.job_quota_owner if client.owner else settings.job_quota_anonymous
    active = job_store.count_active(session, client.key)
    if active >= quota:
        setting = "MATCHLAB_JOB_QUOTA_OWNER" if client.owner else "MATCHLAB_JOB_QUOTA_ANONYMOUS"
        who = "the owner has" if client.owner else "this client (no token) has"
        raise QuotaExceeded(f"{who} {active} jobs queued or running, the most it may ({setting}={quota}): "
                            "wait for one to finish or cancel one" + ("" if client.owner else
                                                                     ", or send the admin token"))


def submit(session: Session, settings: Settings, kind_name: str, raw_params: dict | None,
           *, reuse: bool = True, client: Client = OWNER) -> tuple[JobRow, bool]:
    """Validate, cost and queue a job. Returns (job, reused): an identical job (same kind,
    params and inputs) that succeeded before, or is queued or running, is returned instead of
    running again. Raises JobParamsError (a 422: bad parameters, or over a cost cap) and
    QuotaExceeded (a 429)."""
    load_kinds(settings.job_modules)
    kind = get_kind(kind_name)
    try:
        params = kind.params.model_validate(raw_params or {})
    except ValidationError as exc:
        raise JobParamsError(f"invalid parameters for job kind '{kind_name}'",
                             json.loads(exc.json(include_url=False))) from None
    try:
        cost = kind.estimate(params, session, settings)
    except ParamRefused as exc:
        raise JobParamsError(f"invalid parameters for job kind '{kind_name}'",
                             [{"loc": [exc.param], "msg": str(exc), "type": "value_error"}]) from None
    check_cost(kind_name, cost, settings)
    canonical = params.model_dump(mode="json")
    digest = input_hash(kind_name, canonical, kind.inputs(session, params))
    if reuse:
        earlier = job_store.reusable_job(session, digest, stale_after_s=settings.job_stale_after_s,
                                         data_dir=settings.data_dir)
        if earlier is not None:
            return earlier, True
    _check_quota(session, settings, client)
    job = job_store.add_job(session, kind=kind_name, params_json=json.dumps(canonical, sort_keys=True),
                            input_hash=digest, status="queued", time_limit_s=kind.limit_for(cost, params),
                            max_attempts=kind.max_attempts, message="queued", progress=0.0, attempts=0,
                            cancel_requested=False, client=client.key,
                            priority=OWNER_PRIORITY if client.owner else 0,
                            estimate_json=json.dumps(cost.to_dict()))
    return job, False


def dispatch(settings: Settings, job: JobRow) -> None:
    """Put a committed queued job on the queue (call after the transaction that created it)."""
    from matchlab.jobs.queue import enqueue

    enqueue(settings, job.id, priority=job.priority or 0)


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
    sent). Returns the ids queued again.

    A job someone asked to cancel is never queued again, whatever became of its worker: it is
    cancelled here (issue 27: a cancelled job whose worker the kernel then killed for its memory
    was queued again, and grew to 9 GB a second time)."""
    from matchlab.jobs.queue import enqueue, pending_job_ids

    url = settings.resolved_database_url
    now = datetime.now(timezone.utc)
    cutoff = now - timedelta(seconds=settings.job_stale_after_s)
    requeued: list[tuple[int, int]] = []
    with session_scope(url) as s:
        queued = [j for j in job_store.queued_jobs(s) if _aware(j.heartbeat_at or j.created_at) < cutoff]
        if queued:
            on_queue = pending_job_ids(settings)
            for job in queued:
                if job.cancel_requested:
                    job.status, job.finished_at, job.message = "cancelled", now, "cancelled before it started"
                elif job.id not in on_queue:
                    job.message = "queued again (its queue message was lost)"
                    job.heartbeat_at = now  # not again before another cutoff
                    requeued.append((job.id, job.priority or 0))
        for job in job_store.running_jobs(s):
            beat = _aware(job.heartbeat_at)
            if beat is not None and beat >= cutoff:
                continue
            if job.cancel_requested:
                job.status, job.finished_at = "cancelled", now
                job.message = f"cancelled (its worker {job.worker} was lost while it stopped)"
            elif job.attempts >= job.max_attempts:
                job.status, job.error = "failed", f"gave up after {job.attempts} attempts (worker lost)"
                job.message = f"worker {job.worker} lost"
                job.finished_at = now
            else:
                job.status, job.message = "queued", f"worker {job.worker} lost; queued again"
                requeued.append((job.id, job.priority or 0))
    for job_id, priority in requeued:
        enqueue(settings, job_id, priority=priority)
    return [job_id for job_id, _ in requeued]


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
