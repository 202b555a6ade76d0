"""Primitives × variables of a concept over stored matches (what `matchlab primitives` writes),
measured once and then read from the store."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import PlainTextResponse
from pydantic import BaseModel, Field

from matchlab.api.deps import Offset, SessionDep
from matchlab.api.routes.matches import cached_match
from matchlab.services.measurements import measurement_for

router = APIRouter(prefix="/api/primitives", tags=["primitives"])

MatchIds = Annotated[str, Query(description="comma-separated stored match ids, e.g. 1,2,3")]


class PrimitivesOut(BaseModel):
    cached: bool
    summary: dict = Field(description="concept, counts, input hash, successes for PASS")
    variables: list[str]
    aliases: list[str] = Field(description="the thesis's numbers (x1, x2, ...) of the variables")
    rows: list[dict] = Field(description="one per primitive: match, team, frames, outcome, then every variable")
    total: int
    offset: int
    limit: int


def _ids(raw: str) -> list[int]:
    try:
        ids = [int(x) for x in raw.split(",") if x.strip()]
    except ValueError:
        raise HTTPException(422, f"match_ids must be comma-separated integers, got {raw!r}") from None
    if not ids:
        raise HTTPException(422, "match_ids must name at least one match")
    return ids


def _measure(request: Request, session, match_ids: str, concept: str, each: bool | None):
    ids = _ids(match_ids)
    return measurement_for(session, ids, concept, each=each, load=lambda i: cached_match(request, session, i))


@router.get("", response_model=PrimitivesOut)
def get_primitives(request: Request, session: SessionDep, match_ids: MatchIds, concept: str = "PASS",
                   each: bool | None = None, offset: Offset = 0,
                   limit: Annotated[int, Query(ge=1, le=5000)] = 500):
    m, cached = _measure(request, session, match_ids, concept, each)
    rows = m.rows()
    return PrimitivesOut(cached=cached, summary=m.summary(), variables=list(m.variables), aliases=list(m.aliases),
                         rows=rows[offset:offset + limit], total=len(rows), offset=offset, limit=limit)


@router.get(".csv", response_class=PlainTextResponse, responses={200: {"content": {"text/csv": {}}}})
def get_primitives_csv(request: Request, session: SessionDep, match_ids: MatchIds, concept: str = "PASS",
                       each: bool | None = None, aliases: bool = False):
    m, _ = _measure(request, session, match_ids, concept, each)
    name = m.concept.lower().replace(" ", "-")
    return PlainTextResponse(m.to_csv(aliases=aliases), media_type="text/csv",
                             headers={"Content-Disposition": f'attachment; filename="{name}-primitives.csv"'})
