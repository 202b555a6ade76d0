"""Primitives × variables of a concept over stored matches (what `matchlab primitives` writes),
measured once and then read from the store.

``match_ids`` name each match once (duplicates are dropped) and at most
``MATCHLAB_MAX_IDS_PER_REQUEST`` of them; a measurement not stored yet over more than
``MATCHLAB_MAX_SYNC_MATCHES`` matches is not computed while the request waits: the answer is a
202 with the ``measure`` job that stores it, after which the same request answers at once.
(Issue 15, case 1: one id repeated 5000 times held the database for 30 minutes.)"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import JSONResponse, PlainTextResponse
from pydantic import BaseModel, Field

from matchlab.api.deps import Offset, SessionDep, SettingsDep
from matchlab.api.jobs import work_as_job
from matchlab.api.routes.matches import cached_match
from matchlab.services.measurements import measurement_for, stored_measurement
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


def _measure(request: Request, session, settings, match_ids: str, concept: str, each: bool | None):
    """(measurement, cached), or a 202 answer when it is not stored and too large to wait for."""
    ids = match_id_list(match_ids, settings.max_ids_per_request)
    for i in ids:
        match_store.get_match_row(session, i)  # 404 for an id no match has, before any work
    stored = stored_measurement(session, ids, concept, each=each)
    if stored is not None:
        return stored, True
    if len(ids) > settings.max_sync_matches:
        return work_as_job(settings, "measure", {"match_ids": ids, "concept": concept, "each": each},
                           f"measuring {len(ids)} matches is more than a request waits for "
                           f"(MATCHLAB_MAX_SYNC_MATCHES={settings.max_sync_matches})"), False
    return measurement_for(session, ids, concept, each=each, load=lambda i: cached_match(request, session, i))


LARGE = {202: {"description": "not measured yet and too large to wait for: the `measure` job (`job`) stores it; "
                             "send the request again when it has succeeded"},
         404: {"description": "no match has one of these ids"},
         422: {"description": "bad ids, more than MATCHLAB_MAX_IDS_PER_REQUEST, or an unknown concept"}}


@router.get("", response_model=PrimitivesOut, responses=LARGE)
def get_primitives(request: Request, session: SessionDep, settings: SettingsDep, match_ids: MatchIds,
                   concept: str = "PASS", each: bool | None = None, offset: Offset = 0,
                   limit: Annotated[int, Query(ge=1, le=5000)] = 500):
    m, cached = _measure(request, session, settings, match_ids, concept, each)
    if isinstance(m, JSONResponse):
        return m
    rows = m.rows()
    return PrimitivesOut(cached=cached, summary=m.summary(), variables=list(m.variables), aliases=list(m.aliases),
                         rows=rows[offset:offset + limit], total=len(rows), offset=offset, limit=limit)


@router.get(".csv", response_class=PlainTextResponse, responses={200: {"content": {"text/csv": {}}}, **LARGE})
def get_primitives_csv(request: Request, session: SessionDep, settings: SettingsDep, match_ids: MatchIds,
                       concept: str = "PASS", each: bool | None = None, aliases: bool = False):
    m, _ = _measure(request, session, settings, match_ids, concept, each)
    if isinstance(m, JSONResponse):
        return m
    name = m.concept.lower().replace(" ", "-")
    return PlainTextResponse(m.to_csv(aliases=aliases), media_type="text/csv",
                             headers={"Content-Disposition": f'attachment; filename="{name}-primitives.csv"'})
