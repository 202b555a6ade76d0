"""Pydantic schemas of the HTTP API (what OpenAPI at /docs shows)."""

from __future__ import annotations

import json
from datetime import datetime
from typing import Any

from pydantic import BaseModel, Field

from matchlab.store.models import JobRow, MatchRow


class PitchOut(BaseModel):
    length: float
    width: float
    goal_width: float


class MatchSummary(BaseModel):
    id: int
    name: str
    league: str
    format: str
    format_version: str
    teams: list[str] = Field(description="team names, left first")
    score: list[int] = Field(description="final score [left, right]")
    frames: int
    frame_rate_hz: float
    played_at: str | None
    created_at: datetime
    sha256: str

    @classmethod
    def from_row(cls, row: MatchRow) -> "MatchSummary":
        return cls(
            id=row.id, name=row.name, league=row.league, format=row.format,
            format_version=row.format_version, teams=[row.team_left, row.team_right],
            score=[row.score_left, row.score_right], frames=row.n_frames, frame_rate_hz=row.frame_rate_hz,
            played_at=row.played_at, created_at=row.created_at, sha256=row.sha256,
        )


class MatchDetail(MatchSummary):
    pitch: PitchOut
    players: list[list[int]] = Field(description="uniform numbers of each team's slots")
    constants: dict
    size_bytes: int
    colours: list[str] = Field(description="[left, right] team colours, from the log or the league")
    colours_rgb: list[str] = Field(description="the same as CSS hex colours")
    controlled: bool = Field(False, description="a controller played it (GET /api/control/matches/{id} says how)")

    @classmethod
    def from_row(cls, row: MatchRow) -> "MatchDetail":
        from matchlab.model.colours import RGB, team_colours

        meta = json.loads(row.meta_json)
        base = MatchSummary.from_row(row).model_dump()
        colours = team_colours(meta.get("league", ""), meta.get("params"), [t["name"] for t in meta["teams"]])
        return cls(
            **base,
            pitch=PitchOut(**{k: meta["pitch"][k] for k in ("length", "width", "goal_width")}),
            players=[list(t["player_ids"]) for t in meta["teams"]],
            constants=meta["constants"],
            size_bytes=row.size_bytes,
            colours=list(colours),
            colours_rgb=["#%02x%02x%02x" % RGB[c] for c in colours],
            controlled="control" in (meta.get("params") or {}),
        )


class MatchPage(BaseModel):
    items: list[MatchSummary]
    total: int
    offset: int
    limit: int


class UploadResult(BaseModel):
    match: MatchSummary
    created: bool = Field(description="false when the same file (sha256) was already stored")


class FramesOut(BaseModel):
    match_id: int
    start: int
    stop: int
    step: int
    frame: list[int]
    t: list[float]
    ball: list[list[float | None]] = Field(description="(frames, 2) metres; null when the log has no ball position")
    players: list = Field(description="(frames, 2, N, 2) metres; null where a player is absent")
    playmode: list[str]
    score: list[list[int]]
    stopped: list[bool]


class ErrorOut(BaseModel):
    detail: str


class JobIn(BaseModel):
    kind: str = Field(description="see GET /api/jobs/kinds")
    params: dict[str, Any] = Field(default_factory=dict)
    reuse: bool = Field(default=True, description="return an identical earlier job instead of re-running")


class JobOut(BaseModel):
    id: int
    kind: str
    params: dict
    status: str
    progress: float
    message: str
    attempts: int
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None
    error: str | None
    traceback: str | None
    result: dict | None
    reused: bool = False
    worker: str | None = Field(None, description="host:pid of the worker process that runs or ran it")
    time_limit_s: float | None = Field(None, description="seconds it may run (a few times its estimate)")
    estimate: dict | None = Field(None, description="what it was expected to cost: memory_bytes (peak address "
                                                    "space), seconds (one core), grows_with, what")
    peak_rss_bytes: int | None = Field(None, description="peak resident memory of the process that ran it")

    @classmethod
    def from_row(cls, j: JobRow, *, reused: bool = False) -> "JobOut":
        return cls(id=j.id, kind=j.kind, params=json.loads(j.params_json), status=j.status, progress=j.progress,
                   message=j.message, attempts=j.attempts, created_at=j.created_at, started_at=j.started_at,
                   finished_at=j.finished_at, error=j.error, traceback=j.traceback,
                   result=json.loads(j.result_json) if j.result_json else None, reused=reused, worker=j.worker,
                   time_limit_s=j.time_limit_s, estimate=json.loads(j.estimate_json) if j.estimate_json else None,
                   peak_rss_bytes=j.peak_rss_bytes)


class KindOut(BaseModel):
    name: str
    description: str
    time_limit_s: float
    params_schema: dict


class NestedFigure(BaseModel):
    """One size's best hub, chosen on the selection half and measured on the unseen test half."""

    accuracy: float | None = Field(description="specificity on the test half; null when the test half is too small")
    interval: list[float] | None = Field(description="Wilson confidence interval [low, high] of the accuracy")
    correct: int | None = Field(description="desirable test primitives containing the hub")
    contained: int | None = Field(description="test primitives containing the hub (the interval's n)")
    selection_specificity: float | None = Field(description="its specificity on the selection half that chose it")
    variables: list[str]


class NestedValidationOut(BaseModel):
    """Headline held-out accuracy: hubs chosen without the test primitives (nested validation)."""

    meaningful: bool = Field(description="false when the test half is too small for a figure (see reason)")
    reason: str | None
    n_selection: list[int] = Field(description="[desirable, undesirable] primitives the best hubs were chosen on")
    n_test: list[int] = Field(description="[desirable, undesirable] primitives they were measured on, never seen before")
    confidence: float
    best_single: NestedFigure | None
    best_pair: NestedFigure | None
    best_triple: NestedFigure | None


class ThesisProtocolOut(BaseModel):
    """The thesis's figures (§4.3.4, Table 4.13): the best hubs chosen on the held-out set that measures them."""

    best_single: float | None
    best_pair: float | None
    best_triple: float | None
    n_test: list[int] | None = Field(description="[desirable, undesirable] held-out primitives")


class ValidationOut(BaseModel):
    nested: NestedValidationOut | None = Field(description="null for runs stored before nested validation existed")
    thesis_protocol: ThesisProtocolOut
    sign_test_p: float | None
    n_train: list[int] | None

    @classmethod
    def from_report(cls, v: dict | None) -> "ValidationOut | None":
        """From a stored run's report; runs stored before had the thesis's figures at the top level."""
        if not v:
            return None
        thesis = v.get("thesis_protocol") or {k: v.get(k) for k in ("best_single", "best_pair", "best_triple", "n_test")}
        return cls(nested=v.get("nested"), thesis_protocol=thesis, sign_test_p=v.get("sign_test_p"),
                   n_train=v.get("n_train"))
