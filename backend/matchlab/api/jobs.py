"""Submitting a job from a route (``POST /api/jobs`` and its shortcut ``POST /api/analyses``):
its own transaction, a 422 naming the bad parameter, then the queue."""

from __future__ import annotations

from typing import Any

from fastapi import HTTPException
from fastapi.responses import JSONResponse

from matchlab.api.schemas import JobOut
from matchlab.jobs import service
from matchlab.jobs.kinds import UnknownJobKind
from matchlab.settings import Settings
from matchlab.store.db import session_scope


def queue_job(settings: Settings, kind: str, params: dict[str, Any], *, reuse: bool = True) -> JSONResponse:
    """201 with the new job, or 200 with an identical earlier one (reused)."""
    # Own transaction: the job row must be committed before a worker can see its id.
    try:
        with session_scope(settings.resolved_database_url) as s:
            job, reused = service.submit(s, settings, kind, params, reuse=reuse)
            out = JobOut.from_row(job, reused=reused)
    except UnknownJobKind as exc:
        raise HTTPException(422, str(exc)) from None
    except service.JobParamsError as exc:
        raise HTTPException(422, [{"loc": ["body", "params", *e.get("loc", [])], "msg": e.get("msg"),
                                   "type": e.get("type")} for e in exc.errors] or str(exc)) from None
    if not reused:
        service.dispatch(settings, job)
    return JSONResponse(out.model_dump(mode="json"), status_code=200 if reused else 201)
