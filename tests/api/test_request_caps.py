"""Requests cannot make the service do unbounded work (issue 15, case 1 and case 3): ids are
deduplicated and capped, large measurements and long clips become jobs (202) whose stored result
the same request then serves, bodies are bounded, and nothing holds the database while it computes."""

from __future__ import annotations

import sqlite3
import threading
import time

import pytest

from factories import rcg_bytes

AUTH = {"Authorization": "Bearer test-token"}


def _upload(client, frames: int) -> int:
    r = client.post("/api/matches", files={"file": (f"m{frames}.rcg", rcg_bytes(frames=frames, score_at=None), "x")})
    assert r.status_code in (200, 201), r.text
    return r.json()["match"]["id"]


def test_one_id_repeated_5000_times_is_measured_once(client):
    # the issue's GET: a 10 KB URL naming one match 5000 times; ~0.28 s of CPU each and a
    # 524 MB artifact; now the same as naming it once
    mid = _upload(client, 6)
    once = client.get("/api/primitives", params={"match_ids": str(mid), "concept": "PASS"})
    assert once.status_code == 200
    many = client.get("/api/primitives", params={"match_ids": ",".join([str(mid)] * 5000), "concept": "PASS"})
    assert many.status_code == 200, many.text
    assert many.json()["cached"] is True and many.json()["total"] == once.json()["total"]
    assert many.json()["summary"] == once.json()["summary"]


def test_more_ids_than_the_limit_are_422_naming_it(client, settings):
    ids = ",".join(str(i) for i in range(1, settings.max_ids_per_request + 2))
    r = client.get("/api/primitives", params={"match_ids": ids})
    assert r.status_code == 422 and "MATCHLAB_MAX_IDS_PER_REQUEST" in r.json()["detail"]
    assert client.get("/api/primitives", params={"match_ids": "999"}).status_code == 404
    r = client.post("/api/jobs", json={"kind": "abstract", "params": {"match_ids": [1] * 5000}})
    assert r.status_code == 422


def test_a_large_measurement_is_a_job_and_then_served_from_the_store(client, settings, tmp_path):
    ids = [_upload(client, f) for f in (4, 5, 6)]  # over max_sync_matches = 2
    q = {"match_ids": ",".join(map(str, ids)), "concept": "PASS"}
    r = client.get("/api/primitives", params=q)
    assert r.status_code == 202 and r.headers["location"] == f"/api/jobs/{r.json()['job']['id']}"
    assert "MATCHLAB_MAX_SYNC_MATCHES" in r.json()["detail"] and r.json()["job"]["kind"] == "measure"
    again = client.get("/api/primitives", params=q)
    assert again.status_code == 202 and again.json()["job"]["id"] == r.json()["job"]["id"]  # one job, not two
    # run the job here (no worker in this test), as a worker would
    from matchlab.jobs.runner import execute

    assert execute(r.json()["job"]["id"], settings.resolved_database_url) == "succeeded"
    done = client.get("/api/primitives", params=q)
    assert done.status_code == 200 and done.json()["cached"] is True
    csv = client.get("/api/primitives.csv", params=q).text.splitlines()
    assert "match_sha256" in csv[0].split(",") and len(csv) == 1 + done.json()["total"]


def test_a_long_clip_is_a_job_and_then_served_from_the_store(client, settings):
    mid = _upload(client, 12)
    settings_cap = settings.max_sync_export_frames
    short = client.get(f"/api/matches/{mid}/export.gif", params={"start": 0, "stop": 4, "width": 160})
    assert short.status_code == 200 and short.content[:3] == b"GIF"
    wide = {"start": 0, "stop": 12, "width": 1920}  # 12 frames at 1920 px cost 48 at 960 px
    settings.max_sync_export_frames = 40
    try:
        r = client.get(f"/api/matches/{mid}/export.gif", params=wide)
        assert r.status_code == 202 and r.json()["job"]["kind"] == "export-clip", r.text
        from matchlab.jobs.runner import execute

        assert execute(r.json()["job"]["id"], settings.resolved_database_url) == "succeeded"
        served = client.get(f"/api/matches/{mid}/export.gif", params=wide)
        assert served.status_code == 200 and served.content[:3] == b"GIF"
    finally:
        settings.max_sync_export_frames = settings_cap


def test_request_bodies_are_bounded(client, settings):
    big = {"kind": "count", "params": {"pad": "x" * (settings.max_body_bytes + 10)}}
    r = client.post("/api/jobs", json=big)
    assert r.status_code == 413 and "MATCHLAB_MAX_BODY_BYTES" in r.json()["detail"]


def test_reads_take_no_write_lock(client, settings):
    # every request session opened BEGIN IMMEDIATE: one slow request locked out every writer.
    # Now a read holds no lock: while a read transaction is open, another connection writes.
    from matchlab.store.db import read_scope
    from matchlab.store.models import MatchRow

    _upload(client, 3)
    db = settings.resolved_database_url.split("sqlite:///", 1)[1]
    with read_scope(settings.resolved_database_url) as s:
        assert s.query(MatchRow).count() == 1  # the read transaction is open
        other = sqlite3.connect(db, timeout=0.5, isolation_level=None)
        other.execute("BEGIN IMMEDIATE")  # would be "database is locked" behind a write lock
        other.execute("UPDATE matches SET name = 'renamed'")
        other.execute("COMMIT")
        other.close()
        row = s.query(MatchRow).one()
        with pytest.raises(Exception, match="read transaction"):
            row.name = "x"
            s.flush()


def test_a_long_request_does_not_stall_uploads(live, shared_rcg):
    # issue 15, case 3: a 4.5 s primitives call blocked every other database request
    import httpx

    with httpx.Client(timeout=120) as h:
        mid = h.post(live.url + "/api/matches", files={"file": (shared_rcg[0].name, shared_rcg[0].read_bytes())})
        mid = mid.json()["match"]["id"]
        slow = {}

        def measure():
            slow["r"] = httpx.get(live.url + "/api/primitives", params={"match_ids": mid}, timeout=300)

        t = threading.Thread(target=measure)
        t.start()
        time.sleep(0.3)
        stored_while = 0
        for k in range(3):
            r = h.post(live.url + "/api/matches", files={"file": (f"t{k}.rcg", rcg_bytes(frames=3 + k, score_at=None))})
            assert r.status_code == 201, r.text
            stored_while += t.is_alive()
        t.join()
    assert slow["r"].status_code == 200
    assert stored_while >= 1  # uploads were stored while the measurement ran
