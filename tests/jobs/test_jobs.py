"""Jobs end to end through real worker processes (huey on SQLite), including SIGKILL recovery."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

from conftest import TERMINAL, job_env, start_worker, stop_worker, wait_for

SUM_SQ = lambda n: sum(i * i for i in range(n))  # noqa: E731


def submit(client, kind, **params):
    return client.post("/api/jobs", json={"kind": kind, "params": params})


def test_job_runs_reports_progress_and_stores_result(client, worker):
    r = submit(client, "count", n=30, step_s=0.05)
    assert r.status_code == 201, r.text
    job = r.json()
    assert job["status"] in ("queued", "running")
    mid = wait_for(client, job["id"], lambda d: 0 < d["progress"] < 1 and d["status"] == "running")
    assert mid["message"].endswith("/30")
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL)
    assert done["status"] == "succeeded" and done["progress"] == 1.0
    assert done["result"]["total"] == SUM_SQ(30) and done["result"]["artifact_id"] >= 1
    # identical job: the stored result is reused, nothing is queued
    again = submit(client, "count", n=30, step_s=0.05)
    assert again.status_code == 200 and again.json()["reused"] and again.json()["id"] == job["id"]


def test_sse_stream_ends_with_terminal_state(client, worker):
    job = submit(client, "count", n=8, step_s=0.05).json()
    events = []
    with client.stream("GET", f"/api/jobs/{job['id']}/events") as resp:
        assert resp.headers["content-type"].startswith("text/event-stream")
        for line in resp.iter_lines():
            if line.startswith("data: "):
                events.append(json.loads(line[6:]))
    assert events[-1]["status"] == "succeeded"
    assert len({e["progress"] for e in events}) >= 2


def test_killed_worker_job_is_retried_with_same_result(client, env):
    w = start_worker(env)
    try:
        job = submit(client, "count", n=40, step_s=0.1).json()
        wait_for(client, job["id"], lambda d: d["status"] == "running" and d["progress"] > 0.1)
        with_pid = client.get(f"/api/jobs/{job['id']}").json()
        from matchlab.store.db import session_scope
        from matchlab.store.models import JobRow

        with session_scope(env["DATABASE_URL"]) as s:
            pid = int(s.get(JobRow, job["id"]).worker.rsplit(":", 1)[1])
        assert pid != w.pid  # the job runs in a huey process worker, a child of `matchlab worker`
        os.kill(pid, signal.SIGKILL)
        done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=60)
        assert done["status"] == "succeeded", done
        assert done["attempts"] == 2
        assert done["result"]["total"] == SUM_SQ(40)
        assert with_pid["status"] == "running"
    finally:
        stop_worker(w)


def test_failing_job_shows_error_and_traceback(client, worker):
    job = submit(client, "explode", message="the pitch is flooded").json()
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL)
    assert done["status"] == "failed"
    assert done["error"] == "ValueError: the pitch is flooded"
    assert "Traceback" in done["traceback"] and "_explode" in done["traceback"]
    assert done["result"] is None


def test_cancel_running_job_within_seconds(client, worker):
    job = submit(client, "count", n=500, step_s=0.05).json()
    wait_for(client, job["id"], lambda d: d["status"] == "running" and d["progress"] > 0)
    assert client.delete(f"/api/jobs/{job['id']}").status_code == 200
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=5)
    assert done["status"] == "cancelled" and done["progress"] < 0.5


def test_cancel_job_that_never_reports_progress(client, worker):
    job = submit(client, "spin", seconds=1.5).json()
    # the spin kind has a 2 s time limit; cancel well before it
    wait_for(client, job["id"], lambda d: d["status"] == "running")
    client.delete(f"/api/jobs/{job['id']}")
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=5)
    assert done["status"] == "cancelled"


def test_time_limit(client, worker):
    # 2 s of CPU (on a loaded machine a few times that by the clock, at most 4x)
    job = submit(client, "spin", seconds=120).json()
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=110)
    assert done["status"] == "failed" and "time limit of 2 s exceeded" in done["error"]


def test_cancel_queued_job_without_worker(client):
    job = submit(client, "count", n=3).json()
    assert job["status"] == "queued"
    d = client.delete(f"/api/jobs/{job['id']}").json()
    assert d["status"] == "cancelled"


def test_validation_errors_are_422(client):
    r = submit(client, "no-such-kind")
    assert r.status_code == 422 and "unknown job kind 'no-such-kind'" in r.json()["detail"]
    r = submit(client, "count", n=-1)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "params", "n"]
    kinds = {k["name"]: k for k in client.get("/api/jobs/kinds").json()}
    assert {"count", "analyse-match"} <= set(kinds)
    assert "n" in kinds["count"]["params_schema"]["properties"]


def test_dask_fan_out_matches_local(tmp_path, monkeypatch):
    from distributed import LocalCluster

    from jobkinds import _square_sum
    from matchlab.jobs.fanout import fan_out

    pieces = [(0, 100), (100, 250), (250, 400), (400, 1000)]
    local = fan_out(_square_sum, pieces)
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([os.path.dirname(__file__), os.environ.get("PYTHONPATH", "")]))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        done = []
        remote = fan_out(_square_sum, pieces, address=cluster.scheduler_address, on_done=done.append)
        assert remote == local and sum(local) == SUM_SQ(1000) and done[-1] == 4
        # and a whole job whose worker is pointed at the cluster
        env = job_env(tmp_path, MATCHLAB_DASK_ADDRESS=cluster.scheduler_address)
        from fastapi.testclient import TestClient

        from matchlab.api.app import create_app
        from matchlab.settings import Settings

        for k in ("MATCHLAB_DATA_DIR", "DATABASE_URL", "MATCHLAB_JOB_MODULES", "MATCHLAB_DASK_ADDRESS"):
            monkeypatch.setenv(k, env[k])
        with TestClient(create_app(Settings()), base_url="http://127.0.0.1") as c:
            w = start_worker(env)
            try:
                job = c.post("/api/jobs", json={"kind": "count", "params": {"n": 1000, "pieces": 4}}).json()
                d = wait_for(c, job["id"], lambda d: d["status"] in TERMINAL, timeout=60)
            finally:
                stop_worker(w)
        assert d["status"] == "succeeded" and d["result"]["total"] == SUM_SQ(1000)


def test_cli_run_wait(env):
    p = subprocess.run([sys.executable, "-m", "matchlab", "jobs", "run", "count", "-p", "n=5", "-p", "step_s=0",
                        "--local", "--json"], capture_output=True, text=True, env=env, timeout=60)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["status"] == "succeeded" and d["result"]["total"] == SUM_SQ(5)
    p = subprocess.run([sys.executable, "-m", "matchlab", "jobs", "list", "--json"], capture_output=True, text=True,
                       env=env, timeout=60)
    assert json.loads(p.stdout)[0]["id"] == d["id"]
    bad = subprocess.run([sys.executable, "-m", "matchlab", "jobs", "run", "count", "-p", "n=oops"],
                         capture_output=True, text=True, env=env, timeout=60)
    assert bad.returncode == 2 and "n:" in bad.stderr


def test_analyse_match_job_stores_what_the_match_page_reads(client, worker, shared_rcg, rcg_facts):
    path = shared_rcg[0]
    up = client.post("/api/matches", files={"file": (path.name, path.read_bytes(), "application/gzip")}).json()
    mid = up["match"]["id"]
    job = submit(client, "analyse-match", match_id=mid).json()
    done = wait_for(client, job["id"], lambda d: d["status"] in TERMINAL, timeout=120)
    assert done["status"] == "succeeded", done.get("traceback")
    goals = [t["goals"] for t in done["result"]["teams"]]
    assert tuple(goals) == rcg_facts[path.name]["score"]
    assert set(done["result"]["artifacts"]) == {"spatial-report", "events", "timeline", "pitch-maps"}
    space = client.get(f"/api/matches/{mid}/space").json()
    assert space["cached"] is True
    assert space["report"]["team_area_mean_pct"] == done["result"]["spatial_report"]["team_area_mean_pct"]
    events = client.get(f"/api/matches/{mid}/events").json()
    assert events["cached"] is True and [t["goals"] for t in events["teams"]] == goals
