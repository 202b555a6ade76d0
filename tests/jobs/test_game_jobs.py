"""Game jobs through a real worker: a tournament's tables, a stored replayable game, Table 3.5."""

from __future__ import annotations

from conftest import run_job


def test_small_tournament_job(client, worker):
    done = run_job(client, "stpg-tournament", timeout=120, games=2,
                   strategies=["Cooperative", "Stationary", "Random"], ticks=40)
    r = client.get(f"/api/games/{done['result']['game_run_id']}").json()
    res = r["results"]
    assert res["strategies"] == ["Cooperative", "Stationary", "Random"]
    # unordered pairing: each of the 3 pairs plays 2 games, so 6 games: wins + draws add up
    wins, draws = res["wins"], res["draws"]
    assert sum(map(sum, wins)) + sum(map(sum, draws)) // 2 == 6
    assert res["totals"] == [sum(row) for row in wins]
    assert res["thesis"]["total_wins"]["Cooperative"] == 80
    assert r["game"] == "stpg-tournament" and r["params"]["games"] == 2


def test_stpg_game_is_stored_as_a_replayable_match(client, worker):
    done = run_job(client, "stpg-game", timeout=120, home="Greedy", away="Random", seed=3, ticks=30)
    mid = done["result"]["match_id"]
    m = client.get(f"/api/matches/{mid}").json()
    assert m["league"] == "stpg" and m["teams"] == ["Greedy", "Random"] and m["frames"] == done["result"]["end_tick"] + 1
    fr = client.get(f"/api/matches/{mid}/frames", params={"start": 0, "stop": 2}).json()
    assert len(fr["players"][0][0]) == 5
    # playing the same game again is the same job: reused, not re-run
    again = client.post("/api/jobs", json={"kind": "stpg-game", "params": {"home": "Greedy", "away": "Random",
                                                                          "seed": 3, "ticks": 30}}).json()
    assert again["reused"] is True


def test_voronoi_series_job_and_validation(client, worker):
    done = run_job(client, "voronoi-series", timeout=120, strategies=["One-on-one", "Vertices"], games=5)
    res = client.get(f"/api/games/{done['result']['game_run_id']}").json()["results"]
    rows = {s["strategy"]: s for s in res["strategies"]}
    assert rows["One-on-one"]["wins"] == 5 and rows["One-on-one"]["mean_pct"] > 70  # strong marking wins
    assert rows["Vertices"]["mean_pct"] < 50 and rows["Vertices"]["thesis"]["mean_pct"] == 36.6
    bad = client.post("/api/jobs", json={"kind": "voronoi-series", "params": {"strategies": ["Teleport"]}})
    assert bad.status_code == 422 and "Teleport" in str(bad.json()["detail"])
    bad = client.post("/api/jobs", json={"kind": "stpg-game", "params": {"condition": "v"}})
    assert bad.status_code == 422 and "needs cells" in str(bad.json()["detail"])
    cat = client.get("/api/games/catalogue").json()
    assert len(cat["stpg_strategies"]) == 10 and cat["stpg_conditions"]["vii"] == "link-ends"
