"""The routes of the match page, the export and the live channels, through the real app."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from factories import rcg_bytes
from matchlab.api.app import create_app
from matchlab.settings import Settings
from matchlab.store import artifacts as artifact_store
from matchlab.store import matches as match_store
from matchlab.store.db import session_scope

AUTH = {"Authorization": "Bearer test-token"}
WS = "ws://127.0.0.1"  # the Host the app answers to (TrustedHostMiddleware)


@pytest.fixture()
def settings(tmp_path) -> Settings:
    return Settings(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'viewer.sqlite'}",
                    token="test-token", viewer_port=0)


@pytest.fixture()
def client(settings):
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        yield c


def upload(client, data: bytes, name: str = "tiny.rcg") -> int:
    r = client.post("/api/matches", files={"file": (name, data, "application/octet-stream")})
    assert r.status_code == 201, r.text
    return r.json()["match"]["id"]


def long_match_bytes() -> bytes:
    return rcg_bytes(frames=40, score_at=12)


def test_space_report_is_computed_once_and_stored(client, settings):
    mid = upload(client, long_match_bytes())
    first = client.get(f"/api/matches/{mid}/space")
    assert first.status_code == 200, first.text
    body = first.json()
    assert body["cached"] is False and body["pitch_area_m2"] == pytest.approx(105 * 68)
    rep = body["report"]
    assert sum(rep["team_area_mean_pct"]) == pytest.approx(100.0)
    assert sum(rep["histogram_left"]) == rep["frames"] == sum(rep["histogram_right"])
    again = client.get(f"/api/matches/{mid}/space").json()
    assert again["cached"] is True and again["report"] == rep
    with session_scope(settings.resolved_database_url) as s:
        row = match_store.get_match_row(s, mid)
        from matchlab.services.match_analysis import artifact_key_for

        art = artifact_store.get_artifact(s, "spatial-report", artifact_key_for("spatial-report", row.sha256))
        assert art is not None and art.match_id == mid
    assert client.get("/api/matches/999/space").status_code == 404


def test_space_report_of_a_match_without_open_play_says_so(client):
    mid = upload(client, rcg_bytes(frames=1, score_at=None))  # one kick-off frame, nothing else
    r = client.get(f"/api/matches/{mid}/space")
    assert r.status_code == 422 and "no frame of open play" in r.json()["detail"]


def test_timeline_lists_kick_offs_and_goals(client):
    mid = upload(client, long_match_bytes())
    tl = client.get(f"/api/matches/{mid}/timeline").json()
    assert tl["counts"]["goal"] == 1 and tl["counts"]["kick_off"] == 2
    goal = next(m for m in tl["moments"] if m["kind"] == "goal")
    assert goal["team"] == 1 and goal["cycle"] == 12 and goal["label"] == "0–1"
    assert [m["frame"] for m in tl["moments"]] == sorted(m["frame"] for m in tl["moments"])
    assert client.get(f"/api/matches/{mid}/timeline").json()["cached"] is True


def _made(client, settings, url: str, params: dict):
    """POST makes the clip (a job, run here as a worker would), then GET serves it."""
    from matchlab.jobs.runner import execute

    made = client.post(url, params=params)
    assert made.status_code == 202, made.text
    assert execute(made.json()["job"]["id"], settings.resolved_database_url, data_dir=settings.data_dir) == "succeeded"
    return client.get(url, params=params)


def test_export_mp4_and_gif(client, settings):
    mid = upload(client, long_match_bytes())
    r = _made(client, settings, f"/api/matches/{mid}/export.mp4",
              {"start": 0, "stop": 20, "overlays": "cells,trees,trails", "width": 320})
    assert r.status_code == 200 and r.headers["content-type"] == "video/mp4" and r.content[4:8] == b"ftyp"
    assert f"match-{mid}-0-20.mp4" in r.headers["content-disposition"]
    g = _made(client, settings, f"/api/matches/{mid}/export.gif", {"stop": 3, "width": 200})
    assert g.status_code == 200 and g.content[:6] == b"GIF89a"
    bad = client.get(f"/api/matches/{mid}/export.mp4", params={"overlays": "voronoi"})
    assert bad.status_code == 422 and "unknown overlay" in json.dumps(bad.json()["detail"])
    assert client.post(f"/api/matches/{mid}/export.mp4", params={"overlays": "<script>"}).status_code == 422
    assert client.post(f"/api/matches/{mid}/export.mp4", params={"speed": 1e-300}).status_code == 422
    assert client.get(f"/api/matches/{mid}/export.avi").status_code == 404
    assert client.get(f"/api/matches/{mid}/export.mp4", params={"start": 10, "stop": 5}).status_code == 422


def test_viewer_runs_with_the_app(client):
    v = client.get("/api/viewer").json()
    assert v["running"] is True and v["host"] == "127.0.0.1" and v["port"] > 0
    assert v["match_url_template"].endswith("/match/{id}")


def test_replay_as_live_streams_frames_with_cells(client):
    mid = upload(client, long_match_bytes())
    r = client.post("/api/live/replay", json={"match_id": mid, "rate_hz": 60})
    assert r.status_code == 201, r.text
    ch = r.json()
    assert ch["name"] == f"replay-{mid}" and ch["source"] == f"replay:{mid}" and ch["teams"] == ["Alpha", "Beta"]
    assert ch["viewer_url"].endswith(f"/live/replay-{mid}")
    assert client.post("/api/live/replay", json={"match_id": mid}).status_code == 409
    with client.websocket_connect(WS + f"/ws/live/replay-{mid}") as ws:
        meta = ws.receive_json()
        assert meta["type"] == "meta" and meta["pitch"]["length"] == 105.0 and meta["player_ids"] == [[1, 2], [1, 0]]
        frames = [ws.receive_json() for _ in range(5)]
    assert all(f["type"] == "frame" for f in frames)
    assert [f["seq"] for f in frames] == sorted(f["seq"] for f in frames)
    left, right = frames[-1]["cells"]
    assert left[0] is not None and right[1] is None  # right slot 1 never connects in the factory log
    assert [c["name"] for c in client.get("/api/live").json()] == [f"replay-{mid}"]
    assert client.delete(f"/api/live/replay-{mid}").status_code == 204
    assert client.get("/api/live").json() == []
    assert client.get(f"/api/live/replay-{mid}").status_code == 404
    assert client.post("/api/live/replay", json={"match_id": 999}).status_code == 404


def test_unknown_live_channel_closes_with_a_reason(client):
    with client.websocket_connect(WS + "/ws/live/nothing") as ws:
        with pytest.raises(WebSocketDisconnect) as exc:
            ws.receive_json()
    assert exc.value.code == 4404 and "no live channel" in exc.value.reason


def test_publishing_needs_the_token_and_reaches_subscribers(client):
    with pytest.raises(WebSocketDisconnect) as exc:
        with client.websocket_connect(WS + "/ws/publish/lab") as ws:
            ws.receive_json()
    assert exc.value.code == 1008
    meta = {"type": "meta", "league": "mirosot", "teams": ["Home", "Away"], "player_ids": [[1, 2], [1, 2]]}
    with client.websocket_connect(WS + "/ws/publish/lab?token=test-token") as pub:
        pub.send_text(json.dumps(meta))
        assert pub.receive_json() == {"type": "ready", "channel": "lab"}
        pub.send_text(json.dumps({"t": 0.0, "ball": [0, 0], "players": [[[-0.5, 0], [-0.2, 0.3]], [[0.5, 0], None]],
                                  "targets": [[[-0.4, 0], [-0.1, 0.3]], [[0.4, 0], None]]}))
        with client.websocket_connect(WS + "/ws/live/lab") as sub:
            m = sub.receive_json()
            assert m["teams"] == ["Home", "Away"] and m["pitch"]["length"] == 2.2 and m["source"] == "publish"
            f = sub.receive_json()  # the latest frame, on subscribing
            assert f["players"][1][1] is None and f["targets"][0][0] == [-0.4, 0.0]
            assert f["cells"][1][1] is None and len(f["cells"][0][0]) >= 3
            # a source waiting for its first viewer hears of it (Publisher.wait_for_viewer)
            assert pub.receive_json() == {"type": "watched", "subscribers": 1}
            pub.send_text(json.dumps({"t": 0.1, "players": [[[9, 9]]]}))
            assert pub.receive_json()["type"] == "error"
            pub.send_text("not json")
            assert "not JSON" in pub.receive_json()["detail"]
            pub.send_text(json.dumps({"t": 0.2, "ball": [0.1, 0], "players": [[[-0.5, 0], None], [[0.5, 0], None]]}))
            assert sub.receive_json()["t"] == 0.2
        assert client.delete("/api/live/lab").status_code == 401
        assert client.delete("/api/live/lab", headers=AUTH).status_code == 204
    assert client.get("/api/live").json() == []


def test_cells_of_one_frame(client, shared_rcg):
    import numpy as np

    from matchlab.io import read_match
    from matchlab.spatial import team_cell_areas

    path = shared_rcg[0]
    mid = client.post("/api/matches", files={"file": (path.name, path.read_bytes(), "application/gzip")}).json()["match"]["id"]
    d = client.get(f"/api/matches/{mid}/cells", params={"frame": 1500}).json()
    m = read_match(path)
    expected = team_cell_areas(m.players[1500:1501], m.pitch)[0]
    got = np.array([[np.nan if a is None else a for a in team] for team in d["areas"]])
    np.testing.assert_allclose(got, expected, atol=1e-3, equal_nan=True)
    assert abs(np.nansum(got) - m.pitch.area) < 1e-2
    for (ta, sa), (tb, sb) in d["neighbours"]:
        assert d["cells"][ta][sa] is not None and d["cells"][tb][sb] is not None
    own = {tuple(sorted((sa, sb))) for (ta, sa), (tb, sb) in d["neighbours"] if ta == tb == 0}
    assert own == {tuple(sorted(e)) for e in d["team_trees"][0]}
    assert client.get(f"/api/matches/{mid}/cells", params={"frame": 10 ** 6}).status_code == 422
