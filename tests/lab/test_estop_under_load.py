"""The e-stop under load: a drive WebSocket flooding the lab, many event streams and sockets open.
The e-stop has a pipe and threads of its own; drive messages are coalesced; streams are bounded
per client and in all with a refusal naming the setting. Asserted on what reaches the radio."""

from __future__ import annotations

import socket
import time

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from matchlab.api.app import create_app
from matchlab.settings import Settings
from matchlab.wire import fira

AUTH = {"Authorization": "Bearer test-token"}


@pytest.fixture()
def client(tmp_path):
    s = Settings(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'lab.sqlite'}", token="test-token",
                 viewer_port=0, max_streams_per_client=4, max_streams=6)
    with TestClient(create_app(s), base_url="http://127.0.0.1") as c:
        yield c


def _open_and_idle(client, sim_world, receiver):
    body = {"vision": sim_world.vision_url, "radio": receiver.url, "strategy": "stationary", "record": False}
    assert client.post("/api/lab/open", json=body, headers=AUTH).status_code == 201
    deadline = time.monotonic() + 20
    while client.get("/api/lab").json()["vision"]["frames"] < 5 and time.monotonic() < deadline:
        time.sleep(0.05)


def _wheels(data: bytes):
    return [(c.wheel_left, c.wheel_right) for c in fira.decode_packet(data).commands]


def _zeros_only_after_the_first(receiver, wanted: int = 20) -> None:
    after, zeros = [], 0
    receiver.sock.settimeout(2.0)
    while zeros < wanted:
        w = _wheels(receiver.sock.recv(65535))
        after.append(w)
        zeros += all(v == (0, 0) for v in w)
    first = next(i for i, w in enumerate(after) if all(v == (0, 0) for v in w))
    assert all(v == (0, 0) for w in after[first:] for v in w)


def test_the_estop_is_not_queued_behind_drive_messages(client, sim_world, receiver):
    _open_and_idle(client, sim_world, receiver)
    with client.websocket_connect("ws://127.0.0.1/ws/lab/drive?token=test-token") as ws:
        for _ in range(150):  # as fast as the socket takes them, within a second's allowance
            ws.send_json({"robot": 1, "left": 200, "right": 200})
        receiver.sock.settimeout(5)
        while not any(w != (0, 0) for w in _wheels(receiver.sock.recv(65535))):
            pass  # manual drive has reached the radio
        assert client.post("/api/lab/estop").json()["state"] == "estopped"
        for _ in range(40):  # and more after the e-stop
            ws.send_json({"robot": 1, "left": 200, "right": 200})
    _zeros_only_after_the_first(receiver)
    st = client.get("/api/lab").json()
    assert st["state"] == "estopped"
    # coalesced: the loop saw at most 50 drive commands a second, not 150 at once (one "manual" event)
    assert sum(e["kind"] == "manual" and "manual drive of robot 1" == e["message"] for e in st["events"]) == 1
    client.post("/api/lab/close", headers=AUTH)


def test_a_drive_flood_is_closed_and_its_robot_stopped(client, sim_world, receiver):
    _open_and_idle(client, sim_world, receiver)
    with client.websocket_connect("ws://127.0.0.1/ws/lab/drive?token=test-token") as ws:
        with pytest.raises(WebSocketDisconnect) as closed:
            for _ in range(2000):
                ws.send_json({"robot": 1, "left": 200, "right": 200})
            while True:
                ws.receive_json()
    assert closed.value.code == 1008 and "drive messages a second" in closed.value.reason
    _zeros_only_after_the_first(receiver, wanted=1)  # released: that robot stops
    time.sleep(0.3)
    assert all(v == (0, 0) for data in receiver.packets() for v in _wheels(data))
    client.post("/api/lab/close", headers=AUTH)


def test_drive_messages_are_answered_not_crashed_on(client, sim_world, receiver):
    _open_and_idle(client, sim_world, receiver)
    with client.websocket_connect("ws://127.0.0.1/ws/lab/drive?token=test-token") as ws:
        ws.send_text('{"robot": Infinity}')
        assert ws.receive_json() == {"type": "error", "detail": "bad message: field 'robot' must be an integer 0-4, not inf"}
        ws.send_text('{"robot": 7, "left": 10}')
        assert "field 'robot' must be an integer 0-4, not 7" in ws.receive_json()["detail"]
        ws.send_text('{"robot": 1, "left": NaN}')
        assert "field 'left' must be a finite number" in ws.receive_json()["detail"]
        ws.send_bytes(b"\x00\x01")
        assert "binary frame" in ws.receive_json()["detail"]
        ws.send_text("[1, 2]")
        assert "expected a JSON object" in ws.receive_json()["detail"]
        ws.send_json({"robot": 1, "left": 50, "right": 50})  # the socket is still open and working
        receiver.sock.settimeout(5)
        while not any(w == (0, 0) or w[0] > 0 for w in _wheels(receiver.sock.recv(65535))[1:2]):
            pass
    client.post("/api/lab/close", headers=AUTH)


def test_streams_are_bounded_per_client_with_a_clear_refusal(client):
    from contextlib import ExitStack

    with ExitStack() as stack:
        for _ in range(4):  # the per-client limit of this app
            ws = stack.enter_context(client.websocket_connect("ws://127.0.0.1/ws/lab/drive?token=test-token"))
            ws.send_json({"type": "release"})
            assert ws.receive_json() == {"type": "error", "detail": "no lab is open"}
        with pytest.raises(WebSocketDisconnect) as refused:
            with client.websocket_connect("ws://127.0.0.1/ws/live/lab") as ws:
                ws.receive_text()
        assert refused.value.code == 1013 and "MATCHLAB_MAX_STREAMS_PER_CLIENT" in refused.value.reason
        r = client.get("/api/jobs/1/events")
        assert r.status_code in (404, 429)
    limits = client.app.state.stream_limits
    deadline = time.monotonic() + 10
    while limits.open and time.monotonic() < deadline:  # the handlers' finally runs after the close
        time.sleep(0.02)
    assert not limits.open
    with client.websocket_connect("ws://127.0.0.1/ws/lab/drive?token=test-token") as ws:  # let in again
        ws.send_json({"type": "release"})
        assert ws.receive_json()["detail"] == "no lab is open"


def test_stream_limits_count_per_client_and_in_all():
    from matchlab.api.connections import StreamLimits

    lim = StreamLimits(per_client=2, total=3)
    assert lim.acquire("a") is None and lim.acquire("a") is None
    assert "MATCHLAB_MAX_STREAMS_PER_CLIENT" in lim.acquire("a")
    assert lim.acquire("b") is None
    assert "MATCHLAB_MAX_STREAMS)" in lim.acquire("c")
    lim.release("a")
    assert lim.acquire("c") is None
