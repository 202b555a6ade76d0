"""The queue: huey, on a SQLite file by default (no server to run) or Redis for many machines.

Why huey: it is small, has a SQLite backend (so one machine needs nothing but the data
directory), process workers with health checks (a killed worker process is replaced), and a
Redis backend when workers on several machines share one PostgreSQL database. Job *records*
live in the app database either way; the queue only carries job ids.
"""

from __future__ import annotations

from functools import lru_cache

from huey import Huey, RedisHuey, SqliteHuey

from matchlab.settings import Settings


@lru_cache(maxsize=4)
def _make(queue_url: str, sqlite_path: str):
    if queue_url.startswith("redis://") or queue_url.startswith("rediss://"):
        h: Huey = RedisHuey("matchlab", url=queue_url)
    else:
        h = SqliteHuey("matchlab", filename=sqlite_path)
    # Retries after lost workers are ours (the reaper re-enqueues stale jobs), not huey's.
    return h, h.task(retries=0)(_run_job)


def _queue(settings: Settings):
    settings.ensure_dirs()
    return _make(settings.queue_url, str((settings.data_dir / "queue.sqlite").resolve()))


def get_huey(settings: Settings) -> Huey:
    return _queue(settings)[0]


def _run_job(job_id: int, database_url: str, dask_address: str, job_modules: str, stale_after_s: float) -> str:
    from matchlab.jobs.runner import execute
    from matchlab.settings import get_settings

    # The memory limit and the data directory are the worker's own (its machine), not the submitter's.
    mine = get_settings()
    return execute(job_id, database_url, dask_address=dask_address, job_modules=job_modules,
                   stale_after_s=stale_after_s, memory_bytes=mine.job_memory_bytes, data_dir=mine.data_dir)


def enqueue(settings: Settings, job_id: int, *, priority: int = 0) -> None:
    """Queue job ``job_id``; a higher ``priority`` is taken first (the owner's jobs, where the
    queue's storage orders by priority: huey's SQLite storage does, its plain Redis one not)."""
    huey, run_job = _queue(settings)
    run_job(job_id, settings.resolved_database_url, settings.dask_address, settings.job_modules,
            settings.job_stale_after_s, priority=priority if priority and huey.storage.priority else None)


def pending_job_ids(settings: Settings) -> set[int]:
    """Ids of the jobs whose message waits on the queue (the reaper's check for lost ones)."""
    ids = set()
    for task in get_huey(settings).pending():
        if task.args and isinstance(task.args[0], int):
            ids.add(task.args[0])
    return ids


def run_consumer(settings: Settings, workers: int) -> None:
    """Block running ``workers`` process workers (what ``matchlab worker`` does)."""
    consumer = get_huey(settings).create_consumer(workers=max(1, workers), worker_type="process",
                                                 check_worker_health=True, health_check_interval=2,
                                                 initial_delay=0.05, max_delay=0.5, periodic=False)
    consumer.run()
