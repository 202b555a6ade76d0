"""Learn runs (thesis Fig. 5.4 on our own matches): started as jobs (``POST /api/jobs`` with kind
``learn``), read here with what they link (matches, analysis runs, hubs, strategies)."""

from __future__ import annotations

import json

from fastapi import APIRouter, Query

from matchlab.api.deps import SessionDep
from matchlab.services import learning
from matchlab.store import learning as learn_store

router = APIRouter(prefix="/api/learn", tags=["learn"])


@router.get("/runs")
def runs(session: SessionDep, offset: int = Query(0, ge=0), limit: int = Query(50, ge=1, le=200)) -> list[dict]:
    """Learn runs, newest first: settings, goal difference per generation, the held-out figures."""
    out = []
    for r in learn_store.list_runs(session, offset=offset, limit=limit):
        rep = json.loads(r.report_json or "{}")
        out.append({"id": r.id, "created_at": r.created_at.isoformat(), "job_id": r.job_id, "opponent": r.opponent,
                    "start": r.start, "learnt": rep.get("learnt", {}).get("spec"), "settings": rep.get("settings"),
                    "generations": [{k: g.get(k) for k in ("generation", "goal_difference", "interval")}
                                    for g in rep.get("generations", [])],
                    "held_out": {k: {f: v.get(f) for f in ("goal_difference", "interval", "wins", "draws", "losses")}
                                 for k, v in rep.get("held_out", {}).items() if isinstance(v, dict)}})
    return out


@router.get("/runs/{run_id}")
def run(run_id: int, session: SessionDep) -> dict:
    """One learn run's report (generations, hubs, strategies, held-out matches) and its links."""
    return learning.load(session, run_id)
