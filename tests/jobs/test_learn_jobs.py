"""The learn job through a real worker: progress per generation, the run stored and linked to
the job that made it."""

from __future__ import annotations

from conftest import wait_for


def test_learn_job_stores_a_linked_learn_run(client, worker):
    r = client.post("/api/jobs", json={"kind": "learn", "params": {
        "generations": 2, "matches": 2, "minutes": 0.2, "seed": 0, "held_out_seeds": [9101]}})
    assert r.status_code == 201, r.text
    job_id = r.json()["id"]
    # progress names the generation while it plays
    seen = wait_for(client, job_id, lambda d: "generation 2/2" in (d["message"] or "")
                    or d["status"] in ("succeeded", "failed", "cancelled"), timeout=300)
    done = wait_for(client, job_id, lambda d: d["status"] in ("succeeded", "failed", "cancelled"), timeout=300)
    assert done["status"] == "succeeded", done.get("traceback")
    assert "generation 2/2" in (seen["message"] or "") or seen["status"] == "succeeded"
    res = done["result"]
    run = client.get(f"/api/learn/runs/{res['learn_run_id']}").json()
    assert run["settings"]["generations"] == 2 and run["learnt"]["spec"] == res["learnt"]
    played = [lk for lk in run["links"] if lk["kind"] == "match"]
    assert [lk["seed"] for lk in played] == [0, 1, 2, 3]
    assert [m["match_id"] for g in run["generations"] for m in g["matches"]] == [lk["match_id"] for lk in played]
    assert res["held_out"]["seeds"] == [9101]
    listed = client.get("/api/learn/runs").json()
    assert listed[0]["id"] == res["learn_run_id"] and listed[0]["job_id"] == job_id


def test_learn_parameters_are_checked(client):
    for params, text in (({"held_out_seeds": [0]}, "also seed learning matches"), ({"start": "stored:x"}, "unknown strategy"),
                         ({"minutes": 0}, "greater than 0")):
        r = client.post("/api/jobs", json={"kind": "learn", "params": params})
        assert r.status_code == 422 and text in str(r.json()["detail"]), (params, r.text)
