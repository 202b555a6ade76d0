"""The embedded worker pool of `matchlab serve`: `matchlab worker` as a child process group."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

from matchlab.settings import Settings


def start_pool(settings: Settings) -> subprocess.Popen | None:
    """Start ``settings.workers`` job workers sharing our database and queue (None if 0)."""
    if settings.workers <= 0:
        return None
    env = dict(os.environ, MATCHLAB_DATA_DIR=str(settings.data_dir.resolve()),
               DATABASE_URL=settings.resolved_database_url)
    # Its own process group, so stopping it also stops huey's worker processes.
    return subprocess.Popen([sys.executable, "-m", "matchlab", "worker", "--workers", str(settings.workers)],
                            env=env, start_new_session=True)


def stop_pool(pool: subprocess.Popen) -> None:
    """SIGTERM the pool's process group, then SIGKILL whatever is left."""
    for sig, wait in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(pool.pid, sig)
        except ProcessLookupError:
            return
        try:
            pool.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            continue
        try:  # huey's workers may outlive their parent for a moment
            os.killpg(pool.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        return
