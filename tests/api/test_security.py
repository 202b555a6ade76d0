"""Browser safety and who may change what (issue 15, case 4 and case 7's token in the log):
Host checked, foreign Origins refused with 403, the token needed for writes whenever the service
is reachable beyond loopback, a strict Content-Security-Policy on every page, tokens never logged."""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from factories import rcg_bytes
from matchlab.api.app import FRONTEND_DIR, create_app
from matchlab.api.security import PAGE_CSP

AUTH = {"Authorization": "Bearer test-token"}
FILE = {"file": ("tiny.rcg", rcg_bytes(), "application/octet-stream")}


def test_requests_for_a_foreign_host_are_refused(client):
    # DNS rebinding: a page of evil.example whose name now points at 127.0.0.1
    assert client.get("/api/matches", headers={"host": "evil.example"}).status_code == 400
    assert client.get("/api/matches", headers={"host": "127.0.0.1:8000"}).status_code == 200
    assert client.get("/api/matches", headers={"host": "localhost"}).status_code == 200


@pytest.mark.parametrize("headers", [
    {"Origin": "http://evil.example"},
    {"Origin": "http://127.0.0.1:9999"},  # another local origin (the no-cors multipart POST)
    {"Origin": "https://127.0.0.1"},  # issue 27: same host and port, another scheme
    {"Origin": "null"},
    {"Sec-Fetch-Site": "cross-site"},
])
def test_state_changes_from_another_origin_are_403_whatever_they_carry(client, headers):
    r = client.post("/api/matches", files=FILE, headers={**headers, **AUTH})
    detail = r.json()["detail"]
    assert r.status_code == 403 and ("origin" in detail or "cross-site" in detail), detail
    assert client.get("/api/matches").json()["total"] == 0
    assert client.post("/api/jobs", json={"kind": "analyse-match", "params": {"match_id": 1}},
                       headers=headers).status_code == 403
    assert client.delete("/api/matches/1", headers={**headers, **AUTH}).status_code == 403
    assert client.post("/api/live/replay", json={"match_id": 1}, headers=headers).status_code == 403


def test_the_service_s_own_pages_and_scripts_without_origin_may_change_state(client):
    assert client.post("/api/matches", files=FILE, headers={"Origin": "http://127.0.0.1"}).status_code == 201
    assert client.post("/api/matches", files={"file": ("t2.rcg", rcg_bytes(frames=3), "x")}).status_code == 201
    # reads are not origin-checked (the same-origin policy keeps their answers from other pages)
    assert client.get("/api/matches", headers={"Origin": "http://evil.example"}).status_code == 200


def test_websockets_from_another_origin_are_refused(client):
    with pytest.raises(WebSocketDisconnect) as err:
        with client.websocket_connect("ws://127.0.0.1/ws/publish/lab?token=test-token",
                                      headers={"origin": "http://evil.example"}) as ws:
            ws.receive_json()
    assert err.value.code == 1008


@pytest.mark.parametrize("how", ["bound beyond loopback", "token always", "request on another interface"])
def test_writes_need_the_token_when_the_service_is_reachable_beyond_loopback(settings, how):
    base = "http://127.0.0.1"
    if how == "bound beyond loopback":
        settings.host = "0.0.0.0"
    elif how == "token always":
        settings.token_always = True
    else:  # uvicorn --host 0.0.0.0 by hand: the request arrives on a LAN address
        settings.allowed_hosts = "10.1.2.3"
        base = "http://10.1.2.3"
    settings.allowed_hosts = settings.allowed_hosts or "127.0.0.1"
    with TestClient(create_app(settings), base_url=base) as c:
        r = c.post("/api/matches", files=FILE)
        assert r.status_code == 401 and "admin token" in r.json()["detail"]
        assert c.post("/api/jobs", json={"kind": "analyse-match", "params": {"match_id": 1}}).status_code == 401
        assert c.post("/api/live/replay", json={"match_id": 1}).status_code == 401
        assert c.get("/api/matches").json()["total"] == 0
        r = c.post("/api/matches", files=FILE, headers=AUTH)
        assert r.status_code == 201
        mid = r.json()["match"]["id"]
        assert c.post("/api/live/replay", json={"match_id": mid}, headers=AUTH).status_code == 201


def test_on_loopback_writes_need_no_token_but_deletes_do(client):
    r = client.post("/api/matches", files=FILE)
    assert r.status_code == 201
    assert client.delete(f"/api/matches/{r.json()['match']['id']}").status_code == 401


