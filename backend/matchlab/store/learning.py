"""Stored learn runs and what they link: matches played, analysis runs, hubs, strategies."""

from __future__ import annotations

import json
from collections.abc import Iterable

from sqlalchemy import select
from sqlalchemy.orm import Session

from matchlab.store.models import LearnLinkRow, LearnRunRow
from matchlab.store.rows import require_row

LINK_COLUMNS = ("match_id", "analysis_id", "hub_id", "strategy_id")


def add_run(session: Session, *, params: dict, opponent: str, start: str, learnt_strategy_id: int | None,
            job_id: int | None, links: Iterable[dict]) -> LearnRunRow:
    """Insert a run with its links (each a dict of ``LearnLinkRow`` columns without ``run_id``)."""
    row = LearnRunRow(params_json=json.dumps(params), opponent=opponent, start=start,
                      learnt_strategy_id=learnt_strategy_id, job_id=job_id)
    session.add(row)
    session.flush()
    session.add_all(LearnLinkRow(run_id=row.id, **link) for link in links)
    session.flush()
    return row


def set_report(session: Session, run_id: int, report: dict) -> None:
    get_run(session, run_id).report_json = json.dumps(report)
    session.flush()


def get_run(session: Session, run_id: int) -> LearnRunRow:
    return require_row(session, LearnRunRow, run_id, "learn run")


def list_runs(session: Session, *, offset: int = 0, limit: int = 50) -> list[LearnRunRow]:
    """Runs newest first."""
    return list(session.scalars(select(LearnRunRow).order_by(LearnRunRow.id.desc()).offset(offset).limit(limit)))


def links(session: Session, run_id: int, kind: str | None = None) -> list[dict]:
    """The run's links in storage order: {kind, generation, seed, <the id columns that are set>}."""
    q = select(LearnLinkRow).where(LearnLinkRow.run_id == run_id)
    if kind:
        q = q.where(LearnLinkRow.kind == kind)
    out = []
    for r in session.scalars(q.order_by(LearnLinkRow.id)):
        d = {"kind": r.kind, "generation": r.generation, "seed": r.seed}
        d.update({c: getattr(r, c) for c in LINK_COLUMNS if getattr(r, c) is not None})
        out.append(d)
    return out
