"""Physical bounds on uploaded values (issue 27): 1e308 coordinates, t = 1e308 (a frame rate of
1e-308 Hz) and scores of 1e30 were stored, and then made 500s and a team space of 0 %. Now
each is a 422 naming the value; an ordinary log of the same shape is stored."""

from __future__ import annotations

import json

import pytest


def _log(x: float = 0.5, t_step: float = 1 / 30, score: float = 0, vx: float | None = None, t0: float = 0.0) -> bytes:
    meta = {"league": "mirosot", "teams": ["Blue", "Yellow"]}
    lines = [json.dumps({"matchlab_tracking": 1, "meta": meta})]
    for f in range(4):
        t = t0 + f * t_step
        ball = {"frame": f, "t": t, "team": "ball", "id": 0, "x": 0.0, "y": 0.0, "theta": None,
                "score_left": score, "score_right": 0}
        if vx is not None:
            ball["vx"], ball["vy"] = vx, 0.0
        lines.append(json.dumps(ball))
        for rid in range(2):
            lines.append(json.dumps({"frame": f, "t": t, "team": "left", "id": rid, "x": -x, "y": 0.1, "theta": 0.0}))
            lines.append(json.dumps({"frame": f, "t": t, "team": "right", "id": rid, "x": x, "y": -0.1, "theta": 0.0}))
    return ("\n".join(lines) + "\n").encode()


def _upload(client, data: bytes):
    return client.post("/api/matches", files={"file": ("odd.jsonl", data, "application/octet-stream")})


def test_an_ordinary_log_is_stored(client):
    assert _upload(client, _log()).status_code == 201


@pytest.mark.parametrize("kw, words", [
    ({"x": 1e308}, "players x = "),
    ({"x": 1e4}, "pitch lengths) from the centre"),  # 10 km
    ({"t_step": 1e307}, "frame rate"),
    ({"t0": 1e12}, "time t = "),
    ({"score": 1e30}, "score"),
])
def test_values_no_pitch_could_hold_are_422_naming_them(client, kw, words):
    r = _upload(client, _log(**kw))
    assert r.status_code == 422, r.text
    assert words in json.dumps(r.json()["detail"]), r.json()
    assert client.get("/api/matches").json()["total"] == 0
