"""The representative controller (thesis ch. 5): strategies and controlled matches.

Controlled matches are played as jobs (``POST /api/jobs`` with kind ``control-match``); a
strategy made from stored hubs is created here and played as ``stored:ID``.
"""

from __future__ import annotations

from fastapi import APIRouter, status
from pydantic import BaseModel, Field

from matchlab.api.deps import SessionDep, WriteSessionDep, WriteTokenDep
from matchlab.errors import NotFoundError
from matchlab.services import control

router = APIRouter(prefix="/api/control", tags=["control"])


class HubPick(BaseModel):
    analysis: int = Field(description="analysis run id")
    hub: int = Field(description="hub id of that run")


class StrategyIn(BaseModel):
    hubs: list[HubPick] = Field(min_length=1, max_length=2, description="at most one hub per play (IN HOME, IN AWAY)")
    base: int = Field(1, ge=1, le=5, description="built-in strategy giving the play no hub gives")
    name: str | None = Field(None, max_length=120)


@router.get("/strategies")
def strategies(session: SessionDep) -> list[dict]:
    """Table 5.1's strategies (spec ``1``..``5``) and those made from stored hubs (``stored:ID``)."""
    return control.list_strategies(session)


@router.post("/strategies", status_code=status.HTTP_201_CREATED)
def create_strategy(body: StrategyIn, session: WriteSessionDep, _: WriteTokenDep) -> dict:
    """A strategy from stored hubs (rebuildable variables only, rescaled 11 -> 5 a side)."""
    st = control.strategy_from_hubs(session, [(h.analysis, h.hub) for h in body.hubs], base=body.base, name=body.name)
    sid = control.save_strategy(session, st)
    return {"spec": f"stored:{sid}", "id": sid, "builtin": False, **st.to_dict(),
            "warnings": control.strategy_warnings(st)}


@router.get("/matches/{match_id}")
def controlled_match(match_id: int, session: SessionDep) -> dict:
    """What the controller did in a stored controlled match: strategy, method, Table 5.6 figures."""
    found = control.load_track(session, match_id)
    if found is None:
        raise NotFoundError(f"match {match_id} was not played by a controller")
    strategy, track, summary = found
    return {"match_id": match_id, "strategy": strategy.to_dict(), "summary": summary,
            "frames": int(len(track.plays))}
