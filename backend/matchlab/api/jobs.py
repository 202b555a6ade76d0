"""Submitting a job from a route (``POST /api/jobs``, ``POST /api/analyses``, the exports and
measurements): who submits it (its quota), its own transaction, a 422 naming the bad or too
costly parameter, a 429 over the quota, then the queue."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request
from fastapi.responses import JSONResponse

from matchlab.api.schemas import JobOut
from matchlab.api.security import given_token, require_token_when_exposed, token_matches
from matchlab.jobs import service
from matchlab.jobs.kinds import UnknownJobKind, get_kind, load_kinds
from matchlab.settings import Settings
from matchlab.store import jobs as job_store
from matchlab.store.db import session_scope


def job_client(request: Request, _: Annotated[None, Depends(require_token_when_exposed)]) -> service.Client:
    """The submitter: the owner when the request carries the admin token, else an anonymous
    client keyed by its address (loopback only: elsewhere the token is required above)."""
    h = request.headers
    if token_matches(request.app.state.token, given_token(h.get("authorization"), h.get("x-matchlab-token"))):
        return service.OWNER
    host = request.client.host if request.client else "unknown"
    return service.Client(key=f"anon:{host}", owner=False)


# Job launches: the token rules of every change (WriteTokenDep), and who launches (the quota).
ClientDep = Annotated[service.Client, Depends(job_client)]


def queue_job(settings: Settings, kind: str, params: dict[str, Any], *, reuse: bool = True,
              client: service.Client = service.OWNER) -> JSONResponse:
    """201 with the new job, or 200 with an identical earlier one (reused)."""
    out, reused = submit_job(settings, kind, params, reuse=reuse, client=client)
    return JSONResponse(out.model_dump(mode="json"), status_code=200 if reused else 201)


def work_as_job(settings: Settings, kind: str, params: dict[str, Any], what: str, *,
                client: service.Client = service.OWNER) -> JSONResponse:
    """202 for work started by a POST: the job that computes and stores it (the matching GET
    answers once it has succeeded)."""
    out, _ = submit_job(settings, kind, params, client=client)
    body = {"detail": f"{what}: job {out.id} ({kind}) makes it; follow /api/jobs/{out.id} and send the GET when "
                      "it has succeeded", "job": out.model_dump(mode="json")}
    return JSONResponse(body, status_code=202, headers={"Location": f"/api/jobs/{out.id}", "Retry-After": "2"})


def pending_job(session, settings: Settings, kind: str, params: dict[str, Any]):
    """The queued or running job that makes what these parameters name, or None."""
    load_kinds(settings.job_modules)
    k = get_kind(kind)
    p = k.params.model_validate(params)
    canonical = p.model_dump(mode="json")
    return job_store.active_job(session, service.input_hash(kind, canonical, k.inputs(session, p)))


def submit_job(settings: Settings, kind: str, params: dict[str, Any], *, reuse: bool = True,
               client: service.Client = service.OWNER) -> tuple[JobOut, bool]:
    # Own transaction: the job row must be committed before a worker can see its id.
    try:
        with session_scope(settings.resolved_database_url) as s:
            job, reused = service.submit(s, settings, kind, params, reuse=reuse, client=client)
            out = JobOut.from_row(job, reused=reused)
    except UnknownJobKind as exc:
        raise HTTPException(422, str(exc)) from None
    except service.QuotaExceeded as exc:
        raise HTTPException(429, str(exc), headers={"Retry-After": "10"}) from None
    except service.JobParamsError as exc:
        raise HTTPException(422, [{"loc": ["body", "params", *e.get("loc", [])], "msg": e.get("msg"),
                                   "type": e.get("type"), **({"estimate": e["estimate"]} if "estimate" in e else {})}
                                  for e in exc.errors] or str(exc)) from None
    if not reused:
        service.dispatch(settings, job)
    return out, reused


