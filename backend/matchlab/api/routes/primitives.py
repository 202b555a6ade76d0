"""Primitives × variables of a concept over stored matches (what `matchlab primitives` writes):
measured by ``POST /api/primitives`` (the ``measure`` job), then read by ``GET``.

A GET never starts work (a page of another site can embed one): a measurement not stored yet
answers 404 saying how to make it, 409 while its job runs. ``match_ids`` name each match once
(duplicates are dropped) and at most ``MATCHLAB_MAX_IDS_PER_REQUEST`` of them."""

from __future__ import annotations

import json
from typing import Annotated

from fastapi import APIRouter, HTTPException, Query
from fastapi.responses import JSONResponse, PlainTextResponse
from pydantic import BaseModel, Field

from matchlab.api.deps import Offset, SessionDep, SettingsDep
from matchlab.api.jobs import ClientDep, pending_job, work_as_job
from matchlab.services.measurements import stored_measurement
from matchlab.store import matches as match_store

router = APIRouter(prefix="/api/primitives", tags=["primitives"])

MatchIds = Annotated[str, Query(max_length=1 << 17, description="comma-separated stored match ids, e.g. 1,2,3 "
                                                              "(each counted once)")]


class PrimitivesOut(BaseModel):
    cached: bool
    summary: dict = Field(description="concept, counts, input hash, successes for PASS")
    variables: list[str]
    aliases: list[str] = Field(description="the thesis's numbers (x1, x2, ...) of the variables")
    rows: list[dict] = Field(description="one per primitive: match, team, frames, outcome, then every variable")
    total: int
    offset: int
    limit: int


def match_id_list(raw: str, limit: int) -> list[int]:
    """Comma-separated ids, each once, in order; 422 beyond ``limit`` distinct ids."""
    parts = [x for x in raw.split(",") if x.strip()]
    if len(parts) > 100 * limit:  # more than any de-duplication brings under the limit
        raise HTTPException(422, f"match_ids names {len(parts)} ids; at most {limit} (MATCHLAB_MAX_IDS_PER_REQUEST)")
    try:
        ids = list(dict.fromkeys(int(x) for x in parts))
    except ValueError:
        raise HTTPException(422, f"match_ids must be comma-separated integers, got {raw[:80]!r}") from None
    if not ids:
        raise HTTPException(422, "match_ids must name at least one match")
    if len(ids) > limit:
        raise HTTPException(422, f"match_ids names {len(ids)} matches; at most {limit} (MATCHLAB_MAX_IDS_PER_REQUEST)")
    return ids


class MeasureIn(BaseModel):
    match_ids: list[int] = Field(min_length=1, max_length=1000, description="stored match ids (each counted once)")
    concept: str = "PASS"
    each: bool | None = None


def _ids(session, settings, raw: str) -> list[int]:
    ids = match_id_list(raw, settings.max_ids_per_request)
    for i in ids:
        match_store.get_match_row(session, i)  # 404 for an id no match has
    return ids


def _stored(session, settings, match_ids: str, concept: str, each: bool | None):
    """The stored measurement, or a 404/409 saying how to make it."""
    ids = _ids(session, settings, match_ids)
    stored = stored_measurement(session, ids, concept, each=each)
    if stored is not None:
        return stored
    params = {"match_ids": ids, "concept": concept, "each": each}
    job = pending_job(session, settings, "measure", params)
    if job is not None:
        raise HTTPException(409, f"being measured by job {job.id} ({job.status}): follow /api/jobs/{job.id} and ask "
                                 "again when it has succeeded")
    raise HTTPException(404, "not measured yet: POST /api/primitives with " + json.dumps(params)
                        + " measures it (a job), then GET again")


LARGE = {404: {"description": "no match has one of these ids, or not measured yet (POST /api/primitives makes it)"},
         409: {"description": "being measured (its job is named)"},
         422: {"description": "bad ids, more than MATCHLAB_MAX_IDS_PER_REQUEST, or an unknown concept"}}


@router.post("", status_code=202, responses={200: {"description": "measured already: GET it"},
                                             202: {"description": "the `measure` job (`job`) measures and stores it"},
                                             **LARGE})
def measure(body: MeasureIn, session: SessionDep, settings: SettingsDep, client: ClientDep):
    ids = _ids(session, settings, ",".join(str(i) for i in body.match_ids))
    if stored_measurement(session, ids, body.concept, each=body.each) is not None:
        return JSONResponse({"detail": "measured already: GET /api/primitives", "ready": True})
    return work_as_job(settings, "measure", {"match_ids": ids, "concept": body.concept, "each": body.each},
                       f"measuring {body.concept} over {len(ids)} matches", client=client)


@router.get("", response_model=PrimitivesOut, responses=LARGE)
def get_primitives(session: SessionDep, settings: SettingsDep, match_ids: MatchIds,
                   concept: str = "PASS", each: bool | None = None, offset: Offset = 0,
                   limit: Annotated[int, Query(ge=1, le=5000)] = 500):
    m, cached = _stored(session, settings, match_ids, concept, each), True
    rows = m.rows()
    return PrimitivesOut(cached=cached, summary=m.summary(), variables=list(m.variables), aliases=list(m.aliases),
                         rows=rows[offset:offset + limit], total=len(rows), offset=offset, limit=limit)


@router.get(".csv", response_class=PlainTextResponse, responses={200: {"content": {"text/csv": {}}}, **LARGE})
def get_primitives_csv(session: SessionDep, settings: SettingsDep, match_ids: MatchIds,
                       concept: str = "PASS", each: bool | None = None, aliases: bool = False):
    m = _stored(session, settings, match_ids, concept, each)
    name = m.concept.lower().replace(" ", "-")
    return PlainTextResponse(m.to_csv(aliases=aliases), media_type="text/csv",
                             headers={"Content-Disposition": f'attachment; filename="{name}-primitives.csv"'})
