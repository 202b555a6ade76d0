"""One worker pool per data directory: a lock file held by `matchlab worker` for its life, and
a pid file saying who holds it, so that `serve` ends a pool its dead predecessor left behind.

After ``kill -9`` of ``serve`` its pool (its own process group, so that stopping it stops
huey's worker processes too) lives on as an orphan, and the next ``serve`` started a second
pool beside it: two pools on one queue, each sized for the whole machine. Now a worker takes
``workers.lock`` (``flock``: released by the kernel when the last process holding it dies,
huey's forked workers included) and writes ``workers.pid``: its pid and the pid of the
``serve`` that started it. A worker that finds the lock held exits with :data:`LOCKED_EXIT`;
a ``serve`` starting its pool first ends a pool whose ``serve`` is gone.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import signal
import time
from pathlib import Path

log = logging.getLogger(__name__)
LOCKED_EXIT = 3  # the exit code of a worker that found another pool on its data directory
PARENT_ENV = "MATCHLAB_POOL_PARENT"  # the pid of the serve that started a pool


def _paths(data_dir: Path) -> tuple[Path, Path]:
    return Path(data_dir) / "workers.lock", Path(data_dir) / "workers.pid"


def _alive(pid: int | None) -> bool:
    if not pid:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie has exited
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def holder(data_dir: Path) -> dict | None:
    """What ``workers.pid`` says (``{"pid", "parent"}``), or None."""
    try:
        return json.loads(_paths(data_dir)[1].read_text())
    except (OSError, ValueError):
        return None


def claim(data_dir: Path, *, wait_s: float = 10.0):
    """Take the data directory's worker lock for this process's life (waiting up to ``wait_s``
    for a pool being stopped to let go of it). Returns the open lock file, or None when another
    pool holds it."""
    lock_path, pid_path = _paths(data_dir)
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    fh = open(lock_path, "a+")
    deadline = time.monotonic() + wait_s
    while True:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            break
        except BlockingIOError:
            if time.monotonic() >= deadline:
                fh.close()
                return None
            time.sleep(0.2)
    parent = os.environ.get(PARENT_ENV)
    pid_path.write_text(json.dumps({"pid": os.getpid(), "parent": int(parent) if parent and parent.isdigit() else None}))
    return fh


def end_orphan(data_dir: Path) -> int | None:
    """End the pool recorded in ``workers.pid`` if the ``serve`` that started it is gone (its
    whole process group: the consumer and huey's workers). Returns the pid ended, or None."""
    info = holder(data_dir) or {}
    pid, parent = info.get("pid"), info.get("parent")
    if not isinstance(pid, int) or not _alive(pid) or parent is None or _alive(parent):
        return None
    log.warning("ending the orphaned job worker pool %s (its serve %s is gone)", pid, parent)
    for sig, wait in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(pid, sig)
        except (ProcessLookupError, PermissionError):
            break
        deadline = time.monotonic() + wait
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        if not _alive(pid):
            break
    try:
        os.killpg(pid, signal.SIGKILL)  # huey's workers may outlive their parent for a moment
    except (ProcessLookupError, PermissionError):
        pass
    deadline = time.monotonic() + 5.0
    while _group_running(pid) and time.monotonic() < deadline:  # SIGKILL is delivered, not awaited
        time.sleep(0.05)
    return pid


def _group_running(pgid: int) -> bool:
    """Whether a process of group ``pgid`` still runs (zombies waiting to be reaped do not)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False
