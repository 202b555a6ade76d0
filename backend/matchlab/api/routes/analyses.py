"""Analyses: stored abstraction runs (thesis Fig. 4.1), paging through their hubs, and their
hypotheses and representatives. Runs are started as ``abstract`` jobs (``POST /api/analyses``
is a shortcut for ``POST /api/jobs`` with that kind)."""

from __future__ import annotations

import json
from datetime import datetime
from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response, status
from pydantic import BaseModel, Field
from sqlalchemy import asc, desc, func, select

from matchlab.api.deps import Offset, SessionDep, SettingsDep, TokenDep
from matchlab.errors import NotFoundError
from matchlab.store import crud
from matchlab.store.models import AnalysisRunRow, HubRow, RepresentativeRow

router = APIRouter(prefix="/api/analyses", tags=["analyses"])

SORTS = {"rectangle": HubRow.rectangle_number, "specificity": HubRow.specificity, "broadness": HubRow.broadness,
         "support": HubRow.support, "size": HubRow.size}


class RunSummary(BaseModel):
    id: int
    concept: str
    created_at: datetime
    job_id: int | None
    match_ids: list[int]
    primitives: int
    desirable: int
    undesirable: int
    variables: int
    significant: int
    common: int
    hubs: int = Field(description="maximal (closed) hubs stored")
    validation: dict | None


class RunDetail(RunSummary):
    params: dict
    report: dict = Field(description="significant / common variables, top hubs, validation, chance (Fig. 4.16)")


class HubOut(BaseModel):
    id: int
    source: str
    size: int
    support: int
    undesirable: int | None
    specificity: float | None
    broadness: float | None
    rectangle_number: int
    variables: list[str]
    relations: list[str]
    thresholds: list[float | None]


class HubPage(BaseModel):
    items: list[HubOut]
    total: int
    offset: int
    limit: int


class RepresentativeOut(BaseModel):
    id: int
    kind: str
    name: str
    payload: dict


def _run(session, run_id: int) -> AnalysisRunRow:
    run = crud.get_row(session, AnalysisRunRow, run_id)
    if run is None:
        raise NotFoundError(f"analysis run {run_id} not found")
    return run


def _summary(r: AnalysisRunRow) -> dict:
    report = json.loads(r.summary_json)
    v = report.get("validation")
    return {"id": r.id, "concept": r.concept, "created_at": r.created_at, "job_id": r.job_id,
            "match_ids": json.loads(r.match_ids_json), "primitives": r.n_primitives, "desirable": r.n_desirable,
            "undesirable": r.n_undesirable, "variables": r.n_variables, "significant": r.n_significant,
            "common": r.n_common, "hubs": r.n_hubs,
            "validation": None if not v else {k: v.get(k) for k in ("best_single", "best_pair", "best_triple", "sign_test_p")}}


@router.get("", response_model=list[RunSummary])
def list_runs(session: SessionDep, concept: str | None = None,
              offset: Offset = 0, limit: Annotated[int, Query(ge=1, le=500)] = 50):
    q = select(AnalysisRunRow)
    if concept:
        q = q.where(AnalysisRunRow.concept == concept)
    return [_summary(r) for r in session.scalars(q.order_by(AnalysisRunRow.id.desc()).offset(offset).limit(limit))]


@router.post("", status_code=status.HTTP_201_CREATED, responses={422: {"description": "invalid parameters"}})
def start_run(body: dict, settings: SettingsDep):
    """Queue an ``abstract`` job with these parameters (see GET /api/jobs/kinds); returns the job."""
    from matchlab.api.routes.jobs import JobIn, submit_job

    return submit_job(JobIn(kind="abstract", params=body), settings)


@router.get("/{run_id}", response_model=RunDetail)
def get_run(run_id: int, session: SessionDep):
    r = _run(session, run_id)
    report = json.loads(r.summary_json)
    report.pop("classes", None)
    report.pop("validation_full", None)
    return {**_summary(r), "params": json.loads(r.params_json), "report": report}


@router.get("/{run_id}/variables")
def get_variables(run_id: int, session: SessionDep) -> dict:
    """Ma, Ga, Ba and range of every variable, and which are significant / common (Listings 4.5-4.6)."""
    return json.loads(_run(session, run_id).summary_json)["classes"]


@router.get("/{run_id}/hubs", response_model=HubPage)
def list_hubs(
    run_id: int,
    session: SessionDep,
    source: Literal["closed", "ranked"] | None = None,
    size: int | None = None,
    min_size: int | None = None,
    max_size: int | None = None,
    min_support: int | None = None,
    min_specificity: float | None = None,
    min_broadness: float | None = None,
    variable: Annotated[str | None, Query(description="hubs that contain this variable")] = None,
    sort: Literal["rectangle", "specificity", "broadness", "support", "size"] = "rectangle",
    order: Literal["desc", "asc"] = "desc",
    offset: Offset = 0,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
):
    _run(session, run_id)
    q = select(HubRow).where(HubRow.run_id == run_id)
    for cond, col, op in ((source, HubRow.source, "eq"), (size, HubRow.size, "eq"), (min_size, HubRow.size, "ge"),
                          (max_size, HubRow.size, "le"), (min_support, HubRow.support, "ge"),
                          (min_specificity, HubRow.specificity, "ge"), (min_broadness, HubRow.broadness, "ge")):
        if cond is not None:
            q = q.where(col == cond if op == "eq" else col >= cond if op == "ge" else col <= cond)
    if variable:
        q = q.where(HubRow.variables_json.like(f'%"{variable}"%'))
    total = session.scalar(select(func.count()).select_from(q.subquery())) or 0
    key = SORTS[sort]
    q = q.order_by(desc(key) if order == "desc" else asc(key), desc(HubRow.support), HubRow.id)
    rows = session.scalars(q.offset(offset).limit(limit)).all()
    items = [HubOut(id=h.id, source=h.source, size=h.size, support=h.support, undesirable=h.undesirable,
                    specificity=h.specificity, broadness=h.broadness, rectangle_number=h.rectangle_number,
                    variables=json.loads(h.variables_json), relations=json.loads(h.relations_json),
                    thresholds=json.loads(h.thresholds_json)) for h in rows]
    return HubPage(items=items, total=int(total), offset=offset, limit=limit)


@router.get("/{run_id}/representatives", response_model=list[RepresentativeOut])
def list_representatives(run_id: int, session: SessionDep, kind: Literal["hypothesis", "representative"] | None = None):
    _run(session, run_id)
    q = select(RepresentativeRow).where(RepresentativeRow.run_id == run_id)
    if kind:
        q = q.where(RepresentativeRow.kind == kind)
    return [RepresentativeOut(id=r.id, kind=r.kind, name=r.name, payload=json.loads(r.payload_json))
            for r in session.scalars(q.order_by(RepresentativeRow.id))]


@router.get("/{run_id}/matrix.npz", response_class=Response)
def get_matrix(run_id: int, session: SessionDep):
    """The primitives x variables matrix the run classified: arrays X, labels, names."""
    r = _run(session, run_id)
    return Response(r.matrix_npz or b"", media_type="application/octet-stream",
                    headers={"Content-Disposition": f'attachment; filename="analysis-{run_id}.npz"'})


@router.delete("/{run_id}", status_code=status.HTTP_204_NO_CONTENT)
def delete_run(run_id: int, session: SessionDep, _: TokenDep):
    session.delete(_run(session, run_id))
