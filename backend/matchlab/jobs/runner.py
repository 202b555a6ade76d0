"""Executing one job in a worker: claim, run under a watchdog, store the result atomically.

The watchdog thread writes the heartbeat and progress every half second, reads the job's
cancel flag, and enforces the kind's time limit. When the job must stop it sets the context's
interrupt flag and, if the job runs on the process's main thread (huey process workers),
raises :class:`JobInterrupted` there through SIGUSR2 so even code that never reports progress
stops within a second.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import socket
import threading
import time
import traceback
from datetime import datetime, timezone

from sqlalchemy.exc import OperationalError

from matchlab.jobs.context import JobContext, JobInterrupted
from matchlab.jobs.kinds import get_kind, load_kinds
from matchlab.store import jobs as job_store
from matchlab.store.db import session_scope
from matchlab.store.models import JobRow

log = logging.getLogger(__name__)
TERMINAL = ("succeeded", "failed", "cancelled")
HEARTBEAT_S = 0.5


def _now() -> datetime:
    return datetime.now(timezone.utc)


def _aware(dt: datetime | None) -> datetime | None:
    # SQLite hands back naive datetimes even for timezone-aware columns.
    return dt.replace(tzinfo=timezone.utc) if dt is not None and dt.tzinfo is None else dt


def _claim(url: str, job_id: int, stale_after_s: float) -> JobRow | None:
    with session_scope(url) as s:
        job = job_store.find_job(s, job_id, for_update=True)
        if job is None or job.status in TERMINAL:
            return None
        if job.status == "running":
            beat = _aware(job.heartbeat_at)
            if beat is not None and (_now() - beat).total_seconds() < stale_after_s:
                return None  # a live worker has it (duplicate delivery)
        if job.cancel_requested:
            job.status, job.finished_at, job.message = "cancelled", _now(), "cancelled before it started"
            return None
        job.attempts += 1
        if job.attempts > job.max_attempts:
            job.status, job.finished_at = "failed", _now()
            job.error = f"gave up after {job.max_attempts} attempts (the worker was lost each time)"
            return None
        job.status, job.started_at, job.heartbeat_at = "running", _now(), _now()
        job.worker = f"{socket.gethostname()}:{os.getpid()}"
        job.message = "started" if job.attempts == 1 else f"retrying (attempt {job.attempts})"
        s.flush()
        s.expunge(job)
        return job


class _Watchdog(threading.Thread):
    def __init__(self, url: str, ctx: JobContext, main_thread: bool):
        super().__init__(daemon=True, name=f"job-{ctx.job_id}-watchdog")
        self.url, self.ctx, self.main_thread = url, ctx, main_thread
        self.done = threading.Event()

    def run(self) -> None:
        last = None
        while not self.done.wait(HEARTBEAT_S):
            snap = self.ctx.snapshot()
            try:
                with session_scope(self.url) as s:
                    job = job_store.find_job(s, self.ctx.job_id)
                    if job is None:
                        return
                    job.heartbeat_at = _now()
                    if snap != last:
                        job.progress, job.message = snap
                        last = snap
                    cancel = job.cancel_requested
            except Exception as exc:  # noqa: BLE001 - a DB hiccup must not kill the job; retry next beat
                log.warning("job %s: heartbeat not written (%s: %s); retrying", self.ctx.job_id,
                            type(exc).__name__, exc)
                continue
            reason = "cancelled" if cancel else None
            try:
                self.ctx.check()
            except JobInterrupted as exc:
                reason = exc.reason
            if reason:
                self.ctx.interrupt(reason)
                if self.main_thread:
                    os.kill(os.getpid(), signal.SIGUSR2)
                return


def _raise_interrupt(_signum, _frame):
    raise JobInterrupted("interrupted")


def _retrying(what: str, job_id: int, fn, *, for_s: float):
    """``fn()``, tried again while the database is locked for up to ``for_s`` seconds: a claim or
    a result lost to a busy moment would otherwise leave the job stuck (issue 15, case 5)."""
    deadline = time.monotonic() + for_s
    delay = 0.1
    while True:
        try:
            return fn()
        except OperationalError as exc:
            if time.monotonic() + delay > deadline:
                raise
            log.warning("job %s: %s hit a database error (%s); trying again in %.1f s", job_id, what,
                        str(exc).splitlines()[0], delay)
            time.sleep(delay)
            delay = min(2 * delay, 2.0)


def execute(job_id: int, database_url: str, *, dask_address: str = "", job_modules: str = "",
            stale_after_s: float = 15.0) -> str:
    """Run job ``job_id`` to a terminal state (unless another worker holds it). Returns status.

    A claim that keeps failing (the database locked for longer than ``stale_after_s``) raises and
    leaves the job queued: the reaper finds it without a queue message and queues it again."""
    # Kinds are imported before the claim: the heartbeat starts with the job, and a claimed job
    # whose worker spends seconds importing would look lost to the reaper.
    try:
        load_kinds(job_modules)
        not_loaded = None
    except Exception as exc:  # noqa: BLE001 - recorded on the job below
        not_loaded = exc
    job = _retrying("claim", job_id, lambda: _claim(database_url, job_id, stale_after_s), for_s=stale_after_s)
    if job is None:
        return "skipped"
    try:
        if not_loaded is not None:
            raise not_loaded
        kind = get_kind(job.kind)
    except Exception as exc:  # noqa: BLE001 - a worker that cannot run the kind says so on the job
        _finish(database_url, job_id, "failed", {"error": f"this worker cannot run kind {job.kind!r}: "
                                                           f"{type(exc).__name__}: {exc}",
                                                  "traceback": traceback.format_exc(), "message": "failed"},
                stale_after_s)
        return "failed"
    ctx = JobContext(job_id, database_url, dask_address=dask_address, time_limit_s=job.time_limit_s)
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGUSR2, _raise_interrupt) if main else None
    dog = _Watchdog(database_url, ctx, main)
    dog.start()
    status, fields = "failed", {}
    try:
        try:
            params = kind.params.model_validate(json.loads(job.params_json))
            output = kind.run(ctx, params)
        finally:
            dog.done.set()
            dog.join()
        def commit() -> None:
            with session_scope(database_url) as s:
                refs = output.write(s) if output.write else {}
                row = job_store.get_job(s, job_id)
                row.status, row.progress, row.finished_at = "succeeded", 1.0, _now()
                row.message = "done"
                row.result_json = json.dumps({**output.summary, **(refs or {})}, default=str)

        _retrying("storing the result", job_id, commit, for_s=stale_after_s)
        return "succeeded"
    except JobInterrupted:
        reason = ctx._interrupt or "cancelled"
        status = "cancelled" if reason == "cancelled" else "failed"
        fields = {"error": None if status == "cancelled" else f"time limit of {job.time_limit_s:g} s exceeded",
                  "message": "cancelled" if status == "cancelled" else "time limit exceeded"}
    except Exception as exc:  # noqa: BLE001 - every failure is recorded on the job
        fields = {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(), "message": "failed"}
    finally:
        if main:
            signal.signal(signal.SIGUSR2, previous or signal.SIG_DFL)
    _finish(database_url, job_id, status, fields, stale_after_s)
    return status


def _finish(database_url: str, job_id: int, status: str, fields: dict, stale_after_s: float) -> None:
    def record() -> None:
        with session_scope(database_url) as s:
            row = job_store.get_job(s, job_id)
            row.status, row.finished_at = status, _now()
            for k, v in fields.items():
                setattr(row, k, v)

    _retrying("recording the outcome", job_id, record, for_s=stale_after_s)
