"""The control-match job through a real worker: a controlled match stored with its track."""

from __future__ import annotations

from conftest import run_job


def test_control_match_job_stores_a_controlled_match(client, worker):
    done = run_job(client, "control-match", timeout=240, strategy="2", method="thesis", minutes=0.2, seed=3)
    res = done["result"]
    assert res["strategy"] == "strategy 2" and res["method"] == "greedy+delaunay"
    m = client.get(f"/api/matches/{res['match_id']}").json()
    assert m["teams"] == ["strategy-2", "role"] and m["frames"] == res["frames"]
    c = client.get(f"/api/control/matches/{res['match_id']}").json()
    assert c["summary"]["reproduction"] == res["reproduction"] and c["frames"] == m["frames"]


def test_control_match_parameters_are_checked(client):
    for params, text in (({"strategy": "9"}, "unknown strategy"), ({"method": "best"}, "unknown method"),
                         ({"opponent": "dream-team"}, "unknown team"), ({"selection": "optimal"}, "unknown selection"),
                         ({"minutes": 0}, "greater than 0")):
        r = client.post("/api/jobs", json={"kind": "control-match", "params": params})
        assert r.status_code == 422 and text in str(r.json()["detail"]), (params, r.text)


def test_control_tournament_job_plays_every_pairing_and_keeps_its_table(client, worker):
    done = run_job(client, "control-tournament", timeout=300, teams=["2"], versus=["stationary"], seeds=2,
                   minutes=0.2)
    rows = done["result"]["pairings"]
    assert [(r["home"], r["away"], r["played"]) for r in rows] == [("2", "stationary", 2)]
    r = rows[0]
    assert r["won"] + r["drawn"] + r["lost"] == 2 and r["seeds"] == [0, 1]
    assert r["goal_difference_95"][0] <= r["goal_difference_mean"] <= r["goal_difference_95"][1]
    assert {x["play"] for x in r["home_table_5_6"]} <= {"IN HOME", "IN AWAY"}


def test_control_tournament_parameters_are_checked(client):
    for params, text in (({"teams": ["9x"]}, "unknown team"), ({"teams": ["2"]}, "at least two teams"),
                         ({"seeds": 0}, "greater than or equal to 1"), ({"method": "best"}, "unknown method")):
        r = client.post("/api/jobs", json={"kind": "control-tournament", "params": params})
        assert r.status_code == 422 and text in str(r.json()["detail"]), (params, r.text)