def _pages() -> list[str]:
    return ["/"] + [f"/{p.name}" for p in sorted(FRONTEND_DIR.glob("*.html")) if p.name != "index.html"]


def test_every_page_and_answer_carries_a_strict_policy(client):
    for path in _pages() + ["/static/app.js", "/api/health", "/api/matches/999"]:
        r = client.get(path)
        csp = r.headers.get("content-security-policy", "")
        assert "script-src 'self'" in csp and "object-src 'none'" in csp and "frame-ancestors 'none'" in csp, path
        assert "unsafe-inline" not in csp.split("script-src")[1].split(";")[0], path
        assert r.headers["x-content-type-options"] == "nosniff"
    for page in ("/docs", "/redoc"):  # issue 27: from local files, under the pages' own policy
        docs = client.get(page)
        assert docs.status_code == 200 and docs.headers["content-security-policy"].startswith(PAGE_CSP), page
        assert "http" not in docs.text.replace(f'"{client.base_url}', ""), page  # no script from elsewhere
    assert client.get("/docs/assets/swagger-ui-bundle.js").status_code == 200
    assert client.get("/docs/assets/redoc.standalone.js").status_code == 200


def test_no_page_holds_inline_script_style_or_event_handlers():
    # the policy blocks inline scripts and handlers; styles live in style.css (plotly alone sets its own)
    for page in sorted(FRONTEND_DIR.glob("*.html")):
        html = page.read_text()
        assert not re.search(r"<script(?![^>]*\bsrc=)[^>]*>", html), f"{page.name}: inline <script>"
        assert not re.search(r"\sstyle=", html), f"{page.name}: style attribute"
        assert not re.search(r"\son[a-z]+=", html), f"{page.name}: inline event handler"
    for script in sorted(FRONTEND_DIR.glob("*.js")):
        text = script.read_text()
        for bad in (".innerHTML", "insertAdjacentHTML", ".outerHTML", "document.write"):
            assert bad not in text, f"{script.name} uses {bad}: build the DOM with h()/fill() (textContent)"


def test_tokens_never_reach_the_access_log(tmp_path):
    # issue 15, case 7: the publish token appeared in the access log
    import asyncio

    import websockets

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = tmp_path / "server.log"
    env = {**os.environ, "MATCHLAB_DATA_DIR": str(tmp_path / "var"), "DATABASE_URL": f"sqlite:///{tmp_path / 'db.sqlite'}",
           "MATCHLAB_TOKEN": "s3cret-publish-token", "MATCHLAB_VIEWER_PORT": "0"}
    with open(log, "wb") as fh:
        proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "--factory", "matchlab.api.app:create_app",
                                 "--host", "127.0.0.1", "--port", str(port)], env=env, stdout=fh, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/api/health", timeout=2).read()
                break
            except OSError:
                assert time.monotonic() < deadline and proc.poll() is None, log.read_text()[-2000:]
                time.sleep(0.2)

        async def publish() -> None:
            async with websockets.connect(f"ws://127.0.0.1:{port}/ws/publish/lab?token=s3cret-publish-token") as ws:
                await ws.send('{"type": "meta"}')
                assert (await ws.recv()).find("ready") >= 0

        asyncio.run(publish())
        urllib.request.urlopen(urllib.request.Request(f"http://127.0.0.1:{port}/api/health?token=s3cret-publish-token",
                                                      headers={"Authorization": "Bearer s3cret-publish-token"})).read()
        time.sleep(0.5)
    finally:
        proc.terminate()
        proc.wait(timeout=15)
    text = log.read_text()
    assert "/ws/publish/lab?token=[redacted]" in text and "/api/health?token=[redacted]" in text, text[-2000:]
    assert "s3cret-publish-token" not in text


def test_the_dependency_the_lab_will_reuse_is_documented():
    text = (Path(__file__).resolve().parents[2] / "docs" / "DEVELOPING.md").read_text()
    assert "AdminTokenDep" in text and "SameOriginDep" in text and "WriteTokenDep" in text


def test_bound_to_all_addresses_the_machine_s_names_and_addresses_are_answered_to():
    from matchlab.api.security import _interface_addresses, default_allowed_hosts

    hosts = default_allowed_hosts("0.0.0.0")
    assert socket.gethostname() in hosts and "127.0.0.1" in hosts
    assert set(_interface_addresses()) <= set(hosts)
    assert default_allowed_hosts("10.0.0.7")[-1] == "10.0.0.7" and "evil.example" not in hosts
