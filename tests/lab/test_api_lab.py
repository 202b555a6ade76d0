"""The lab's HTTP API against the simulator over real loopback UDP: the token, open/start/stop,
the e-stop, manual drive over the WebSocket, and the session stored as a match."""

from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient

from matchlab.api.app import create_app
from matchlab.settings import Settings

AUTH = {"Authorization": "Bearer test-token"}


@pytest.fixture()
def client(tmp_path):
    s = Settings(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'lab.sqlite'}", token="test-token",
                 viewer_port=0)
    with TestClient(create_app(s), base_url="http://127.0.0.1") as c:  # a host the service answers for
        yield c


def _until(client, pred, timeout=20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        st = client.get("/api/lab").json()
        if pred(st):
            return st
        time.sleep(0.05)
    raise AssertionError(f"timed out; last status: {st}")


def test_robot_endpoints_need_the_token_and_stopping_does_not(client, sim_world):
    body = {"vision": sim_world.vision_url, "radio": sim_world.radio_url, "strategy": "formation"}
    for path in ("/api/lab/open", "/api/lab/start", "/api/lab/reset", "/api/lab/close"):
        r = client.post(path, json=body)
        assert r.status_code == 401, path
    r = client.post("/api/lab/open", json=body, headers={"Authorization": "Bearer wrong"})
    assert r.status_code == 401
    # with nothing open, stop and e-stop are no-ops that still answer
    assert client.post("/api/lab/estop").json()["state"] == "closed"
    assert client.post("/api/lab/stop").json()["state"] == "closed"
    from starlette.websockets import WebSocketDisconnect

    with pytest.raises(WebSocketDisconnect) as refused:
        with client.websocket_connect("ws://127.0.0.1/ws/lab/drive") as ws:
            ws.receive_text()
    assert refused.value.code == 1008 and "admin token" in refused.value.reason


def test_bad_settings_are_422_naming_the_field(client):
    r = client.post("/api/lab/open", json={"vision": "udp://1.2.3.4:5", "radio": "fira://127.0.0.1:9"}, headers=AUTH)
    assert r.status_code == 422
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "vision"] and "vision 'udp://1.2.3.4:5'" in err["msg"]
    r = client.post("/api/lab/open", json={"vision": "fira://127.0.0.1:0", "radio": "fira://127.0.0.1:9",
                                           "strategy": "nonsense"}, headers=AUTH)
    assert r.status_code == 422
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "strategy"] and "unknown strategy 'nonsense'" in err["msg"]


def test_a_session_runs_estops_and_is_stored(client, sim_world):
    body = {"vision": sim_world.vision_url, "radio": sim_world.radio_url, "strategy": "formation"}
    r = client.post("/api/lab/open", json=body, headers=AUTH)
    assert r.status_code == 201, r.text
    assert client.post("/api/lab/open", json=body, headers=AUTH).status_code == 409
    assert client.post("/api/lab/start", headers=AUTH).status_code == 200
    st = _until(client, lambda s: s.get("state") == "running" and s["timing"]["frames"] > 60)
    assert st["side"] == "right"  # blue plays on the right in sim serve, as on FIRASim
    moving = _until(client, lambda s: any(r["command"] != [0, 0] for r in s["robots"]))
    assert all(r["target"] is not None for r in moving["robots"])
    st = client.post("/api/lab/estop").json()
    assert st["state"] == "estopped"
    assert client.post("/api/lab/start", headers=AUTH).json()["state"] == "estopped"  # latched
    time.sleep(0.5)
    env = sim_world.server.world.state()
    assert abs(env.robot_vel[1, :, :2]).max() < 1e-6  # blue (right) robots stand still
    st = _until(client, lambda s: s["sessions"])
    match_id = st["sessions"][0]["match_id"]
    m = client.get(f"/api/matches/{match_id}").json()
    assert m["league"] == "mirosot" and m["frames"] >= 60
    assert "blue (formation)" in m["teams"]
    kinds = [e["message"] for e in st["events"]]
    assert any("running -> estopped" in k for k in kinds)
    assert client.post("/api/lab/close", headers=AUTH).json()["state"] == "closed"


def test_manual_drive_moves_one_robot_and_leaving_stops_it(client, sim_world):
    body = {"vision": sim_world.vision_url, "radio": sim_world.radio_url, "strategy": "stationary",
            "operator_timeout_ms": 300}
    assert client.post("/api/lab/open", json=body, headers=AUTH).status_code == 201
    _until(client, lambda s: s.get("vision", {}).get("frames", 0) > 5)
    with client.websocket_connect("ws://127.0.0.1/ws/lab/drive?token=test-token") as ws:
        for _ in range(20):
            ws.send_json({"robot": 2, "left": 60, "right": 60})
            time.sleep(0.05)
        st = client.get("/api/lab").json()
        assert st["manual"] == {"robot": 2, "left": 60, "right": 60}
        assert sim_world.server.world.state().robot_vel[1, 2, :2].any()
    st = _until(client, lambda s: s["manual"] is None)
    time.sleep(0.3)
    assert abs(sim_world.server.world.state().robot_vel[1, 2, :2]).max() < 1e-6
    assert any("manual drive of robot 2 ended" in e["message"] for e in st["events"])
    client.post("/api/lab/close", headers=AUTH)


def test_every_lab_route_is_documented_with_the_status_schema(client):
    spec = client.get("/openapi.json").json()
    ref = "#/components/schemas/LabStatusOut"
    for path, method, code in [("/api/lab", "get", "200"), ("/api/lab/open", "post", "201"),
                               ("/api/lab/start", "post", "200"), ("/api/lab/stop", "post", "200"),
                               ("/api/lab/estop", "post", "200"), ("/api/lab/reset", "post", "200"),
                               ("/api/lab/close", "post", "200")]:
        content = spec["paths"][path][method]["responses"][code]["content"]["application/json"]
        assert content["schema"]["$ref"] == ref, path
    robot = spec["components"]["schemas"]["RobotOut"]["properties"]
    assert {"seen", "pose", "target", "command", "battery"} <= set(robot)
