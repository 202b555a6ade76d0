"""Executing one job in a worker: claim, run under a watchdog, store the result atomically.

The watchdog thread writes the heartbeat and progress every half second, reads the job's
cancel flag, and enforces the job's time limit (sized to its estimate). When the job must stop
it sets the context's interrupt flag and, if the job runs on the process's main thread (huey
process workers), raises :class:`JobInterrupted` there through SIGUSR2. Python runs that signal
handler only between bytecodes, so a job inside one long numpy or C call would not see it: if
the job has not stopped ``HARD_STOP_S`` after the signal, the watchdog records the outcome and
ends the worker process itself (huey's consumer starts another). A cancel thus stops within a
second, whatever the job is doing.

The job runs under an address-space limit (RLIMIT_AS, ``MATCHLAB_JOB_MEMORY_BYTES``), as the
upload readers do: a job whose estimate was wrong fails with a MemoryError, the machine never
runs out of memory.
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
from matchlab.store.db import read_scope, session_scope
from matchlab.store.models import JobRow

log = logging.getLogger(__name__)
TERMINAL = ("succeeded", "failed", "cancelled")
HEARTBEAT_S = 0.5
CANCEL_POLL_S = 0.1
HARD_STOP_S = 0.4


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
        last, beat = None, 0.0
        # The cancel flag is read every CANCEL_POLL_S (a read blocks no writer); the heartbeat and
        # progress are written every HEARTBEAT_S.
        while not self.done.wait(CANCEL_POLL_S):
            try:
                if time.monotonic() - beat >= HEARTBEAT_S:
                    snap = self.ctx.snapshot()
                    with session_scope(self.url) as s:
                        job = job_store.find_job(s, self.ctx.job_id)
                        if job is None:
                            return
                        job.heartbeat_at = _now()
                        if snap != last:
                            job.progress, job.message = snap
                            last = snap
                        cancel = job.cancel_requested
                    beat = time.monotonic()
                else:
                    with read_scope(self.url) as s:
                        job = job_store.find_job(s, self.ctx.job_id)
                        if job is None:
                            return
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
                    if not self.done.wait(HARD_STOP_S):
                        self._end_process(reason)
                return

    def _end_process(self, reason: str) -> None:
        """The job is inside code that never returns to the interpreter: record its outcome and
        end this worker process (SIGKILL: no cleanup of ours can run inside that call either)."""
        status, fields = _interrupted_fields(reason, self.ctx.time_limit_s)
        fields["message"] += " (its worker process was ended to stop it)"
        fields["peak_rss_bytes"] = peak_rss_bytes()
        try:
            _finish(self.url, self.ctx.job_id, status, fields, 5.0)
        finally:
            os.kill(os.getpid(), signal.SIGKILL)


def _interrupted_fields(reason: str, time_limit_s: float) -> tuple[str, dict]:
    status = "cancelled" if reason == "cancelled" else "failed"
    return status, {"error": None if status == "cancelled" else f"time limit of {time_limit_s:g} s exceeded",
                    "message": "cancelled" if status == "cancelled" else "time limit exceeded"}


def peak_rss_bytes() -> int | None:
    """This process's peak resident memory since :func:`reset_peak_rss` (Linux VmHWM)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def reset_peak_rss() -> None:
    """Start this process's peak resident memory afresh (a worker process runs many jobs)."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass


class _AddressSpace:
    """The job's address-space limit (soft RLIMIT_AS), restored when the job ends; None: no limit."""

    def __init__(self, limit: int | None):
        self.limit, self.previous = limit, None

    def __enter__(self):
        if self.limit:
            import resource

            self.previous = resource.getrlimit(resource.RLIMIT_AS)
            hard = self.previous[1]
            soft = self.limit if hard == resource.RLIM_INFINITY else min(self.limit, hard)
            resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
        return self

    def __exit__(self, *_):
        if self.previous is not None:
            import resource

            resource.setrlimit(resource.RLIMIT_AS, self.previous)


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
            stale_after_s: float = 15.0, memory_bytes: int | None = None, data_dir=None) -> str:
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
    ctx = JobContext(job_id, database_url, dask_address=dask_address, time_limit_s=job.time_limit_s,
                     data_dir=data_dir)
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGUSR2, _raise_interrupt) if main else None
    dog = _Watchdog(database_url, ctx, main)
    dog.start()
    status, fields = "failed", {}
    reset_peak_rss()
    try:
        try:
            params = kind.params.model_validate(json.loads(job.params_json))
            with _AddressSpace(memory_bytes):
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
                row.peak_rss_bytes = peak_rss_bytes()
                row.result_json = json.dumps({**output.summary, **(refs or {})}, default=str)

        _retrying("storing the result", job_id, commit, for_s=stale_after_s)
        return "succeeded"
    except JobInterrupted:
        status, fields = _interrupted_fields(ctx._interrupt or "cancelled", job.time_limit_s)
    except MemoryError:
        fields = {"error": f"out of memory: the job's address space is limited to {memory_bytes or 0:,} bytes "
                           "(MATCHLAB_JOB_MEMORY_BYTES) and its estimate was too low; make its parameters smaller",
                  "traceback": traceback.format_exc(), "message": "failed (memory limit)"}
    except Exception as exc:  # noqa: BLE001 - every failure is recorded on the job
        fields = {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(), "message": "failed"}
    finally:
        if main:
            signal.signal(signal.SIGUSR2, previous or signal.SIG_DFL)
    fields["peak_rss_bytes"] = peak_rss_bytes()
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
