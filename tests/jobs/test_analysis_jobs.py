"""Abstraction runs as jobs: stored run, hubs paged and filtered, representatives; the same
numbers as the domain function on the same corpus."""

from __future__ import annotations

import pytest

from conftest import TERMINAL, run_job, wait_for


@pytest.fixture()
def corpus(client, shared_rcg):
    ids = []
    for path in shared_rcg[:3]:
        r = client.post("/api/matches", files={"file": (path.name, path.read_bytes(), "application/gzip")})
        ids.append(r.json()["match"]["id"])
    return ids


def test_pass_abstraction_job(client, worker, corpus, shared_matches, shared_rcg):
    from matchlab.services.abstraction import AbstractionSettings, abstract

    done = run_job(client, "abstract", concept="PASS", match_ids=corpus)
    run = client.get(f"/api/analyses/{done['result']['run_id']}").json()
    direct = abstract([shared_matches[p.name] for p in shared_rcg[:3]], AbstractionSettings(concept="PASS")).report()
    assert run["primitives"] == direct["primitives"] and run["desirable"] == direct["desirable"]
    assert run["significant"] == len(direct["significant"])
    v = run["validation"]
    t = v["thesis_protocol"]
    assert t["best_single"] == pytest.approx(direct["validation"]["thesis_protocol"]["best_single"])
    assert 0.5 < t["best_single"] <= t["best_pair"] <= 1.0 and v["sign_test_p"] < 0.01
    n = v["nested"]
    assert n["best_pair"]["accuracy"] == pytest.approx(direct["validation"]["nested"]["best_pair"]["accuracy"])
    lo, hi = n["best_pair"]["interval"]
    assert lo <= n["best_pair"]["accuracy"] <= hi and n["n_test"] == direct["validation"]["nested"]["n_test"]
    assert run["ranked_exact"] is True
    assert "closer_to_ball_than_opponent_1_end" in run["report"]["excluded_variables"]

    hubs = client.get(f"/api/analyses/{run['id']}/hubs", params={"source": "ranked", "sort": "specificity",
                                                                 "limit": 50}).json()
    specs = [h["specificity"] for h in hubs["items"]]
    assert hubs["total"] > 0 and specs == sorted(specs, reverse=True)
    pairs = client.get(f"/api/analyses/{run['id']}/hubs", params={"size": 2, "min_broadness": 0.2}).json()
    assert pairs["items"] and all(h["size"] == 2 and h["broadness"] >= 0.2 for h in pairs["items"])
    assert all(t is not None for t in pairs["items"][0]["thresholds"])
    reps = client.get(f"/api/analyses/{run['id']}/representatives", params={"kind": "representative"}).json()
    assert reps and reps[0]["payload"]["concept"] == "PASS"


def test_strategy_abstraction_lists_maximal_hubs(client, worker, corpus):
    done = run_job(client, "abstract", concept="winning strategy", match_ids=corpus)
    run = client.get(f"/api/analyses/{done['result']['run_id']}").json()
    assert run["concept"] == "WINNING STRATEGY" and run["primitives"] == 6  # 3 matches x 2 teams
    assert run["hubs"] > 0 and run["validation"] is None
    page = client.get(f"/api/analyses/{run['id']}/hubs", params={"source": "closed", "sort": "support"}).json()
    assert page["total"] == run["hubs"]
    supports = [h["support"] for h in page["items"]]
    assert supports == sorted(supports, reverse=True) and supports[0] <= run["desirable"]
    bad = client.post("/api/jobs", json={"kind": "abstract", "params": {"concept": "DRIBBLE", "match_ids": corpus}})
    assert bad.status_code == 422 and "unknown concept" in str(bad.json()["detail"])
    bad = client.post("/api/jobs", json={"kind": "abstract", "params": {"concept": "PASS", "match_ids": corpus,
                                                                         "ranked_time_budget_s": -1}})
    assert bad.status_code == 422 and "ranked_time_budget_s" in str(bad.json()["detail"])
    bad = client.post("/api/jobs", json={"kind": "abstract", "params": {"concept": "PASS", "match_ids": [999]}})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "params", "match_ids"]
    assert "match 999 not found" in bad.json()["detail"][0]["msg"]


def test_primitives_api_measures_once_and_serves_csv(client, worker, corpus):
    ids = ",".join(map(str, corpus[:2]))
    assert client.get("/api/primitives", params={"match_ids": ids, "concept": "PASS"}).status_code == 404
    made = client.post("/api/primitives", json={"match_ids": corpus[:2], "concept": "PASS"})
    assert made.status_code == 202, made.text
    assert wait_for(client, made.json()["job"]["id"], lambda d: d["status"] in TERMINAL,
                    timeout=180)["status"] == "succeeded"
    first = client.get("/api/primitives", params={"match_ids": ids, "concept": "PASS", "limit": 5})
    assert first.status_code == 200, first.text
    d = first.json()
    assert d["cached"] is True and d["total"] == d["summary"]["primitives"] and len(d["rows"]) == 5
    assert d["aliases"][0] == "x1" and d["variables"][0] == "pass_duration"
    again = client.get("/api/primitives", params={"match_ids": ids, "concept": "PASS", "limit": 5}).json()
    assert again["cached"] is True and again["rows"] == d["rows"]
    csv = client.get("/api/primitives.csv", params={"match_ids": ids, "concept": "PASS", "aliases": True})
    assert csv.headers["content-type"].startswith("text/csv")
    lines = csv.text.strip().splitlines()
    assert len(lines) == d["total"] + 1 and "x99" in lines[0].split(",")
    assert client.get("/api/primitives", params={"match_ids": "1,x"}).status_code == 422
    assert client.get("/api/primitives", params={"match_ids": ids, "concept": "DRIBBLE"}).status_code == 422


def test_cli_runs_the_abstraction_on_all_stored_matches(client, worker, corpus, env):
    import json
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "matchlab", "jobs", "run", "abstract", "--all-matches",
                        "-p", "concept=PASS", "--wait", "--json"], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["status"] == "succeeded" and d["params"]["match_ids"] == corpus
    run = client.get(f"/api/analyses/{d['result']['run_id']}").json()
    assert run["match_ids"] == corpus
    assert run["validation"]["thesis_protocol"]["best_single"] == d["result"]["validation"]["thesis_protocol"]["best_single"]
    assert run["validation"]["nested"]["n_test"] == d["result"]["validation"]["nested"]["n_test"]
