"""Every job has a bounded cost (issue 27): a cost per kind checked before the job is accepted
(a 422 naming the parameter, the estimate and the setting that raises the cap), parameters that
used to pass and fail later refused up front, a quota per client with the owner's jobs first,
cancels that stop inside C code and are never queued again, workers under a memory limit, and
one worker pool per data directory."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from datetime import datetime, timedelta, timezone

import pytest

from conftest import TERMINAL, job_env, start_worker, stop_worker, wait_for
from matchlab.jobs import service
from matchlab.jobs.kinds import BASE_MEMORY_BYTES, get_kind, load_kinds
from matchlab.store.db import read_scope, session_scope
from matchlab.store.models import JobRow

AUTH = {"Authorization": "Bearer test-token"}


def _refusal(r) -> dict:
    assert r.status_code == 422, r.text
    return r.json()["detail"][0]


# -- the cost model, before the job is accepted -----------------------------------------------------

def test_an_stpg_game_over_the_memory_cap_is_refused_naming_width_estimate_and_setting(client):
    # issue 27: 200 x 200, 20 a side, 2000 ticks was accepted and grew to 16.7 GB
    r = client.post("/api/jobs", json={"kind": "stpg-game",
                                       "params": {"width": 200, "height": 200, "players": 20, "ticks": 2000}})
    e = _refusal(r)
    assert e["loc"] == ["body", "params", "width"] and e["type"] == "job_cost"
    assert "MATCHLAB_JOB_MEMORY_BYTES" in e["msg"] and "200 x 200 cells, 20 a side, 2000 ticks" in e["msg"]
    # 2 C^2 bytes of distance table alone, C = 40 000 cells
    assert e["estimate"]["memory_bytes"] >= 2 * 40_000 ** 2 + BASE_MEMORY_BYTES
    assert client.get("/api/jobs").json() == []  # nothing queued


def test_the_same_tournament_is_refused_and_a_small_one_accepted(client):
    big = client.post("/api/jobs", json={"kind": "stpg-tournament",
                                         "params": {"width": 200, "height": 200, "players": 20, "ticks": 2000}})
    assert "MATCHLAB_JOB_MEMORY_BYTES" in _refusal(big)["msg"]
    small = client.post("/api/jobs", json={"kind": "stpg-tournament", "params": {"games": 1}})
    assert small.status_code == 201, small.text
    est = small.json()["estimate"]
    assert est["memory_bytes"] < 4 << 30 and est["seconds"] > 0


def test_a_sim_tournament_over_the_time_cap_is_refused_naming_the_setting(client):
    # issue 27: 8 teams, 20 games, 60 minutes: 1 120 one-hour matches for one worker
    teams = ["role", "random", "stationary", "role", "random", "stationary", "role", "random"]
    e = _refusal(client.post("/api/jobs", json={"kind": "sim-tournament",
                                                "params": {"teams": teams, "games": 20, "minutes": 25}}))
    assert "MATCHLAB_JOB_MAX_SECONDS" in e["msg"] and "1120 matches" in e["msg"]
    assert e["loc"] == ["body", "params", "minutes"]


@pytest.mark.parametrize("kind", ["sim-match", "sim-tournament", "control-match"])
def test_a_match_longer_than_the_frame_limit_is_refused_up_front(client, settings, kind):
    # issue 27: sim-match over ~14 minutes ran to 95 % and then failed on MATCHLAB_MAX_FRAMES
    e = _refusal(client.post("/api/jobs", json={"kind": kind, "params": {"minutes": 60}}))
    assert e["loc"] == ["body", "params", "minutes"]
    assert f"MATCHLAB_MAX_FRAMES={settings.max_frames}" in e["msg"] and "at most 26.7 minutes" in e["msg"]
    assert client.post("/api/jobs", json={"kind": kind, "params": {"minutes": 26.5}}).status_code == 201


@pytest.mark.parametrize("kind, params, field", [
    ("voronoi-rounds", {"strategies": ["Nope", "Mix"]}, "strategies"),
    ("export-clip", {"match_id": 1, "stop": 10, "overlays": "<script>"}, "overlays"),
    ("export-clip", {"match_id": 1, "stop": 10, "speed": 1e-300}, "speed"),
    ("export-clip", {"match_id": 1, "stop": 10 ** 9}, "match_id"),  # no match 1 in this store
    ("control-match", {"strategy": "stored:" + "9" * 30}, "strategy"),
    ("control-match", {"strategy": "stored:12345"}, "strategy"),
    ("stpg-game", {"seed": -1}, "seed"),
    ("sim-match", {"seed": -1}, "seed"),
    ("stpg-game", {"condition": "iii", "cells": 10 ** 18}, "cells"),
    ("stpg-game", {"condition": "v", "cells": 10, "hold": 10 ** 18}, "hold"),
    ("measure", {"match_ids": [424242]}, "match_ids"),
    ("learn", {"start": "stored:12345"}, "start"),
])
def test_parameters_that_used_to_fail_later_are_refused_now(client, kind, params, field):
    e = _refusal(client.post("/api/jobs", json={"kind": kind, "params": params}))
    assert field in e["loc"] or field in json.dumps(e), e
    assert client.get("/api/jobs").json() == []


def test_a_learn_run_over_the_time_cap_is_refused_and_a_small_one_accepted(client):
    # 20 generations x 20 matches of 10 minutes: ~400 ten-minute matches for one worker
    e = _refusal(client.post("/api/jobs", json={"kind": "learn", "params": {
        "generations": 20, "matches": 20, "minutes": 10}}))
    assert "MATCHLAB_JOB_" in e["msg"] and "404 matches" in e["msg"], e
    small = {"generations": 1, "matches": 2, "minutes": 0.3, "held_out_seeds": [9101]}
    assert client.post("/api/jobs", json={"kind": "learn", "params": small}).status_code == 201


def test_every_kind_has_a_cost_and_its_time_limit_follows_it(settings):
    load_kinds()
    costed = [k.name for k in (get_kind(n) for n in ("abstract", "analyse-match", "control-match", "export-clip",
                                                       "measure", "multilevel", "sim-match", "sim-tournament",
                                                       "stpg-game", "stpg-tournament", "voronoi-rounds",
                                                       "voronoi-series", "control-tournament", "learn"))
              if k.cost is not None]
    assert len(costed) == 14
    kind = get_kind("stpg-tournament")
    small = kind.estimate(kind.params(games=1), None, settings)
    large = kind.estimate(kind.params(games=100), None, settings)
    assert large.seconds > 50 * small.seconds
    assert kind.limit_for(small) == 60.0 + 4 * small.seconds or kind.limit_for(small) == 60.0
    assert kind.limit_for(large) == pytest.approx(min(kind.time_limit_s, 60.0 + 4 * large.seconds))


# -- the fair queue -----------------------------------------------------------------------------------

def test_an_anonymous_client_has_a_small_quota_and_the_owner_its_own(client, settings):
    # issue 27: 200 jobs queued by a stranger in 3.8 s
    n = settings.job_quota_anonymous
    for i in range(n):
        assert client.post("/api/jobs", json={"kind": "count", "params": {"n": i + 1}}).status_code == 201
    over = client.post("/api/jobs", json={"kind": "count", "params": {"n": 99}})
    assert over.status_code == 429 and "MATCHLAB_JOB_QUOTA_ANONYMOUS" in over.json()["detail"]
    mine = client.post("/api/jobs", json={"kind": "count", "params": {"n": 99}}, headers=AUTH)
    assert mine.status_code == 201
    with read_scope(settings.resolved_database_url) as s:
        rows = {j.id: (j.client, j.priority) for j in s.query(JobRow)}
    assert rows[mine.json()["id"]] == ("owner", service.OWNER_PRIORITY)
    assert {c for c, _ in rows.values()} == {"owner", "anon:testclient"}


def test_the_owners_job_runs_before_jobs_queued_earlier_by_others(client, env, settings):
    anon = [client.post("/api/jobs", json={"kind": "count", "params": {"n": 3 + i, "step_s": 0.05}}).json()
            for i in range(3)]
    owner = client.post("/api/jobs", json={"kind": "count", "params": {"n": 2, "step_s": 0}}, headers=AUTH).json()
    w = start_worker(env)  # one process: jobs are taken one at a time
    try:
        for j in anon + [owner]:
            wait_for(client, j["id"], lambda d: d["status"] in TERMINAL, timeout=120)
    finally:
        stop_worker(w)
    with read_scope(settings.resolved_database_url) as s:
        started = {j.id: j.started_at for j in s.query(JobRow)}
    assert started[owner["id"]] < min(started[j["id"]] for j in anon)


# -- cancel ---------------------------------------------------------------------------------------------

def _worker_pids(pgid: int) -> set[int]:
    from test_job_recovery import _running_in_group

    return set(_running_in_group(pgid)) - {pgid}


def test_cancel_stops_a_job_inside_c_code_by_ending_its_worker_process(client, worker):
    job = client.post("/api/jobs", json={"kind": "stuck", "params": {"seconds": 120}}).json()
    d = wait_for(client, job["id"], lambda d: d["status"] == "running" and d["progress"] > 0, timeout=60)
    pid = int(d["worker"].rsplit(":", 1)[1])
    asked = time.monotonic()
    client.delete(f"/api/jobs/{job['id']}")
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=30)
    took = time.monotonic() - asked
    assert done["status"] == "cancelled" and "worker process was ended" in done["message"]
    assert took < 30  # (the benchmark measures it: benchmarks/job_caps.py)
    end = time.monotonic() + 30
    while pid in _worker_pids(worker.pid) and time.monotonic() < end:
        time.sleep(0.1)
    assert pid not in _worker_pids(worker.pid)
    # huey's consumer started another worker process, which takes the next job
    later = client.post("/api/jobs", json={"kind": "count", "params": {"n": 2, "step_s": 0}}).json()
    assert wait_for(client, later["id"], lambda d: d["status"] in TERMINAL, timeout=60)["status"] == "succeeded"
    assert client.get(f"/api/jobs/{job['id']}").json()["status"] == "cancelled"


def test_a_cancelled_job_whose_worker_died_is_not_queued_again(client, settings):
    # issue 27: the OOM killer ended a cancelled job's worker and the reaper queued the job again
    job = client.post("/api/jobs", json={"kind": "count", "params": {"n": 5}}).json()
    stale = datetime.now(timezone.utc) - timedelta(seconds=10 * settings.job_stale_after_s)
    with session_scope(settings.resolved_database_url) as s:
        row = s.get(JobRow, job["id"])
        row.status, row.cancel_requested, row.heartbeat_at, row.worker, row.attempts = \
            "running", True, stale, "host:1", 1
    assert service.reap_stale(settings) == []
    d = client.get(f"/api/jobs/{job['id']}").json()
    assert d["status"] == "cancelled" and "lost while it stopped" in d["message"]


# -- the memory limit ---------------------------------------------------------------------------------

def test_a_job_over_the_memory_limit_fails_with_the_setting_named(tmp_path, client):
    env = job_env(tmp_path, MATCHLAB_JOB_MEMORY_BYTES=str(1536 << 20))
    w = start_worker(env)
    try:
        job = client.post("/api/jobs", json={"kind": "hog", "params": {"bytes": 3 << 30}}).json()
        d = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=60)
    finally:
        stop_worker(w)
    assert d["status"] == "failed" and "MATCHLAB_JOB_MEMORY_BYTES" in d["error"]
    assert d["peak_rss_bytes"] is not None and d["peak_rss_bytes"] < 1536 << 20


# -- one pool per data directory -----------------------------------------------------------------------

def test_a_second_worker_on_the_same_data_directory_refuses_to_start(client, env, worker):
    from matchlab.jobs.lock import LOCKED_EXIT

    end = time.monotonic() + 60
    while not (env_holder := _holder(env)) and time.monotonic() < end:
        time.sleep(0.1)
    assert env_holder["pid"] == worker.pid
    second = subprocess.run([sys.executable, "-m", "matchlab", "worker", "--workers", "1"], env=env,
                            capture_output=True, text=True, timeout=120)
    assert second.returncode == LOCKED_EXIT and "one pool per data directory" in second.stderr


def _holder(env: dict) -> dict | None:
    from pathlib import Path

    from matchlab.jobs.lock import holder

    return holder(Path(env["MATCHLAB_DATA_DIR"]))


SERVE_LIKE = """
import os, sys, time
from matchlab.jobs.pool import WorkerPool
from matchlab.settings import Settings
s = Settings(); s.workers = 1
pool = WorkerPool(s).start()
print(pool.pid, flush=True)
time.sleep(600)
"""


def test_a_pool_left_by_a_killed_serve_is_ended_when_the_next_starts(client, env, settings, monkeypatch):
    from test_job_recovery import _running_in_group

    from matchlab.jobs.pool import WorkerPool

    parent = subprocess.Popen([sys.executable, "-c", SERVE_LIKE], env=env, stdout=subprocess.PIPE, text=True)
    orphan = int(parent.stdout.readline())
    end = time.monotonic() + 60
    while (_holder(env) or {}).get("pid") != orphan and time.monotonic() < end:
        time.sleep(0.1)
    assert _holder(env)["parent"] == parent.pid
    parent.kill()  # kill -9 of serve: its pool lives on
    parent.wait()
    assert _running_in_group(orphan)
    monkeypatch.setenv("PYTHONPATH", env["PYTHONPATH"])
    settings.workers = 1
    pool = WorkerPool(settings).start()
    try:
        assert _running_in_group(orphan) == []
        end = time.monotonic() + 60
        while (_holder(env) or {}).get("pid") != pool.pid and time.monotonic() < end:
            time.sleep(0.1)
        assert _holder(env)["pid"] == pool.pid
        job = client.post("/api/jobs", json={"kind": "count", "params": {"n": 2, "step_s": 0}}).json()
        assert wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=60)["status"] == "succeeded"
    finally:
        pool.stop()
        for pid in _running_in_group(orphan):
            os.kill(pid, signal.SIGKILL)
