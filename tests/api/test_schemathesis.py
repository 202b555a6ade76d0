"""The API fuzzed against its own OpenAPI schema by schemathesis, in CI, against a served instance
with data (a stored match, finished jobs, an analysis run and a game): no request may get a 5xx.

A bounded run (a few examples per operation, a fixed seed) that takes well under a minute;
docs/DEVELOPING.md gives the longer run to do after changing routes.
"""

from __future__ import annotations

import json
import subprocess
import sys


from servers import LiveServer
from factories import rcg_bytes

def _seed(url: str, settings) -> dict:
    """A match, an analyse-match and an stpg-game job run to the end, an analysis run and its hub."""
    import httpx

    from matchlab.jobs.runner import execute
    from matchlab.store.db import write_scope
    from matchlab.store.models import AnalysisRunRow, HubRow

    with httpx.Client(base_url=url, timeout=60) as h:
        match_id = h.post("/api/matches", files={"file": ("tiny.rcg", rcg_bytes(frames=8), "x")}).json()["match"]["id"]
        jobs = [h.post("/api/jobs", json={"kind": "analyse-match", "params": {"match_id": match_id}}).json()["id"],
                h.post("/api/jobs", json={"kind": "stpg-game", "params": {"width": 6, "height": 6}}).json()["id"]]
    for job_id in jobs:
        assert execute(job_id, settings.resolved_database_url) == "succeeded"
    with write_scope(settings.resolved_database_url) as s:
        run = AnalysisRunRow(concept="PASS", params_json="{}", input_hash="seed", match_ids_json=json.dumps([match_id]),
                             summary_json=json.dumps({"classes": {"names": ["x1"], "significant": [], "common": [],
                                                                  "global_mean": [0.0], "desirable_mean": [0.0],
                                                                  "undesirable_mean": [0.0]}}), n_hubs=1)
        s.add(run)
        s.flush()
        s.add(HubRow(run_id=run.id, size=1, support=1, rectangle_number=1, variables_json='["x1"]',
                     relations_json='[">"]'))
        run_id = run.id
    return {"match_id": match_id, "job_id": jobs[0], "run_id": run_id}


def test_no_request_gets_a_server_error(settings, tmp_path):
    settings.parse_workers = 1
    with LiveServer(settings) as live:
        ids = _seed(live.url, settings)
        (tmp_path / "schemathesis.toml").write_text(
            "[parameters]\n" + "".join(f"{k} = {v}\n" for k, v in ids.items()) + 'name = "replay-1"\n')
        run = subprocess.run(
            [sys.executable, "-m", "schemathesis.cli", "run", f"{live.url}/openapi.json", "--checks",
             "not_a_server_error", "--max-examples", "12", "--phases", "examples,coverage,fuzzing", "--seed", "15",
             "--header", "Authorization: Bearer test-token", "--workers", "2", "--no-color",
             "--suppress-health-check", "all", "--request-timeout", "60"],
            cwd=tmp_path, capture_output=True, text=True, timeout=240)
    out = run.stdout + run.stderr
    assert "not_a_server_error" in out or "passed" in out.lower(), out[-3000:]
    assert run.returncode == 0, out[-5000:]
