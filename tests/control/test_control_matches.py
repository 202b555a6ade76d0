"""Controlled simulated matches end to end: the controller drives a simulated team, the match is
scored as Table 5.6 scores it, stored with its control track, served by the API, replayed with the
overlay; a strategy is made from a stored analysis's hub; the CLI speaks the lab's interface."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from fastapi.testclient import TestClient

from matchlab.api.app import create_app
from matchlab.control import builtin
from matchlab.services import control
from matchlab.settings import Settings
from matchlab.sim.match import MatchConfig
from matchlab.store.db import session_scope, upgrade
from matchlab.teams.spec import StrategySpec


@pytest.fixture(scope="module")
def played():
    """Strategy 3 (ours) against the role-based team: 0.25 min, 470 frames."""
    return control.play(builtin(3), control.METHODS["ours"], MatchConfig(away="role", minutes=0.25, seed=2))


@pytest.fixture()
def db(tmp_path):
    url = f"sqlite:///{tmp_path / 'db.sqlite'}"
    upgrade(url)
    return url


def test_a_controlled_match_is_scored_on_its_frames_in_play(played):
    m = played.match
    assert m.meta.team_names == ("strategy-3", "role") and m.n_frames == 470
    live = control.play_on(m)
    assert 150 < live.sum() < m.n_frames  # the kick-off (and any goal's pause) is the referee's, not in play
    track = played.track
    assert track.targets.shape == (m.n_frames, 5, 2) and np.isfinite(track.targets[live]).all()
    assert set(track.plays[live]) <= {"IN HOME", "IN AWAY"}
    # the evaluation is recomputed from the match alone: the robots' recorded positions
    again = control.evaluate(builtin(3), m)
    assert [r.to_dict() for r in again] == [r.to_dict() for r in played.reproduction]
    assert sum(r.frames for r in again) == int(live.sum())
    s = played.summary()
    assert s["method"] == "exact+segments+hysteresis" and s["controller_errors"] == 0
    assert s["targets_met_pct"] > 90  # what the controller asked for was right nearly always
    home = next(r for r in played.reproduction if r.play == "IN HOME")
    assert home.frames_reproduced > 28.7  # above the thesis's Simurosot figure for strategy 3 IN HOME
    assert json.loads(played.sim.data.decode().splitlines()[0])["meta"]["control"]["strategy"]["name"] == "strategy 3"


def test_stored_with_its_track_served_and_replayed_with_the_overlay(played, db, tmp_path):
    with session_scope(db) as s:
        match_id, created = control.store(s, played)
        again, created_again = control.store(s, played)
    assert created and not created_again and again == match_id
    with session_scope(db) as s:
        strategy, track, summary = control.load_track(s, match_id)
    assert strategy == builtin(3) and np.allclose(track.targets, played.track.targets, equal_nan=True, atol=1e-6)
    assert summary["reproduction"] == played.summary()["reproduction"]

    from matchlab.viewer.feeds import ReplayFeed
    from matchlab.viewer.library import MatchLibrary

    feed = ReplayFeed(MatchLibrary(db).load(match_id))
    feed.playback.seek(200)
    frame = feed.frame()
    assert frame.control["strategy"] == "strategy 3" and frame.control["play"] in ("IN HOME", "IN AWAY")
    assert len(frame.control["regions"]) == len(builtin(3).play(frame.control["play"]).requirements)
    assert np.allclose(frame.targets[0], track.targets[200], atol=1e-6) and np.isnan(frame.targets[1]).all()

    settings = Settings(data_dir=tmp_path / "var", database_url=db, token="t")
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as client:
        r = client.get(f"/api/control/matches/{match_id}")
        assert r.status_code == 200 and r.json()["summary"]["strategy"] == "strategy 3"
        assert client.get("/api/control/matches/999").status_code == 404
        specs = [x["spec"] for x in client.get("/api/control/strategies").json()]
        assert specs[:5] == ["1", "2", "3", "4", "5"]
        bad = client.post("/api/control/strategies", json={"hubs": [{"analysis": 1, "hub": 1}]})
        assert bad.status_code == 404 and "analysis run 1 not found" in bad.json()["detail"]


def test_a_strategy_from_a_stored_analysis_hub(shared_rcg, db, tmp_path):
    from matchlab.io import read_match
    from matchlab.services.abstraction import AbstractionSettings, abstract, store_run
    from matchlab.store import matches as match_store

    log = next(p for p in shared_rcg if p.name.startswith("m04_"))  # 4-5: one winner, one loser
    m = read_match(log)
    result = abstract([m], AbstractionSettings(concept="IN HOME", validate=False))
    with session_scope(db) as s:
        row, _ = match_store.add_match(s, m, name=log.name)
        run_id = store_run(s, result, [row.id])
    settings = Settings(data_dir=tmp_path / "var", database_url=db, token="t")
    with TestClient(create_app(settings), base_url="http://127.0.0.1") as client:
        hubs = client.get(f"/api/analyses/{run_id}/hubs?limit=200").json()["items"]
        usable = [h for h in hubs if any(v.startswith("closer_to") or v.endswith("_ball_pct") for v in h["variables"])]
        assert usable, "an IN HOME run has hubs with region variables"
        hub = usable[0]
        r = client.post("/api/control/strategies", json={"hubs": [{"analysis": run_id, "hub": hub["id"]}], "base": 2})
        assert r.status_code == 201, r.text
        st = r.json()
        home = next(p for p in st["plays"] if p["play"] == "IN HOME")
        assert home["source"] == f"analysis {run_id} hub {hub['id']}"
        # one winning team: every hub rests on one primitive, and says so wherever it is offered
        thin = ("thin evidence: the hub is shared by 1 desirable primitive (fewer than 10); it may describe a few "
                "passes or plays, not the concept (§4.7, §4.8)")
        assert hub["support"] == 1 and hub["warning"] == thin
        assert st["warnings"] == [f"IN HOME (analysis {run_id} hub {hub['id']}): {thin}"]
        assert home["notes"][0] == f"warning: {thin}"
        # §5.2: 11 a side rescaled to 5 -- every count fits a team of five, ranks only up to 5
        assert all(0 <= q["robots"] <= 5 for q in home["requirements"])
        assert all(int(q["name"].rsplit("_", 1)[1]) <= 5 for q in home["requirements"] if q["name"].startswith("closer"))
        away = next(p for p in st["plays"] if p["play"] == "IN AWAY")
        assert away["source"] == "Table 5.1 strategy 2"
        listed = client.get("/api/control/strategies").json()
        assert any(x["spec"] == st["spec"] for x in listed)
        observable = [h for h in hubs if all(v in ("passes", "primitive_frames", "home_passes") for v in h["variables"])]
        if observable:
            r = client.post("/api/control/strategies", json={"hubs": [{"analysis": run_id, "hub": observable[0]["id"]}]})
            assert r.status_code == 422 and "no variable a controller can rebuild" in r.json()["detail"]
    with session_scope(db) as s:
        assert control.resolve_strategy(StrategySpec.parse(st["spec"]), s).play("IN HOME").source == home["source"]
    p = _cli("control", "strategy", "--analysis", str(run_id), "--hub", str(hub["id"]), "--json",
             env={"MATCHLAB_DATABASE_URL": db, "MATCHLAB_DATA_DIR": str(tmp_path / "var")})
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["warnings"] == st["warnings"]
    assert f"warning: IN HOME (analysis {run_id} hub {hub['id']}): {thin}" in p.stderr


def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "matchlab", *args], capture_output=True, text=True,
                          env=dict(os.environ, **(env or {})))


def test_cli_targets_speaks_the_labs_json_lines(tmp_path):
    frames = tmp_path / "f.jsonl"
    home = [[-0.9, 0.0], [-0.5, 0.3], [-0.5, -0.3], [0.1, 0.2], [0.2, -0.4]]
    away = [[0.9, 0.0], [0.3, 0.3], [-0.2, -0.3], [-0.6, 0.5], [0.0, 0.0]]
    lines = [{"ball": [-0.3, 0.2], "home": home, "away": away},
             {"ball": [0.4, 0.1], "home": home[:2] + [None] + home[3:], "away": away}]
    frames.write_text("\n".join(json.dumps(x) for x in lines) + "\n")
    p = _cli("control", "targets", "--strategy", "3", "--frames", str(frames), "--selection", "greedy",
             "--targets", "delaunay", "--json")
    assert p.returncode == 0, p.stderr
    out = [json.loads(x) for x in p.stdout.splitlines()]
    assert [o["representative"] for o in out] == ["IN HOME", "IN AWAY"]
    assert len(out[0]["targets"]) == 5 and out[1]["targets"][2] is None  # the unseen robot holds
    assert set(out[0]["met"]) == {"x8", "x9", "x10", "x32", "x37", "x38", "x41"}
    frames.write_text(json.dumps(lines[0]) + "\nnot json\n")
    bad = _cli("control", "targets", "--strategy", "3", "--frames", str(frames), "--json")
    assert bad.returncode == 2 and "line 2: not JSON" in bad.stderr and not bad.stdout


def test_cli_match_stores_a_controlled_match(tmp_path):
    env = {"MATCHLAB_DATA_DIR": str(tmp_path / "var"), "DATABASE_URL": f"sqlite:///{tmp_path / 'c.sqlite'}"}
    p = _cli("control", "match", "--strategy", "1", "--method", "thesis", "--minutes", "0.1", "--seed", "1",
             "--store", "--json", env=env)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["method"] == "greedy+delaunay" and d["created"] and d["match_id"] == 1
    assert {r["play"] for r in d["reproduction"]} == {"IN HOME", "IN AWAY"}
    assert d["latency"]["frames"] == d["frames"] - 1  # the last frame ends the match before the teams act


def test_cli_match_takes_the_switch_zone(tmp_path):
    p = _cli("control", "match", "--strategy", "2", "--minutes", "0.05", "--switch-zone", "0.25", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["method"] == "exact+segments+hysteresis+switch0.25"
    bad = _cli("control", "match", "--strategy", "2", "--minutes", "0.05", "--switch-zone", "-1")
    assert bad.returncode == 2 and "error: --switch-zone: Input should be greater than or equal to 0" in bad.stderr
