"""Simulator jobs through a real worker: a stored simulated match and a small tournament's table."""

from __future__ import annotations

from conftest import run_job


def test_sim_match_and_tournament_jobs(client, worker):
    done = run_job(client, "sim-match", timeout=180, minutes=0.5, seed=4, league="vss")
    res = done["result"]
    m = client.get(f"/api/matches/{res['match_id']}").json()
    assert m["league"] == "vss" and m["score"] == res["score"] and m["frames"] == round(0.5 * 60 / 0.032) + 1
    assert len(client.get(f"/api/matches/{res['match_id']}/frames", params={"start": 0, "stop": 1}).json()
               ["players"][0][0]) == 3
    again = client.post("/api/jobs", json={"kind": "sim-match", "params": {"minutes": 0.5, "seed": 4, "league": "vss"}})
    assert again.json()["reused"] is True
    done = run_job(client, "sim-tournament", timeout=180, teams=["role", "stationary"], minutes=0.3)
    table = client.get(f"/api/games/{done['result']['game_run_id']}").json()["results"]["table"]
    assert [r["team"] for r in table] == ["role", "stationary"] and table[0]["played"] == 2
    assert table[0]["goals_for"] == table[1]["goals_against"] > 0


def test_sim_job_parameters_are_checked(client):
    for params, text in (({"home": "dream-team"}, "unknown team"), ({"minutes": -2}, "greater than 0"),
                         ({"league": "vss", "robots": 6}, "less than or equal to 5"),
                         ({"league": "rugby"}, "unknown league")):
        r = client.post("/api/jobs", json={"kind": "sim-match", "params": params})
        assert r.status_code == 422 and text in str(r.json()["detail"]), (params, r.text)
