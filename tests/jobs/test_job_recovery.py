"""Jobs are never lost (issue 15, case 5): a claim that hits the database lock leaves the job
claimable, a queued job whose message is gone is queued again, dead results are never reused,
and workers killed with -9 (during the commit, or their parent) are replaced and their jobs rerun
to exactly one stored result."""

from __future__ import annotations

import os
import signal
import sqlite3
import time
from pathlib import Path

from conftest import TERMINAL, job_env, start_worker, stop_worker, wait_for
from matchlab.jobs import service
from matchlab.jobs.pool import WorkerPool
from matchlab.settings import Settings
from matchlab.store.db import read_scope, session_scope
from matchlab.store.models import ArtifactRow, JobRow


def _db_path(settings: Settings) -> str:
    return settings.resolved_database_url.split("sqlite:///", 1)[1]


def _artifacts(settings: Settings, kind: str) -> list[ArtifactRow]:
    from sqlalchemy import select

    with read_scope(settings.resolved_database_url) as s:
        return list(s.scalars(select(ArtifactRow).where(ArtifactRow.kind == kind)))


def _running_in_group(pgid: int) -> list[int]:
    """Processes of process group ``pgid`` that still run (zombies waiting to be reaped do not)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(stat.parent.name))
    return out


def test_a_claim_that_hits_the_lock_leaves_the_job_claimable(tmp_path, client, settings):
    # The worker's claim waits 0.5 s for the lock, tries again for 2 s, then gives up; the job
    # stays queued with no message, and the reaper queues it again once the lock is free.
    env = job_env(tmp_path, MATCHLAB_DB_BUSY_TIMEOUT_S="0.5")
    job = client.post("/api/jobs", json={"kind": "count", "params": {"n": 3, "step_s": 0}}).json()
    db = sqlite3.connect(_db_path(settings), isolation_level=None, timeout=30)
    db.execute("BEGIN IMMEDIATE")  # another writer holds the lock
    worker = start_worker(env)
    try:
        time.sleep(4)  # the claim has failed (0.5 s busy timeout) and given up (after 2 s) by now
        assert client.get(f"/api/jobs/{job['id']}").json()["status"] == "queued"
        db.execute("COMMIT")
        done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=60)
        assert done["status"] == "succeeded" and done["result"]["total"] == 0 + 1 + 4
    finally:
        db.close()
        stop_worker(worker)


def test_lost_messages_are_queued_again_and_dead_results_are_not_reused(client, worker, settings):
    # a job row whose queue message never went out (or was consumed by a failed claim)
    with session_scope(settings.resolved_database_url) as s:
        orphan, reused = service.submit(s, settings, "count", {"n": 4, "step_s": 0})
        orphan_id = orphan.id
    assert not reused
    done = wait_for(client, orphan_id, lambda d: d["status"] in TERMINAL, timeout=60)
    assert done["status"] == "succeeded" and done["message"] == "done"

    again = client.post("/api/jobs", json={"kind": "count", "params": {"n": 4, "step_s": 0}})
    assert again.status_code == 200 and again.json()["id"] == orphan_id  # alive: reused
    with session_scope(settings.resolved_database_url) as s:  # its stored result goes away
        s.delete(s.get(ArtifactRow, done["result"]["artifact_id"]))
    fresh = client.post("/api/jobs", json={"kind": "count", "params": {"n": 4, "step_s": 0}})
    assert fresh.status_code == 201 and fresh.json()["id"] != orphan_id  # dead: run again
    rerun = wait_for(client, fresh.json()["id"], lambda d: d["status"] in TERMINAL, timeout=60)
    assert rerun["status"] == "succeeded" and len(_artifacts(settings, "test-count")) == 1


def test_kill_9_of_a_worker_during_the_commit_leaves_one_result(tmp_path, client, env, settings):
    marker = tmp_path / "in-commit"
    worker = start_worker(env)
    try:
        job = client.post("/api/jobs", json={"kind": "stall-commit", "params": {"marker": str(marker)}}).json()
        deadline = time.monotonic() + 60
        while not marker.exists():
            assert time.monotonic() < deadline, "the job never reached its commit"
            time.sleep(0.1)
        with read_scope(settings.resolved_database_url) as s:
            pid = int(s.get(JobRow, job["id"]).worker.rsplit(":", 1)[1])  # "host:pid" of the huey worker
        assert _artifacts(settings, "test-stall") == []  # written, not committed
        os.kill(pid, signal.SIGKILL)
        done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=90)
        assert done["status"] == "succeeded" and done["attempts"] == 2
        assert len(_artifacts(settings, "test-stall")) == 1
        db = sqlite3.connect(_db_path(settings))
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        db.close()
    finally:
        stop_worker(worker)


def test_kill_9_of_the_worker_parent_restarts_the_pool(client, settings, env, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", env["PYTHONPATH"])  # the pool's workers import the test kinds
    settings.workers = 1
    pool = WorkerPool(settings).start()
    try:
        job = client.post("/api/jobs", json={"kind": "count", "params": {"n": 30, "step_s": 0.1}}).json()
        wait_for(client, job["id"], lambda d: d["status"] == "running", timeout=60)
        old = pool.pid
        os.kill(old, signal.SIGKILL)
        deadline = time.monotonic() + 60
        while pool.restarts < 1:
            assert time.monotonic() < deadline, "the pool was not restarted"
            time.sleep(0.2)
        assert pool.pid != old
        assert _running_in_group(old) == []  # nothing of the old pool runs the job a second time
        done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=90)
        assert done["status"] == "succeeded" and done["attempts"] == 2
        later = client.post("/api/jobs", json={"kind": "count", "params": {"n": 2, "step_s": 0}}).json()
        assert wait_for(client, later["id"], lambda d: d["status"] in TERMINAL, timeout=60)["status"] == "succeeded"
    finally:
        pool.stop()
