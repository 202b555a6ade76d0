"""Analyses: stored abstraction runs (thesis Fig. 4.1), paging through their hubs, and their
hypotheses and representatives. Runs are started as ``abstract`` jobs (``POST /api/analyses``
is a shortcut for ``POST /api/jobs`` with that kind)."""

from __future__ import annotations

import json
from datetime import datetime
from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response, status
from pydantic import BaseModel, Field

from matchlab.api.deps import Offset, SessionDep, SettingsDep, TokenDep, WriteSessionDep
from matchlab.api.jobs import ClientDep, queue_job
from matchlab.api.schemas import ValidationOut
from matchlab.concepts.mining.hubs import thin_evidence
from matchlab.jobs.analysis import AbstractParams
from matchlab.store import analyses
from matchlab.store.models import AnalysisRunRow

router = APIRouter(prefix="/api/analyses", tags=["analyses"])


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
    validation: ValidationOut | None = Field(description="held-out accuracy: nested (the headline) and the thesis's "
                                                         "protocol; null when the corpus was too small to validate")
    ranked_exact: bool = Field(description="false when the ranked search stopped at its time budget "
                                           "(its hubs are the best found, not proven the best)")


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
    warning: str | None = Field(None, description="thin evidence: support below 10 desirable primitives")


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


def _summary(r: AnalysisRunRow) -> dict:
    report = json.loads(r.summary_json)
    v = report.get("validation")
    return {"id": r.id, "concept": r.concept, "created_at": r.created_at, "job_id": r.job_id,
            "match_ids": json.loads(r.match_ids_json), "primitives": r.n_primitives, "desirable": r.n_desirable,
            "undesirable": r.n_undesirable, "variables": r.n_variables, "significant": r.n_significant,
            "common": r.n_common, "hubs": r.n_hubs, "validation": ValidationOut.from_report(v),
            # runs stored before the time budget existed were always searched to the end
            "ranked_exact": (report.get("ranked_search") or {}).get("proven_exact", True)}


@router.get("", response_model=list[RunSummary])
def list_runs(session: SessionDep, concept: str | None = None,
              offset: Offset = 0, limit: Annotated[int, Query(ge=1, le=500)] = 50):
    return [_summary(r) for r in analyses.list_runs(session, concept=concept, offset=offset, limit=limit)]


@router.post("", status_code=status.HTTP_201_CREATED, responses={422: {"description": "invalid parameters"}})
def start_run(body: AbstractParams, settings: SettingsDep, client: ClientDep):
    """Queue an ``abstract`` job with these parameters (the job's own model); returns the job."""
    return queue_job(settings, "abstract", body.model_dump(mode="json"), client=client)


@router.get("/{run_id}", response_model=RunDetail)
def get_run(run_id: int, session: SessionDep):
    r = analyses.get_run(session, run_id)
    report = json.loads(r.summary_json)
    report.pop("classes", None)
    report.pop("validation_full", None)
    return {**_summary(r), "params": json.loads(r.params_json), "report": report}


@router.get("/{run_id}/variables")
def get_variables(run_id: int, session: SessionDep) -> dict:
    """Ma, Ga, Ba and range of every variable, and which are significant / common (Listings 4.5-4.6)."""
    return json.loads(analyses.get_run(session, run_id).summary_json)["classes"]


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
    analyses.get_run(session, run_id)
    rows, total = analyses.hub_page(session, run_id, source=source, size=size, min_size=min_size, max_size=max_size,
                                    min_support=min_support, min_specificity=min_specificity,
                                    min_broadness=min_broadness, variable=variable, sort=sort, order=order,
                                    offset=offset, limit=limit)
    items = [HubOut(id=h.id, source=h.source, size=h.size, support=h.support, undesirable=h.undesirable,
                    specificity=h.specificity, broadness=h.broadness, rectangle_number=h.rectangle_number,
                    variables=json.loads(h.variables_json), relations=json.loads(h.relations_json),
                    thresholds=json.loads(h.thresholds_json), warning=thin_evidence(h.support)) for h in rows]
    return HubPage(items=items, total=total, offset=offset, limit=limit)


@router.get("/{run_id}/representatives", response_model=list[RepresentativeOut])
def list_representatives(run_id: int, session: SessionDep, kind: Literal["hypothesis", "representative"] | None = None):
    analyses.get_run(session, run_id)
    return [RepresentativeOut(id=r.id, kind=r.kind, name=r.name, payload=json.loads(r.payload_json))
            for r in analyses.list_representatives(session, run_id, kind=kind)]


@router.get("/{run_id}/matrix.npz", response_class=Response)
def get_matrix(run_id: int, session: SessionDep):
    """The primitives x variables matrix the run classified: arrays X, labels, names."""
    r = analyses.get_run(session, run_id)
    return Response(r.matrix_npz or b"", media_type="application/octet-stream",
                    headers={"Content-Disposition": f'attachment; filename="analysis-{run_id}.npz"'})


@router.delete("/{run_id}", status_code=status.HTTP_204_NO_CONTENT)
def delete_run(run_id: int, session: WriteSessionDep, _: TokenDep):
    analyses.delete_run(session, run_id)
