"""Uploads are read in capped child processes, off the event loop (issue 15, cases 2 and 7):
limits are refused with 413/422 naming the setting, nothing is stored, and the API keeps
answering while a file is being read or refused."""

from __future__ import annotations

import gzip
import threading

import httpx
import pytest
from fastapi.testclient import TestClient

from factories import rcg_bytes, rcg_text
from matchlab.api.app import create_app
from servers import LiveServer

MB = 1 << 20


def upload(client, data: bytes, name: str):
    return client.post("/api/matches", files={"file": (name, data, "application/octet-stream")})


def test_a_gzip_bomb_is_413_naming_the_ratio_and_stores_nothing(client):
    bomb = gzip.compress(b"ULG5\n", mtime=0) + gzip.compress(b"\n" * (8 * MB), mtime=0) * 128  # 1 GiB inflated
    r = upload(client, bomb, "bomb.rcg.gz")
    assert r.status_code == 413
    assert "bomb.rcg.gz" in r.json()["detail"] and "MATCHLAB_MAX_INFLATE_RATIO" in r.json()["detail"]
    assert client.get("/api/matches").json()["total"] == 0


def test_content_limits_are_settings_and_422(settings):
    settings.max_frames = 3
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        r = upload(c, rcg_bytes(frames=5, score_at=None), "five.rcg")
        assert r.status_code == 422 and "MATCHLAB_MAX_FRAMES" in r.json()["detail"]
        assert "five.rcg, line " in r.json()["detail"]
        assert upload(c, rcg_bytes(frames=3, score_at=None), "three.rcg").status_code == 201


def test_memory_and_time_caps_of_the_reading_child(settings, shared_rcg):
    data = shared_rcg[0].read_bytes()
    settings.parse_memory_bytes = 150 * MB
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        r = upload(c, data, shared_rcg[0].name)
        assert r.status_code == 413 and "MATCHLAB_PARSE_MEMORY_BYTES" in r.json()["detail"]
        # the server is unharmed and the next child reads a small file
        assert upload(c, rcg_bytes(), "tiny.rcg").status_code == 201
    settings.parse_memory_bytes = 3 << 30
    settings.parse_time_limit_s = 0.3
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
        r = upload(c, data, shared_rcg[0].name)
        assert r.status_code == 422 and "MATCHLAB_PARSE_TIME_LIMIT_S" in r.json()["detail"]
        assert c.get("/api/matches").json()["total"] == 1  # the tiny one stored before


def test_the_api_answers_while_a_bomb_is_refused(live):
    # issue 15, case 2: the 1 GiB gzip of blank lines was parsed on the event loop and stalled
    # every other request for 153 s; now a child refuses it while the API keeps answering
    bomb = gzip.compress(b"ULG5\n", mtime=0) + gzip.compress(b"\n" * (8 * MB), mtime=0) * 128
    result = {}

    def send() -> None:
        with httpx.Client(timeout=300) as h:
            result["upload"] = h.post(live.url + "/api/matches", files={"file": ("bomb.rcg.gz", bomb)})

    t = threading.Thread(target=send)
    t.start()
    answered = 0
    with httpx.Client(timeout=30) as h:  # a stalled loop fails this with a timeout
        while t.is_alive():
            assert h.get(live.url + "/api/health").json()["status"] == "ok"
            answered += t.is_alive()
    t.join()
    assert result["upload"].status_code == 413 and "MATCHLAB_MAX_INFLATE_RATIO" in result["upload"].text
    assert answered >= 20, answered  # health checks answered while the bomb was being read


def test_a_chunked_upload_over_the_limit_is_413(settings):
    # issue 15, case 7: a body without Content-Length over the limit got 400
    settings.max_upload_bytes = 100_000
    boundary = "matchlabboundary"
    head = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"big.rcg\"\r\n"
            "Content-Type: application/octet-stream\r\n\r\n").encode()

    def body():
        yield head
        for _ in range(40):
            yield b"x" * 8192
        yield f"\r\n--{boundary}--\r\n".encode()

    with LiveServer(settings) as live, httpx.Client(timeout=30) as h:
        r = h.post(live.url + "/api/matches", content=body(),
                   headers={"Content-Type": f"multipart/form-data; boundary={boundary}"})
        assert r.status_code == 413, r.text
        assert "MATCHLAB_MAX_UPLOAD_BYTES" in r.json()["detail"]
        assert h.get(live.url + "/api/matches").json()["total"] == 0


def test_a_small_valid_tracking_log_has_a_timeline_and_events(client):
    # issue 15, case 7: /timeline and /events were 500 (ValueError in events/touches.py)
    rows = ["# matchlab-tracking: 1", "# league: mirosot", "# teams: Blue, Yellow", "# frame_rate_hz: 30",
            "frame,t,team,id,x,y,theta"]
    for f in range(3):
        rows += [f"{f},{f / 30:.4f},ball,0,0.0,0.0,", f"{f},{f / 30:.4f},left,1,-0.9,0.0,0.0",
                 f"{f},{f / 30:.4f},right,1,0.9,0.0,3.14"]
    mid = upload(client, ("\n".join(rows) + "\n").encode(), "small.csv").json()["match"]["id"]
    for part in ("timeline", "events", "space"):
        assert client.get(f"/api/matches/{mid}/{part}").status_code == 200, part


@pytest.mark.parametrize("text", [rcg_text(frames=2, score_at=None)])
def test_the_stored_match_is_the_one_read(client, text):
    from matchlab.io import read_match

    m = upload(client, text.encode(), "two.rcg").json()["match"]
    direct = read_match(text.encode(), name="two.rcg")
    assert m["frames"] == direct.n_frames and m["teams"] == list(direct.meta.team_names)
    fr = client.get(f"/api/matches/{m['id']}/frames").json()
    assert fr["players"][0][0][0] == pytest.approx(direct.players[0, 0, 0].tolist())


def test_50_concurrent_uploads_store_each_file_once_without_errors(live):
    # issue 15, case 3: 20 clients at once got 4-6 x 500 "database is locked", 8-10 timed out,
    # and matches were stored after their client had given up
    import asyncio

    from sqlalchemy import func, select

    from matchlab.store.db import read_scope
    from matchlab.store.models import MatchRow

    same = rcg_bytes(frames=6, score_at=None)
    files = [(f"same-{k}.rcg", same) for k in range(25)]
    files += [(f"other-{k}.rcg", rcg_text(frames=3 + k % 5, score_at=None).replace("Alpha", f"Team{k}").encode())
              for k in range(25)]

    async def run():
        async with httpx.AsyncClient(base_url=live.url, timeout=120) as h:
            return await asyncio.gather(*(h.post("/api/matches", files={"file": (n, d)}) for n, d in files))

    answers = asyncio.run(run())
    assert [r.status_code for r in answers if r.status_code not in (200, 201)] == []
    same_answers = answers[:25]
    assert sum(r.status_code == 201 for r in same_answers) == 1  # stored once; the others were told so
    assert len({r.json()["match"]["id"] for r in same_answers}) == 1
    assert len({r.json()["match"]["id"] for r in answers[25:]}) == 25
    url = live.app.state.settings.resolved_database_url
    with read_scope(url) as s:
        assert s.scalar(select(func.count()).select_from(MatchRow)) == 26
        assert s.scalar(select(func.count(func.distinct(MatchRow.sha256)))) == 26
