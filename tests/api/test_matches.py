"""The matches API through FastAPI's TestClient (real app, real SQLite file)."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
from fastapi.testclient import TestClient

from factories import rcg_bytes, rcg_gz, rcg_text
from matchlab.api.app import create_app
from matchlab.io import read_match

AUTH = {"Authorization": "Bearer test-token"}


def upload(client, data: bytes, name: str = "tiny.rcg"):
    return client.post("/api/matches", files={"file": (name, data, "application/octet-stream")})


def test_upload_list_detail_frames_delete(client):
    r = upload(client, rcg_gz(), "tiny.rcg.gz")
    assert r.status_code == 201, r.text
    m = r.json()["match"]
    assert m["teams"] == ["Alpha", "Beta"] and m["score"] == [0, 1] and m["frames"] == 7
    again = upload(client, rcg_gz(), "renamed.rcg.gz")
    assert again.status_code == 200 and again.json()["created"] is False and again.json()["match"]["id"] == m["id"]

    page = client.get("/api/matches").json()
    assert page["total"] == 1 and page["items"][0]["id"] == m["id"]
    assert client.get("/api/matches", params={"team": "beta"}).json()["total"] == 1
    assert client.get("/api/matches", params={"league": "mirosot"}).json()["total"] == 0

    detail = client.get(f"/api/matches/{m['id']}").json()
    assert detail["pitch"] == {"length": 105.0, "width": 68.0, "goal_width": 14.02}
    assert detail["players"] == [[1, 2], [1, 0]]

    fr = client.get(f"/api/matches/{m['id']}/frames", params={"start": 1, "stop": 6, "step": 2}).json()
    assert fr["frame"] == [2, 3, 4] and fr["stopped"] == [False, True, False]
    assert fr["players"][0][1][1] == [None, None]  # absent player
    assert fr["players"][0][0][0] == [-9.0, 0.0]
    assert fr["playmode"] == ["play_on", "goal_r", "kick_off_l"] and fr["score"][1] == [0, 1]

    assert client.delete(f"/api/matches/{m['id']}").status_code == 401
    assert client.delete(f"/api/matches/{m['id']}", headers={"Authorization": "Bearer wrong"}).status_code == 401
    assert client.delete(f"/api/matches/{m['id']}", headers=AUTH).status_code == 204
    assert client.get(f"/api/matches/{m['id']}").status_code == 404
    assert client.get("/api/matches").json()["total"] == 0


def test_paging(client):
    for frames in (3, 4, 5):
        assert upload(client, rcg_bytes(frames=frames, score_at=None), f"f{frames}.rcg").status_code == 201
    p = client.get("/api/matches", params={"offset": 1, "limit": 1}).json()
    assert p["total"] == 3 and len(p["items"]) == 1 and p["items"][0]["frames"] == 4


@pytest.mark.parametrize("data, needle", [
    (b"", "empty file"),
    (gzip.compress(rcg_bytes())[:300], "truncated gzip"),
    (b"hello world\nnot a log\n", "unrecognised log format"),
    (b"ULG7\n", "unsupported rcg version 7"),
    (rcg_text(frames=0, score_at=None).encode(), "no frames"),
    (rcg_text().replace("(playmode 2 play_on)", "(playmode two play_on)").encode(), "line 9: malformed playmode line"),
    (bytes(range(256)) * 10, "binary data"),
])
def test_bad_uploads_are_422_and_store_nothing(client, data, needle):
    r = upload(client, data, "bad.rcg")
    assert r.status_code == 422
    assert needle in r.json()["detail"] and "bad.rcg" in r.json()["detail"]
    assert client.get("/api/matches").json()["total"] == 0


def test_upload_size_limit(settings, tmp_path):
    settings.max_upload_bytes = 2000
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        r = upload(c, rcg_bytes())  # ~6 kB
        assert r.status_code == 413 and "limit of 2000 bytes" in r.json()["detail"]
        assert upload(c, rcg_bytes(frames=1, score_at=None)).status_code == 201
        assert c.get("/api/matches").json()["total"] == 1


def test_frames_range_errors(client):
    mid = upload(client, rcg_bytes()).json()["match"]["id"]
    assert client.get(f"/api/matches/{mid}/frames", params={"start": 5, "stop": 2}).status_code == 422
    assert client.get(f"/api/matches/{mid}/frames", params={"step": 0}).status_code == 422
    assert client.get("/api/matches/999/frames").status_code == 404


def test_ids_and_offsets_beyond_64_bits_are_client_errors(client):
    # found by schemathesis against the OpenAPI schema: the SQLite driver cannot bind such ints
    # (OverflowError, a 500); no row has such an id, and no page starts there.
    huge = 2**70
    for path in (f"/api/matches/{huge}", f"/api/matches/{huge}/events", f"/api/jobs/{huge}",
                 f"/api/analyses/{huge}", f"/api/games/{huge}"):
        r = client.get(path)
        assert r.status_code == 404, (path, r.status_code)
        assert str(huge) in r.json()["detail"]
    for path in ("/api/matches", "/api/jobs", "/api/analyses", "/api/games"):
        r = client.get(path, params={"offset": huge})
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "offset"], path


def test_real_log_upload_reports_the_score(client, shared_rcg, rcg_facts):
    path = shared_rcg[0]
    r = upload(client, path.read_bytes(), path.name)
    assert r.status_code == 201
    m = r.json()["match"]
    assert tuple(m["score"]) == rcg_facts[path.name]["score"]
    assert m["frames"] == rcg_facts[path.name]["show_lines"]


def test_openapi_and_dashboard(client):
    spec = client.get("/openapi.json").json()
    assert "/api/matches" in spec["paths"] and "/api/matches/{match_id}/frames" in spec["paths"]
    assert client.get("/docs").status_code == 200
    page = client.get("/")
    assert page.status_code == 200 and "Upload a log" in page.text


def test_frames_and_cells_read_positions_only_and_forget_a_deleted_match(client):
    mid = upload(client, rcg_gz(), "tiny.rcg.gz").json()["match"]["id"]
    full = read_match(rcg_gz(), name="tiny.rcg.gz")
    fr = client.get(f"/api/matches/{mid}/frames", params={"start": 0, "stop": 7}).json()
    cached = client.app.state.position_cache.get(mid, lambda: None)
    assert cached.body is None and cached.stamina is None and full.body is not None  # positions only
    assert np.array_equal(cached.players, full.players, equal_nan=True) and fr["frame"] == full.frame.tolist()
    cells = client.get(f"/api/matches/{mid}/cells", params={"frame": 3}).json()
    assert cells["cycle"] == int(full.frame[3]) and len(cells["areas"][0]) == 2
    assert client.delete(f"/api/matches/{mid}", headers=AUTH).status_code == 204
    assert client.app.state.position_cache.get(mid, lambda: "gone") == "gone"


def test_stored_analyses_are_answered_from_their_first_answer_until_the_match_goes(client):
    mid = upload(client, rcg_gz(), "tiny.rcg.gz").json()["match"]["id"]
    for part in ("events", "space", "timeline"):
        first = client.get(f"/api/matches/{mid}/{part}").json()
        second = client.get(f"/api/matches/{mid}/{part}")
        third = client.get(f"/api/matches/{mid}/{part}")
        assert first["cached"] is False and second.json()["cached"] is True
        assert {**first, "cached": True} == second.json() == third.json() and second.content == third.content
    assert len([k for k in client.app.state.response_cache._items if k[1] == mid]) == 3
    assert client.delete(f"/api/matches/{mid}", headers=AUTH).status_code == 204
    assert not [k for k in client.app.state.response_cache._items if k[1] == mid]
    assert client.get(f"/api/matches/{mid}/events").status_code == 404


def test_frames_use_a_full_match_already_in_memory_rather_than_loading_positions(client):
    mid = upload(client, rcg_gz(), "tiny.rcg.gz").json()["match"]["id"]
    client.get(f"/api/matches/{mid}/events")  # computing the events loads the full match
    assert client.app.state.match_cache.peek(mid) is not None
    fr = client.get(f"/api/matches/{mid}/frames", params={"start": 0, "stop": 7}).json()
    assert fr["frame"] == read_match(rcg_gz(), name="tiny.rcg.gz").frame.tolist()
    assert client.app.state.position_cache.peek(mid) is None  # not loaded a second time
