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
    out, reused = submit_job(settings, kind, params, reuse=reuse)
    return JSONResponse(out.model_dump(mode="json"), status_code=200 if reused else 201)


def work_as_job(settings: Settings, kind: str, params: dict[str, Any], what: str) -> JSONResponse:
    """202 for a request whose answer is too much work to wait for: the job that computes and
    stores it (the same request answers at once when it has succeeded)."""
    out, _ = submit_job(settings, kind, params)
    body = {"detail": f"{what}: queued as job {out.id} ({kind}); follow /api/jobs/{out.id} and send this request "
                      "again when it has succeeded", "job": out.model_dump(mode="json")}
    return JSONResponse(body, status_code=202, headers={"Location": f"/api/jobs/{out.id}", "Retry-After": "2"})


def submit_job(settings: Settings, kind: str, params: dict[str, Any], *, reuse: bool = True) -> tuple[JobOut, bool]:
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
    return out, reused
