"""The embedded worker pool of `matchlab serve`: `matchlab worker` as a child process group,
restarted when it dies.

huey's consumer restarts its own worker processes when one dies; nothing restarted the consumer
itself (issue 15, case 5: kill -9 of the worker parent left `serve` without workers). A
supervisor thread now watches it: when it exits unbidden, whatever is left of its process group
(huey workers orphaned mid-job) is killed, so no job runs twice at once, and a new pool is
started; the jobs those workers held stop beating and the reaper queues them again. A pool that
keeps dying right after starting is restarted less and less often (up to once a minute).
"""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import threading
import time

from matchlab.jobs.lock import LOCKED_EXIT, PARENT_ENV, end_orphan, holder
from matchlab.settings import Settings

log = logging.getLogger(__name__)
SUPERVISE_S = 1.0
MAX_BACKOFF_S = 60.0


def _killpg(pid: int, sig: int) -> None:
    try:
        os.killpg(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


class WorkerPool:
    """``settings.workers`` job workers in their own process group, kept running."""

    def __init__(self, settings: Settings):
        self.settings = settings
        self.restarts = 0
        self.proc: subprocess.Popen | None = None
        self._started = 0.0
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._supervise, daemon=True, name="worker-pool-supervisor")

    @property
    def pid(self) -> int | None:
        return None if self.proc is None else self.proc.pid

    def _spawn(self) -> None:
        s = self.settings
        env = dict(os.environ, MATCHLAB_DATA_DIR=str(s.data_dir.resolve()), DATABASE_URL=s.resolved_database_url)
        env[PARENT_ENV] = str(os.getpid())  # workers.pid names us: a later serve ends the pool if we are gone
        # Its own process group, so stopping it also stops huey's worker processes.
        self.proc = subprocess.Popen([sys.executable, "-m", "matchlab", "worker", "--workers", str(s.workers)],
                                     env=env, start_new_session=True)
        self._started = time.monotonic()

    def start(self) -> "WorkerPool":
        self.settings.ensure_dirs()
        end_orphan(self.settings.data_dir)  # left by a serve killed with -9 (jobs/lock.py)
        self._spawn()
        self._thread.start()
        return self

    def _supervise(self) -> None:
        quick_deaths = 0
        while not self._stop.wait(SUPERVISE_S):
            with self._lock:
                if self._stop.is_set() or self.proc is None or self.proc.poll() is None:
                    continue
                code, old = self.proc.returncode, self.proc.pid
            _killpg(old, signal.SIGKILL)  # its orphaned huey workers
            if code == LOCKED_EXIT:
                log.error("job worker pool not started: another pool serves %s (%s)", self.settings.data_dir,
                          holder(self.settings.data_dir))
                return
            quick_deaths = quick_deaths + 1 if time.monotonic() - self._started < 10 else 0
            delay = min(MAX_BACKOFF_S, 2.0 ** quick_deaths - 1)
            log.error("job worker pool (pid %s) exited with %s; starting a new one in %.0f s", old, code, delay)
            if self._stop.wait(delay):
                return
            with self._lock:
                if self._stop.is_set():
                    return
                self._spawn()
                self.restarts += 1

    def stop(self) -> None:
        """SIGTERM the pool's process group, then SIGKILL whatever is left."""
        self._stop.set()
        with self._lock:
            proc = self.proc
        if proc is None:
            return
        for sig, wait in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
            _killpg(proc.pid, sig)
            try:
                proc.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                continue
            break
        _killpg(proc.pid, signal.SIGKILL)  # huey's workers may outlive their parent for a moment


def start_pool(settings: Settings) -> WorkerPool | None:
    """Start ``settings.workers`` job workers sharing our database and queue (None if 0)."""
    if settings.workers <= 0:
        return None
    return WorkerPool(settings).start()


def stop_pool(pool: WorkerPool) -> None:
    pool.stop()
