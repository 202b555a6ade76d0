from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from matchlab.api.app import create_app
from matchlab.settings import Settings

HERE = Path(__file__).resolve().parent


def job_env(tmp_path: Path, **extra) -> dict:
    env = dict(os.environ)
    env.update({
        "MATCHLAB_DATA_DIR": str(tmp_path / "var"),
        "DATABASE_URL": f"sqlite:///{tmp_path / 'jobs.sqlite'}",
        "MATCHLAB_JOB_MODULES": "jobkinds",
        "MATCHLAB_JOB_STALE_AFTER_S": "2",
        "PYTHONPATH": os.pathsep.join([str(HERE), env.get("PYTHONPATH", "")]),
        "MATCHLAB_TOKEN": "test-token",
    })
    env.update(extra)
    return env


@pytest.fixture()
def env(tmp_path, monkeypatch):
    e = job_env(tmp_path)
    for k in ("MATCHLAB_DATA_DIR", "DATABASE_URL", "MATCHLAB_JOB_MODULES", "MATCHLAB_JOB_STALE_AFTER_S", "MATCHLAB_TOKEN"):
        monkeypatch.setenv(k, e[k])
    monkeypatch.syspath_prepend(str(HERE))
    return e


@pytest.fixture()
def settings(env) -> Settings:
    return Settings()


@pytest.fixture()
def client(settings):
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        yield c


def start_worker(env: dict, workers: int = 1) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-m", "matchlab", "worker", "--workers", str(workers)], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    return p


def stop_worker(p: subprocess.Popen) -> None:
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGTERM)
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


@pytest.fixture()
def worker(env, client):
    # `client` first: its lifespan runs the migrations the worker expects.
    p = start_worker(env)
    yield p
    stop_worker(p)


TERMINAL = ("succeeded", "failed", "cancelled")


def wait_for(client, job_id: int, pred, timeout: float = 30.0) -> dict:
    end = time.monotonic() + timeout
    seen = []
    while time.monotonic() < end:
        d = client.get(f"/api/jobs/{job_id}").json()
        seen.append(d)
        if pred(d):
            return d
        time.sleep(0.1)
    raise AssertionError(f"job {job_id} never reached the condition; last: {seen[-1] if seen else None}")


def run_job(client, kind: str, timeout: float = 180.0, **params) -> dict:
    """Submit a job over the API and wait for it to succeed (its traceback is the failure)."""
    r = client.post("/api/jobs", json={"kind": kind, "params": params})
    assert r.status_code == 201, r.text
    done = wait_for(client, r.json()["id"], lambda d: d["status"] in TERMINAL, timeout=timeout)
    assert done["status"] == "succeeded", done.get("traceback")
    return done
