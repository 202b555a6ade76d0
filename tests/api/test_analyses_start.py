"""POST /api/analyses takes the abstract job's own model: a bad field is a 422 naming it, a good
body queues the job with exactly those parameters (the settings' defaults for the rest)."""

from factories import rcg_bytes

AUTH = {"Authorization": "Bearer test-token"}


def test_a_bad_field_is_a_422_naming_it(client):
    r = client.post("/api/analyses", json={"match_ids": [1], "concept": "DANCING"}, headers=AUTH)
    assert r.status_code == 422
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "concept"] and "DANCING" in err["msg"]
    r = client.post("/api/analyses", json={"concept": "PASS"}, headers=AUTH)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "match_ids"]


def test_a_good_body_queues_the_abstract_job(client):
    ids = [client.post("/api/matches", files={"file": (f"f{n}.rcg", rcg_bytes(frames=n), "application/octet-stream")},
                       headers=AUTH).json()["match"]["id"] for n in (5, 6)]
    body = {"match_ids": [ids[1], ids[0], ids[1]], "concept": "in home", "top": 7}
    r = client.post("/api/analyses", json=body, headers=AUTH)
    assert r.status_code == 201, r.text
    job = r.json()
    assert job["kind"] == "abstract"
    assert job["params"]["match_ids"] == [ids[1], ids[0]] and job["params"]["concept"] == "IN HOME"
    assert job["params"]["top"] == 7 and job["params"]["n_train"] == 25  # the settings' default (§4.3.4: 25 + 25)
