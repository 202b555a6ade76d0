"""Team space and timeline of a match, computed once and kept as artifacts.

- ``GET /api/matches/{id}/space``: the spatial report (thesis §3.4, Table 3.6, Figs. 3.17-3.18),
  artifact kind ``spatial-report``, key = sha256 of (match sha256, code version);
- ``GET /api/matches/{id}/timeline``: kick-offs, goals, shots and passes in frame order (the
  match page's events timeline), artifact kind ``timeline``.
"""

from __future__ import annotations

import json
import math
import threading
import time
from collections.abc import Callable

from fastapi import APIRouter, Request
from pydantic import BaseModel, Field
from sqlalchemy.exc import OperationalError

from matchlab import __version__
from matchlab.api.deps import SessionDep
from matchlab.api.routes.matches import cached_match
from matchlab.store import crud

router = APIRouter(prefix="/api/matches", tags=["space"])

REPORT_KIND = "spatial-report"
TIMELINE_KIND = "timeline"
# Bump when the report's or the timeline's computation changes: old artifacts are then ignored.
REPORT_CODE_VERSION = f"{__version__}+space-1"
TIMELINE_CODE_VERSION = f"{__version__}+timeline-1"

_locks: dict[str, threading.Lock] = {}
_locks_guard = threading.Lock()


class SpatialReportOut(BaseModel):
    frames: int = Field(description="frames of open play that counted")
    frames_excluded: int
    team_area_mean_pct: list[float] = Field(description="[left, right] mean team area, % of the pitch")
    team_area_max_pct: list[float]
    possession_margin_pct: float
    ball_area_corr: float | None = Field(description="best correlation of ball x with the left team's area")
    ball_area_lag_frames: int = Field(description="lag of that best correlation (area after ball)")
    ball_area_corr_lag0: float | None
    histogram_edges_pct: list[float] = Field(description="bin edges of Fig. 3.17's histogram")
    histogram_left: list[int]
    histogram_right: list[int]
    series_frame: list[int] = Field(description="log cycles of Fig. 3.18's series")
    series_ball_x: list[float | None]
    series_left_area_pct: list[float | None]


class SpaceOut(BaseModel):
    match_id: int
    cached: bool = Field(description="true when read from the artifact store")
    pitch_area_m2: float
    report: SpatialReportOut


class MomentOut(BaseModel):
    frame: int
    kind: str = Field(description="kick_off, goal, shot or pass")
    team: int = Field(description="0 left, 1 right, -1 unknown")
    cycle: int
    t: float
    label: str


class TimelineOut(BaseModel):
    match_id: int
    cached: bool
    counts: dict[str, int]
    moments: list[MomentOut]


def _lock_for(key: str) -> threading.Lock:
    with _locks_guard:
        return _locks.setdefault(key, threading.Lock())


def _json_safe(value):
    """NaN and infinities become null (JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def computed_once(session, kind: str, key: str, match_id: int, compute: Callable[[], dict]) -> tuple[dict, bool]:
    """The stored artifact ``(kind, key)``, or ``compute()`` stored as it; returns (payload, cached).
    Concurrent requests for the same artifact compute it once."""
    row = crud.get_artifact(session, kind, key)
    if row is not None:
        return json.loads(row.payload), True
    with _lock_for(f"{kind}:{key}"):
        row = crud.get_artifact(session, kind, key)
        if row is not None:
            return json.loads(row.payload), True
        payload = _json_safe(compute())
        _store(session, kind, key, payload, match_id)
    return payload, False


def _store(session, kind: str, key: str, payload: dict, match_id: int, attempts: int = 3) -> None:
    """put_artifact in a transaction of its own, committed at once (visible to the request
    waiting on the lock). A SQLite read snapshot taken before another request's write cannot be
    upgraded to a write ("database is locked" without waiting), so start afresh and retry."""
    for attempt in range(attempts):
        session.commit()
        try:
            crud.put_artifact(session, kind, key, payload=payload, match_id=match_id)
            session.commit()
            return
        except OperationalError:
            session.rollback()
            if attempt == attempts - 1:
                raise
            time.sleep(0.05 * (attempt + 1))


@router.get("/{match_id}/space", response_model=SpaceOut,
            responses={404: {"description": "no such match"},
                       422: {"description": "the match has no frame of open play to report on"}})
def get_space(match_id: int, request: Request, session: SessionDep):
    from matchlab.spatial import spatial_report

    row = crud.get_match_row(session, match_id)
    key = crud.artifact_key(row.sha256, REPORT_CODE_VERSION)
    payload, cached = computed_once(session, REPORT_KIND, key, match_id,
                                    lambda: spatial_report(cached_match(request, session, match_id)).to_dict())
    meta = json.loads(row.meta_json)
    area = float(meta["pitch"]["length"]) * float(meta["pitch"]["width"])
    return SpaceOut(match_id=match_id, cached=cached, pitch_area_m2=area, report=SpatialReportOut(**payload))


@router.get("/{match_id}/timeline", response_model=TimelineOut, responses={404: {"description": "no such match"}})
def get_timeline(match_id: int, request: Request, session: SessionDep):
    from matchlab.viewer.timeline import KINDS, moments

    row = crud.get_match_row(session, match_id)
    key = crud.artifact_key(row.sha256, TIMELINE_CODE_VERSION)

    def compute() -> dict:
        return {"moments": [m.to_dict() for m in moments(cached_match(request, session, match_id))]}

    payload, cached = computed_once(session, TIMELINE_KIND, key, match_id, compute)
    items = [MomentOut(**m) for m in payload["moments"]]
    counts = {k: sum(1 for m in items if m.kind == k) for k in KINDS}
    return TimelineOut(match_id=match_id, cached=cached, counts=counts, moments=items)
