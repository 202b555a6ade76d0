"""The simulator's catalogue for the dashboard: teams, leagues, and Appendix A's thesis figures.

Matches and tournaments are launched as the ``sim-match`` and ``sim-tournament`` job kinds
(``POST /api/jobs``); a match with ``live`` set is published to that live channel while it runs.
"""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel

router = APIRouter(prefix="/api/sim", tags=["simulator"])


class LeagueOut(BaseModel):
    name: str
    robots_per_team: int
    max_robots_per_team: int
    pitch_length: float
    pitch_width: float


class SimCatalogueOut(BaseModel):
    teams: dict[str, str]
    leagues: list[LeagueOut]
    thesis_appendix_a: dict


@router.get("/catalogue", response_model=SimCatalogueOut)
def catalogue():
    from matchlab.sim import appendix_a as A
    from matchlab.robots.league import LEAGUES
    from matchlab.teams import TEAMS

    teams = {name: (cls.__doc__ or name).strip().splitlines()[0] for name, cls in sorted(TEAMS.items())}
    leagues = [LeagueOut(name=lg.name, robots_per_team=lg.robots_per_team, max_robots_per_team=lg.max_robots_per_team,
                         pitch_length=lg.pitch.length, pitch_width=lg.pitch.width) for lg in LEAGUES.values()]
    return SimCatalogueOut(teams=teams, leagues=leagues, thesis_appendix_a={
        "goto_s": A.THESIS_GOTO_TABLE, "static_pct": list(A.THESIS_STATIC), "moving": A.THESIS_MOVING})
