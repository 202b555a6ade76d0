"""Jobs: submit (validated per kind), list, inspect, cancel, and a live progress stream (SSE)."""

from __future__ import annotations

import asyncio
import json
from datetime import datetime
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Query, Request, status
from fastapi.responses import JSONResponse, StreamingResponse
from pydantic import BaseModel, Field

from matchlab.api.deps import Offset, SessionDep, SettingsDep
from matchlab.jobs import service
from matchlab.jobs.kinds import UnknownJobKind, all_kinds, load_kinds
from matchlab.jobs.runner import TERMINAL
from matchlab.store.db import session_scope
from matchlab.store.models import JobRow

router = APIRouter(prefix="/api/jobs", tags=["jobs"])


class JobIn(BaseModel):
    kind: str = Field(description="see GET /api/jobs/kinds")
    params: dict[str, Any] = Field(default_factory=dict)
    reuse: bool = Field(default=True, description="return an identical earlier job instead of re-running")


class JobOut(BaseModel):
    id: int
    kind: str
    params: dict
    status: str
    progress: float
    message: str
    attempts: int
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None
    error: str | None
    traceback: str | None
    result: dict | None
    reused: bool = False

    @classmethod
    def from_row(cls, j: JobRow, *, reused: bool = False) -> "JobOut":
        return cls(id=j.id, kind=j.kind, params=json.loads(j.params_json), status=j.status, progress=j.progress,
                   message=j.message, attempts=j.attempts, created_at=j.created_at, started_at=j.started_at,
                   finished_at=j.finished_at, error=j.error, traceback=j.traceback,
                   result=json.loads(j.result_json) if j.result_json else None, reused=reused)


class KindOut(BaseModel):
    name: str
    description: str
    time_limit_s: float
    params_schema: dict


@router.get("/kinds", response_model=list[KindOut])
def list_kinds(settings: SettingsDep):
    load_kinds(settings.job_modules)
    return [KindOut(name=k.name, description=k.description, time_limit_s=k.time_limit_s,
                    params_schema=k.params.model_json_schema()) for k in all_kinds()]


@router.post("", response_model=JobOut, status_code=status.HTTP_201_CREATED,
             responses={200: {"model": JobOut, "description": "an identical job already exists (reused)"},
                        422: {"description": "unknown kind or invalid parameters"}})
def submit_job(body: JobIn, settings: SettingsDep):
    # Own transaction: the job row must be committed before a worker can see its id.
    try:
        with session_scope(settings.resolved_database_url) as s:
            job, reused = service.submit(s, settings, body.kind, body.params, reuse=body.reuse)
            out = JobOut.from_row(job, reused=reused)
    except UnknownJobKind as exc:
        raise HTTPException(422, str(exc)) from None
    except service.JobParamsError as exc:
        raise HTTPException(422, [{"loc": ["body", "params", *e.get("loc", [])], "msg": e.get("msg"),
                                   "type": e.get("type")} for e in exc.errors] or str(exc)) from None
    if not reused:
        service.dispatch(settings, job)
    return JSONResponse(out.model_dump(mode="json"), status_code=200 if reused else 201)


@router.get("", response_model=list[JobOut])
def list_jobs(
    session: SessionDep,
    status_: Annotated[str | None, Query(alias="status")] = None,
    kind: str | None = None,
    offset: Offset = 0,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
):
    return [JobOut.from_row(j) for j in service.list_jobs(session, status=status_, kind=kind, offset=offset, limit=limit)]


@router.get("/{job_id}", response_model=JobOut)
def get_job(job_id: int, session: SessionDep):
    return JobOut.from_row(service.get_job(session, job_id))


@router.delete("/{job_id}", response_model=JobOut)
def cancel_job(job_id: int, session: SessionDep):
    job = service.cancel(session, job_id)
    session.flush()
    return JobOut.from_row(job)


@router.get("/{job_id}/events", responses={200: {"content": {"text/event-stream": {}}}})
async def job_events(job_id: int, request: Request, settings: SettingsDep):
    """Server-sent events: one `progress` event whenever status/progress/message change, ending
    with the terminal state."""
    url = settings.resolved_database_url
    with session_scope(url) as s:
        service.get_job(s, job_id)

    def snapshot() -> dict:
        with session_scope(url) as s:
            return JobOut.from_row(service.get_job(s, job_id)).model_dump(mode="json")

    async def stream():
        last = None
        while True:
            if await request.is_disconnected():
                return
            snap = await asyncio.to_thread(snapshot)
            key = (snap["status"], snap["progress"], snap["message"])
            if key != last:
                last = key
                yield f"event: progress\ndata: {json.dumps(snap)}\n\n"
            if snap["status"] in TERMINAL:
                return
            await asyncio.sleep(0.25)

    return StreamingResponse(stream(), media_type="text/event-stream", headers={"Cache-Control": "no-cache"})
