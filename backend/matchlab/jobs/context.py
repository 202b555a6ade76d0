"""What a running job sees: progress reporting, cancellation and time limits, fan-out."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Sequence
from typing import TypeVar

from matchlab.errors import MatchlabError

T = TypeVar("T")
WALL_FACTOR = 4.0
R = TypeVar("R")


class JobInterrupted(MatchlabError):
    """Raised inside a job when it is cancelled or runs out of time."""

    def __init__(self, reason: str):
        self.reason = reason  # "cancelled" or "time limit"
        super().__init__(reason)


class JobContext:
    """Handed to a kind's ``run``. Thread-safe: the worker's watchdog reads progress from it."""

    def __init__(self, job_id: int, database_url: str, *, dask_address: str = "", time_limit_s: float = 3600.0,
                 data_dir=None):
        self.job_id = job_id
        self.data_dir = data_dir  # where a job keeps files (clips); None: the worker's setting
        self.database_url = database_url
        self.dask_address = dask_address
        self.time_limit_s = time_limit_s
        self.started = time.monotonic()
        self.started_cpu = time.process_time()
        self._lock = threading.Lock()
        self._progress = (0.0, "")
        self._interrupt: str | None = None

    # -- progress -----------------------------------------------------------------------
    def progress(self, fraction: float, message: str = "") -> None:
        """Record progress in [0, 1]; raises :class:`JobInterrupted` if the job must stop."""
        with self._lock:
            self._progress = (min(1.0, max(0.0, float(fraction))), message)
        self.check()

    def snapshot(self) -> tuple[float, str]:
        with self._lock:
            return self._progress

    def check(self) -> None:
        # The limit is on this process's CPU seconds (what the estimate counts: a machine shared
        # with other work runs a job slower by the clock, not by its CPU), and on the clock at
        # WALL_FACTOR times that (a job that waits, on Dask or a live match's pace).
        if self._interrupt is None and (time.process_time() - self.started_cpu > self.time_limit_s
                                        or time.monotonic() - self.started > WALL_FACTOR * self.time_limit_s):
            self._interrupt = "time limit"
        if self._interrupt is not None:
            raise JobInterrupted(self._interrupt)

    def interrupt(self, reason: str) -> None:
        self._interrupt = reason

    # -- data access --------------------------------------------------------------------
    def session(self):
        """A read transaction: a job computes outside any write lock (what it stores goes in
        ``JobOutput.write``, in the short transaction that marks it succeeded)."""
        from matchlab.store.db import read_scope

        return read_scope(self.database_url)

    # -- fan-out ------------------------------------------------------------------------
    def map(self, fn: Callable[[T], R], items: Sequence[T] | Iterable[T], *, label: str = "",
            start: float = 0.0, stop: float = 1.0) -> list[R]:
        """Apply ``fn`` to every item, on Dask when configured, reporting progress in [start, stop]."""
        from matchlab.jobs.fanout import fan_out

        items = list(items)

        def on_done(done: int) -> None:
            self.progress(start + (stop - start) * done / max(len(items), 1), f"{label} {done}/{len(items)}")

        return fan_out(fn, items, address=self.dask_address, on_done=on_done)
