"""Stored abstraction runs (thesis Fig. 4.1) with their hubs, hypotheses and representatives."""

from __future__ import annotations

from collections.abc import Iterable

from sqlalchemy import asc, desc, func, select
from sqlalchemy.orm import Session

from matchlab.store.models import AnalysisRunRow, HubRow, RepresentativeRow
from matchlab.store.rows import require_row

# The orders a page of hubs can be sorted by (ties: more support first, then storage order).
HUB_SORTS = {"rectangle": HubRow.rectangle_number, "specificity": HubRow.specificity, "broadness": HubRow.broadness,
             "support": HubRow.support, "size": HubRow.size}


def add_run(session: Session, run: dict, hubs: Iterable[dict], representatives: Iterable[dict]) -> AnalysisRunRow:
    """Insert a run (its columns in ``run``) with its hub and representative rows (their columns,
    without ``run_id``); ``n_hubs`` counts the closed hubs."""
    row = AnalysisRunRow(**run, n_hubs=0)
    session.add(row)
    session.flush()
    hub_rows = [HubRow(run_id=row.id, **h) for h in hubs]
    session.add_all(hub_rows)
    row.n_hubs = sum(1 for h in hub_rows if h.source == "closed")
    session.add_all(RepresentativeRow(run_id=row.id, **r) for r in representatives)
    session.flush()
    return row


def get_run(session: Session, run_id: int) -> AnalysisRunRow:
    return require_row(session, AnalysisRunRow, run_id, "analysis run")


def list_runs(session: Session, *, concept: str | None = None, offset: int = 0, limit: int = 50) -> list[AnalysisRunRow]:
    """Runs newest first, optionally of one concept."""
    q = select(AnalysisRunRow)
    if concept:
        q = q.where(AnalysisRunRow.concept == concept)
    return list(session.scalars(q.order_by(AnalysisRunRow.id.desc()).offset(offset).limit(limit)))


def hub_page(session: Session, run_id: int, *, source: str | None = None, size: int | None = None,
             min_size: int | None = None, max_size: int | None = None, min_support: int | None = None,
             min_specificity: float | None = None, min_broadness: float | None = None, variable: str | None = None,
             sort: str = "rectangle", order: str = "desc", offset: int = 0, limit: int = 100) -> tuple[list[HubRow], int]:
    """(one page of the run's hubs that pass every filter given, how many pass in all)."""
    q = select(HubRow).where(HubRow.run_id == run_id)
    for cond, col, op in ((source, HubRow.source, "eq"), (size, HubRow.size, "eq"), (min_size, HubRow.size, "ge"),
                          (max_size, HubRow.size, "le"), (min_support, HubRow.support, "ge"),
                          (min_specificity, HubRow.specificity, "ge"), (min_broadness, HubRow.broadness, "ge")):
        if cond is not None:
            q = q.where(col == cond if op == "eq" else col >= cond if op == "ge" else col <= cond)
    if variable:
        q = q.where(HubRow.variables_json.like(f'%"{variable}"%'))
    total = session.scalar(select(func.count()).select_from(q.subquery())) or 0
    key = HUB_SORTS[sort]
    q = q.order_by(desc(key) if order == "desc" else asc(key), desc(HubRow.support), HubRow.id)
    return list(session.scalars(q.offset(offset).limit(limit))), int(total)


def list_representatives(session: Session, run_id: int, *, kind: str | None = None) -> list[RepresentativeRow]:
    q = select(RepresentativeRow).where(RepresentativeRow.run_id == run_id)
    if kind:
        q = q.where(RepresentativeRow.kind == kind)
    return list(session.scalars(q.order_by(RepresentativeRow.id)))


def delete_run(session: Session, run_id: int) -> None:
    session.delete(get_run(session, run_id))
