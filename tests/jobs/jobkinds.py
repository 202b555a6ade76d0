"""Job kinds used only by the tests (registered through MATCHLAB_JOB_MODULES=jobkinds).

``count`` is a deterministic, slow-enough job: it sums squares of 0..n-1 in steps, sleeping
between them, and stores the sum as an artifact when it finishes. ``explode`` raises.
"""

from __future__ import annotations

import time

from pydantic import BaseModel, Field

from matchlab.jobs.kinds import JobKind, JobOutput, register
from matchlab.store import artifacts as artifact_store


class CountParams(BaseModel):
    n: int = Field(ge=1, le=10_000)
    step_s: float = Field(default=0.05, ge=0, le=5)
    pieces: int = Field(default=0, ge=0, description="fan the sum out in this many pieces (ctx.map)")


def _square_sum(bounds: tuple[int, int]) -> int:
    return sum(i * i for i in range(*bounds))


def _count(ctx, p: CountParams) -> JobOutput:
    if p.pieces:
        edges = [p.n * k // p.pieces for k in range(p.pieces + 1)]
        total = sum(ctx.map(_square_sum, list(zip(edges[:-1], edges[1:])), label="pieces"))
    else:
        total = 0
        for i in range(p.n):
            total += i * i
            time.sleep(p.step_s)
            ctx.progress((i + 1) / p.n, f"{i + 1}/{p.n}")

    def write(session) -> dict:
        row = artifact_store.put_artifact(session, "test-count", f"n={p.n}", payload={"total": total})
        return {"artifact_id": row.id}

    return JobOutput(summary={"total": total}, write=write)


class ExplodeParams(BaseModel):
    message: str = "boom"


def _explode(ctx, p: ExplodeParams) -> JobOutput:
    ctx.progress(0.5, "about to fail")
    raise ValueError(p.message)


class SpinParams(BaseModel):
    seconds: float = 60.0


def _spin(ctx, p: SpinParams) -> JobOutput:
    # Never reports progress: only the watchdog's signal can stop it.
    end = time.monotonic() + p.seconds
    x = 0
    while time.monotonic() < end:
        x += 1
    return JobOutput(summary={"x": x})


register(JobKind(name="count", params=CountParams, run=_count, description="test: slow sum of squares",
                 inputs=lambda s, p: [], time_limit_s=120))
register(JobKind(name="explode", params=ExplodeParams, run=_explode, description="test: always fails"))
register(JobKind(name="spin", params=SpinParams, run=_spin, description="test: busy loop, no progress calls",
                 time_limit_s=2.0))


class StallParams(BaseModel):
    marker: str = Field(description="file created once the result is written but not committed")
    stall_s: float = Field(default=60.0, ge=0, le=120)


def _stall_in_commit(ctx, p: StallParams) -> JobOutput:
    """Writes its result, then (on its first attempt) waits inside the committing transaction:
    the test kills the worker there (kill -9 during the commit)."""
    from pathlib import Path

    from matchlab.store import jobs as job_store

    def write(session) -> dict:
        row = artifact_store.put_artifact(session, "test-stall", f"job={ctx.job_id}", payload={"written": True})
        session.flush()
        if job_store.get_job(session, ctx.job_id).attempts == 1:
            Path(p.marker).write_text(str(ctx.job_id))
            time.sleep(p.stall_s)
        return {"artifact_id": row.id}

    return JobOutput(summary={"stalled": True}, write=write)


register(JobKind(name="stall-commit", params=StallParams, run=_stall_in_commit,
                 description="test: stalls inside its commit on the first attempt", time_limit_s=120))


class StuckParams(BaseModel):
    seconds: int = Field(default=60, ge=1, le=600)


def _stuck(ctx, p: StuckParams) -> JobOutput:
    """Inside one C call that never returns to the interpreter (libc sleep with the stop signal
    masked, as a native library that masks signals would be): only ending the process stops it."""
    import ctypes
    import signal

    ctx.progress(0.1, "inside C")
    signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGUSR2])
    try:
        ctypes.CDLL(None).sleep(p.seconds)
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGUSR2])
    return JobOutput(summary={"slept": p.seconds})


class HogParams(BaseModel):
    bytes: int = Field(ge=1)


def _hog(ctx, p: HogParams) -> JobOutput:
    """Allocates and touches ``bytes`` at once (a job whose estimate was too low)."""
    import numpy as np

    a = np.ones(p.bytes, dtype=np.uint8)
    return JobOutput(summary={"sum": int(a[:: 1 << 20].sum())})


register(JobKind(name="stuck", params=StuckParams, run=_stuck, description="test: blocked inside one C call"))
register(JobKind(name="hog", params=HogParams, run=_hog, description="test: allocates more than estimated"))
