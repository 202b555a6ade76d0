"""Requests cannot make the service do unbounded work (issue 15, cases 1 and 3; issue 27): ids
are deduplicated and capped, measurements and clips are made by a POST (a job, 202) and served
by a GET, which never starts work; bodies are bounded, and nothing holds the database while it
computes."""

from __future__ import annotations

import sqlite3

import pytest

from factories import rcg_bytes

AUTH = {"Authorization": "Bearer test-token"}


def _upload(client, frames: int) -> int:
    r = client.post("/api/matches", files={"file": (f"m{frames}.rcg", rcg_bytes(frames=frames, score_at=None), "x")})
    assert r.status_code in (200, 201), r.text
    return r.json()["match"]["id"]


def _run_here(settings, job_id: int) -> None:
    """Run a queued job in this process, as a worker would (no worker in these tests)."""
    from matchlab.jobs.runner import execute

    assert execute(job_id, settings.resolved_database_url, data_dir=settings.data_dir) == "succeeded"


def _measured(client, settings, ids: list[int], concept: str = "PASS") -> None:
    r = client.post("/api/primitives", json={"match_ids": ids, "concept": concept})
    if r.status_code == 202:
        _run_here(settings, r.json()["job"]["id"])
    else:
        assert r.status_code == 200 and r.json()["ready"], r.text


def test_one_id_repeated_5000_times_is_measured_once(client, settings):
    # the issue's GET: a 10 KB URL naming one match 5000 times; ~0.28 s of CPU each and a
    # 524 MB artifact; now the same as naming it once
    mid = _upload(client, 6)
    _measured(client, settings, [mid])
    once = client.get("/api/primitives", params={"match_ids": str(mid), "concept": "PASS"})
    assert once.status_code == 200
    many = client.get("/api/primitives", params={"match_ids": ",".join([str(mid)] * 5000), "concept": "PASS"})
    assert many.status_code == 200, many.text
    assert many.json()["cached"] is True and many.json()["total"] == once.json()["total"]
    assert many.json()["summary"] == once.json()["summary"]
    again = client.post("/api/primitives", json={"match_ids": [mid] * 500, "concept": "PASS"})
    assert again.status_code == 200 and again.json()["ready"]  # measured already: no second job


def test_more_ids_than_the_limit_are_422_naming_it(client, settings):
    ids = ",".join(str(i) for i in range(1, settings.max_ids_per_request + 2))
    r = client.get("/api/primitives", params={"match_ids": ids})
    assert r.status_code == 422 and "MATCHLAB_MAX_IDS_PER_REQUEST" in r.json()["detail"]
    assert client.get("/api/primitives", params={"match_ids": "999"}).status_code == 404
    r = client.post("/api/jobs", json={"kind": "abstract", "params": {"match_ids": [1] * 5000}})
    assert r.status_code == 422


def test_a_get_never_measures_it_says_how_and_the_post_does(client, settings):
    # issue 27: <img src=/api/primitives?...> on another site's page queued jobs
    ids = [_upload(client, f) for f in (4, 5, 6)]
    q = {"match_ids": ",".join(map(str, ids)), "concept": "PASS"}
    r = client.get("/api/primitives", params=q)
    assert r.status_code == 404 and "POST /api/primitives" in r.json()["detail"]
    assert client.get("/api/jobs").json() == []  # the GET queued nothing
    made = client.post("/api/primitives", json={"match_ids": ids, "concept": "PASS"})
    assert made.status_code == 202 and made.headers["location"] == f"/api/jobs/{made.json()['job']['id']}"
    assert made.json()["job"]["kind"] == "measure"
    busy = client.get("/api/primitives", params=q)
    assert busy.status_code == 409 and f"job {made.json()['job']['id']}" in busy.json()["detail"]
    twice = client.post("/api/primitives", json={"match_ids": ids, "concept": "PASS"})
    assert twice.status_code == 202 and twice.json()["job"]["id"] == made.json()["job"]["id"]  # one job, not two
    _run_here(settings, made.json()["job"]["id"])
    done = client.get("/api/primitives", params=q)
    assert done.status_code == 200 and done.json()["cached"] is True
    csv = client.get("/api/primitives.csv", params=q).text.splitlines()
    assert "match_sha256" in csv[0].split(",") and len(csv) == 1 + done.json()["total"]


def test_a_post_from_another_site_starts_nothing(client):
    mid = _upload(client, 4)
    evil = {"Origin": "https://evil.example"}
    assert client.post("/api/primitives", json={"match_ids": [mid]}, headers=evil).status_code == 403
    assert client.post(f"/api/matches/{mid}/export.gif", params={"stop": 3}, headers=evil).status_code == 403
    assert client.get("/api/jobs").json() == []


def test_a_clip_is_made_by_post_kept_as_a_file_and_served_by_get(client, settings):
    mid = _upload(client, 12)
    wide = {"start": 0, "stop": 12, "width": 1920}
    r = client.get(f"/api/matches/{mid}/export.gif", params=wide)
    assert r.status_code == 404 and f"POST /api/matches/{mid}/export.gif" in r.json()["detail"]
    assert client.get("/api/jobs").json() == []
    made = client.post(f"/api/matches/{mid}/export.gif", params=wide)
    assert made.status_code == 202 and made.json()["job"]["kind"] == "export-clip", made.text
    assert client.get(f"/api/matches/{mid}/export.gif", params=wide).status_code == 409
    _run_here(settings, made.json()["job"]["id"])
    served = client.get(f"/api/matches/{mid}/export.gif", params=wide)
    assert served.status_code == 200 and served.content[:3] == b"GIF"
    files = list((settings.data_dir / "clips").glob("*.gif"))
    assert len(files) == 1 and files[0].read_bytes() == served.content  # a file, not a database row
    from sqlalchemy import select

    from matchlab.store.db import read_scope
    from matchlab.store.models import ArtifactRow

    with read_scope(settings.resolved_database_url) as s:
        assert list(s.scalars(select(ArtifactRow).where(ArtifactRow.kind == "clip"))) == []
    assert client.post(f"/api/matches/{mid}/export.gif", params=wide).json()["ready"] is True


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


def test_a_clip_past_the_match_or_over_the_frame_cap_is_refused_by_post_too(client):
    # issue 27: the POST path (export-clip through /api/jobs) had no frame cap: stop = 1e9
    mid = _upload(client, 12)
    r = client.post("/api/jobs", json={"kind": "export-clip", "params": {"match_id": mid, "stop": 10 ** 9}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "params", "stop"], r.text
    assert "within the match's 12 frames" in r.json()["detail"][0]["msg"]
    assert client.get("/api/jobs").json() == []
