"""Jobs: submit (validated per kind), list, inspect, cancel, and a live progress stream (SSE)."""

from __future__ import annotations

import asyncio
import json
from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Request, status
from fastapi.responses import StreamingResponse

from matchlab.api.connections import StreamSlot
from matchlab.api.deps import Offset, SessionDep, SettingsDep, WriteSessionDep, WriteTokenDep
from matchlab.api.jobs import ClientDep, queue_job
from matchlab.api.schemas import JobIn, JobOut, KindOut
from matchlab.jobs import service
from matchlab.jobs.kinds import all_kinds, load_kinds
from matchlab.jobs.runner import TERMINAL
from matchlab.store import jobs as job_store
from matchlab.store.db import read_scope

router = APIRouter(prefix="/api/jobs", tags=["jobs"])


@router.get("/kinds", response_model=list[KindOut])
def list_kinds(settings: SettingsDep):
    load_kinds(settings.job_modules)
    return [KindOut(name=k.name, description=k.description, time_limit_s=k.time_limit_s,
                    params_schema=k.params.model_json_schema()) for k in all_kinds()]


@router.post("", response_model=JobOut, status_code=status.HTTP_201_CREATED,
             responses={200: {"model": JobOut, "description": "an identical job already exists (reused)"},
                        422: {"description": "unknown kind, invalid parameters, or over the kind's cost caps (the estimate and the setting that raises the cap are named)"},
                        429: {"description": "the client has as many jobs queued or running as its quota"}})
def submit_job(body: JobIn, settings: SettingsDep, client: ClientDep):
    return queue_job(settings, body.kind, body.params, reuse=body.reuse, client=client)


@router.get("", response_model=list[JobOut])
def list_jobs(
    session: SessionDep,
    status_: Annotated[str | None, Query(alias="status")] = None,
    kind: str | None = None,
    offset: Offset = 0,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
):
    return [JobOut.from_row(j) for j in job_store.list_jobs(session, status=status_, kind=kind, offset=offset, limit=limit)]


@router.get("/{job_id}", response_model=JobOut)
def get_job(job_id: int, session: SessionDep):
    return JobOut.from_row(job_store.get_job(session, job_id))


@router.delete("/{job_id}", response_model=JobOut)
def cancel_job(job_id: int, session: WriteSessionDep, _: WriteTokenDep):
    job = service.cancel(session, job_id)
    session.flush()
    return JobOut.from_row(job)


@router.get("/{job_id}/events", responses={200: {"content": {"text/event-stream": {}}},
                                          429: {"description": "too many open streams (per client or in all)"}})
async def job_events(job_id: int, request: Request, settings: SettingsDep):
    """Server-sent events: one `progress` event whenever status/progress/message change, ending
    with the terminal state."""
    # the refusal first: it costs nothing, and a flood of requests must not each read the database
    slot = StreamSlot(request)
    if slot.refused:
        raise HTTPException(status.HTTP_429_TOO_MANY_REQUESTS, slot.refused)
    url = settings.resolved_database_url
    def exists() -> None:
        with read_scope(url) as s:
            job_store.get_job(s, job_id)

    try:
        await asyncio.to_thread(exists)  # not on the event loop: a flood of these would hold it
    except BaseException:
        slot.release()
        raise

    def snapshot() -> dict:
        with read_scope(url) as s:
            return JobOut.from_row(job_store.get_job(s, job_id)).model_dump(mode="json")

    async def stream():
        last = None
        try:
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
        finally:
            slot.release()

    return StreamingResponse(stream(), media_type="text/event-stream", headers={"Cache-Control": "no-cache"})
