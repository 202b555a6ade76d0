"""The viewer checks Host and Origin like the API (issue 27): viser answered any Host and took
WebSockets from any Origin; now a request for another host is 403, and a WebSocket from another
origin (another site, another port, another scheme) is refused at the handshake."""

from __future__ import annotations

import http.client

import pytest
from fastapi.testclient import TestClient

from matchlab.api.app import create_app
from matchlab.settings import Settings


@pytest.fixture()
def viewer_port(tmp_path):
    s = Settings(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'v.sqlite'}", token="t",
                 viewer_port=0)
    with TestClient(create_app(s), base_url="http://127.0.0.1") as c:
        v = c.get("/api/viewer").json()
        assert v["running"], v
        yield v["port"]


def _get(port: int, host: str) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("GET", "/", headers={"Host": host})
    status = conn.getresponse().status
    conn.close()
    return status


def test_the_viewer_answers_only_for_its_own_hosts(viewer_port):
    assert _get(viewer_port, f"127.0.0.1:{viewer_port}") == 200
    assert _get(viewer_port, f"localhost:{viewer_port}") == 200
    assert _get(viewer_port, "evil.example") == 403  # DNS rebinding
    assert _get(viewer_port, f"evil.example:{viewer_port}") == 403


def _ws(port: int, origin: str | None, host: str | None = None):
    from websockets.sync.client import connect

    headers = {} if origin is None else {"Origin": origin}
    kw = {"additional_headers": headers, "subprotocols": ["viser-v1.1.1"], "open_timeout": 10}
    if host is not None:
        kw["additional_headers"] = {**headers, "Host": host}
    return connect(f"ws://127.0.0.1:{port}/", **kw)


@pytest.mark.parametrize("origin", ["http://evil.example", "http://127.0.0.1:1", "https://127.0.0.1:{port}", "null"])
def test_websockets_from_another_origin_are_refused(viewer_port, origin):
    from websockets.exceptions import InvalidStatus

    with pytest.raises(InvalidStatus) as err:
        _ws(viewer_port, origin.format(port=viewer_port))
    assert err.value.response.status_code == 403


def test_websockets_from_the_viewer_s_page_or_no_browser_connect(viewer_port):
    for origin in (f"http://127.0.0.1:{viewer_port}", None):
        with _ws(viewer_port, origin) as ws:
            assert ws.recv(timeout=10)  # viser's first messages: the connection was accepted
