"""Team space and timeline of a match, computed once and kept as artifacts.

- ``GET /api/matches/{id}/space``: the spatial report (thesis §3.4, Table 3.6, Figs. 3.17-3.18);
- ``GET /api/matches/{id}/timeline``: kick-offs, goals, shots and passes in frame order (the
  match page's events timeline);
- ``GET /api/matches/{id}/events``: passes, shots, goals and possession of each team;
- ``GET /api/matches/{id}/pitch-maps``: where each team passed from and to, shot from, and stood.

The results are computed and stored by :mod:`matchlab.services.match_analysis`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Annotated

import numpy as np
from fastapi import APIRouter, HTTPException, Query, Request, Response
from pydantic import BaseModel, Field

from matchlab.api.deps import SessionDep
from matchlab.api.routes.matches import cached_match, cached_positions
from matchlab.services.match_analysis import EVENTS, PITCH_MAPS, SPATIAL_REPORT, TIMELINE, computed_once
from matchlab.spatial.snapshot import frame_space
from matchlab.store import matches as match_store

router = APIRouter(prefix="/api/matches", tags=["space"])

class SpatialReportOut(BaseModel):
    frames: int = Field(description="frames of open play that counted")
    frames_excluded: int
    team_area_mean_pct: list[float | None] = Field(description="[left, right] mean team area, % of the pitch "
                                                               "(null: no frame with players)")
    team_area_max_pct: list[float | None]
    possession_margin_pct: float | None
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


def _answered_once(request: Request, session, kind: str, match_id: int, build: Callable[[], BaseModel]):
    """A stored analysis of a match as the bytes it was answered with the first time it was read
    from the store: the payload never changes for the same file (its sha256 is in the key), and
    re-validating and re-serialising it was most of the cost of these reads."""
    row = match_store.get_match_row(session, match_id)
    key = (kind, match_id, row.sha256)
    cache = request.app.state.response_cache
    body = cache.peek(key)
    if body is not None:
        return Response(body, media_type="application/json")
    out = build()
    if out.cached:  # a first computation says cached=false once; later answers say true
        cache.put(key, out.model_dump_json().encode())
    return out


@router.get("/{match_id}/space", response_model=SpaceOut,
            responses={404: {"description": "no such match"},
                       422: {"description": "the match has no frame of open play to report on"}})
def get_space(match_id: int, request: Request, session: SessionDep):
    return _answered_once(request, session, SPATIAL_REPORT, match_id, lambda: _space(match_id, request, session))


def _space(match_id: int, request: Request, session) -> SpaceOut:
    payload, cached = computed_once(session, SPATIAL_REPORT, match_id, lambda: cached_match(request, session, match_id))
    meta = json.loads(match_store.get_match_row(session, match_id).meta_json)
    area = float(meta["pitch"]["length"]) * float(meta["pitch"]["width"])
    return SpaceOut(match_id=match_id, cached=cached, pitch_area_m2=area, report=SpatialReportOut(**payload))


@router.get("/{match_id}/timeline", response_model=TimelineOut, responses={404: {"description": "no such match"}})
def get_timeline(match_id: int, request: Request, session: SessionDep):
    return _answered_once(request, session, TIMELINE, match_id, lambda: _timeline(match_id, request, session))


def _timeline(match_id: int, request: Request, session) -> TimelineOut:
    from matchlab.events.timeline import KINDS

    payload, cached = computed_once(session, TIMELINE, match_id, lambda: cached_match(request, session, match_id))
    items = [MomentOut(**m) for m in payload["moments"]]
    counts = {k: sum(1 for m in items if m.kind == k) for k in KINDS}
    return TimelineOut(match_id=match_id, cached=cached, counts=counts, moments=items)


class TeamEventsOut(BaseModel):
    name: str
    goals: int
    passes: int
    successful_passes: int
    shots: int
    possession_pct: float


class EventsOut(BaseModel):
    match_id: int
    cached: bool
    teams: list[TeamEventsOut] = Field(description="left team first")
    events: dict = Field(description="everything `matchlab events FILE --json` prints: passes, shots, goals, ...")


@router.get("/{match_id}/events", response_model=EventsOut, responses={404: {"description": "no such match"}})
def get_events(match_id: int, request: Request, session: SessionDep):
    return _answered_once(request, session, EVENTS, match_id, lambda: _events(match_id, request, session))


def _events(match_id: int, request: Request, session) -> EventsOut:
    payload, cached = computed_once(session, EVENTS, match_id, lambda: cached_match(request, session, match_id))
    return EventsOut(match_id=match_id, cached=cached, teams=[TeamEventsOut(**t) for t in payload["teams"]],
                     events=payload)


class TeamMapsOut(BaseModel):
    passes: list[list[float]] = Field(description="[x0, y0, x1, y1] m: the ball at the kick and at the arrival")
    pass_success: list[bool]
    shots: list[list[float]] = Field(description="[x, y] m: the ball at the shot")
    shot_scored: list[bool]
    heat_pct: list[list[float]] = Field(description="share of the team's player-frames in open play per zone, "
                                                    "% (rows along the length)")


class PitchMapsOut(BaseModel):
    match_id: int
    cached: bool
    edges_x: list[float] = Field(description="zone edges along the length, m")
    edges_y: list[float] = Field(description="zone edges across the width, m")
    teams: list[TeamMapsOut] = Field(description="left team first")


@router.get("/{match_id}/pitch-maps", response_model=PitchMapsOut, responses={404: {"description": "no such match"}})
def get_pitch_maps(match_id: int, request: Request, session: SessionDep):
    return _answered_once(request, session, PITCH_MAPS, match_id, lambda: _pitch_maps(match_id, request, session))


def _pitch_maps(match_id: int, request: Request, session) -> PitchMapsOut:
    payload, cached = computed_once(session, PITCH_MAPS, match_id, lambda: cached_match(request, session, match_id))
    return PitchMapsOut(match_id=match_id, cached=cached, **payload)


class CellsOut(BaseModel):
    match_id: int
    frame: int
    cycle: int
    cells: list[list[list[list[float]] | None]] = Field(
        description="[team][slot]: the player's bounded Voronoi cell, counter-clockwise (x, y) m; null if absent")
    areas: list[list[float | None]] = Field(description="[team][slot] cell area, m²")
    neighbours: list[list[list[int]]] = Field(
        description="Delaunay edges restricted to the pitch, as [[team, slot], [team, slot]] pairs")
    team_trees: list[list[list[int]]] = Field(description="[team]: slot pairs of that team's tree edges")


@router.get("/{match_id}/cells", response_model=CellsOut, responses={404: {"description": "no such match"}})
def get_cells(match_id: int, request: Request, session: SessionDep,
              frame: Annotated[int, Query(ge=0, description="frame index (0-based)")] = 0):
    """One frame's player space and structure (thesis §3.3.1, Fig. 3.13), for other clients."""
    match_store.get_match_row(session, match_id)
    m = cached_positions(request, session, match_id)
    if frame >= m.n_frames:
        raise HTTPException(422, f"frame {frame} is past the match's last frame ({m.n_frames - 1})")
    fs = frame_space(m.players[frame], m.pitch)
    n = m.n_slots
    return CellsOut(
        match_id=match_id, frame=frame, cycle=int(m.frame[frame]),
        cells=[[None if p is None else np.round(p, 4).tolist() for p in team] for team in fs.cells],
        areas=[[None if a is None else round(a, 4) for a in team] for team in fs.areas],
        neighbours=[[[int(a // n), int(a % n)], [int(b // n), int(b % n)]] for a, b in fs.neighbours.tolist()],
        team_trees=[[[int(a % n), int(b % n)] for a, b in t.tolist()] for t in fs.trees],
    )
