"""Job kind of the representative controller (issue 13): one controlled simulated match, stored
with the controller's track and scored as Table 5.6 scores it."""

from __future__ import annotations

from pydantic import BaseModel, Field, field_validator, model_validator

from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, ParamRefused, register
from matchlab.services.control_match import MAX_CONTROL_MINUTES, ControlMatchParams


def _run(ctx, p: ControlMatchParams) -> JobOutput:
    from matchlab.live.publisher import service_publisher
    from matchlab.services import control

    settings = p.settings()
    if p.strategy.kind == "stored":
        with ctx.session() as s:
            strategy = control.resolve_strategy(p.strategy, s)
    else:
        strategy = control.resolve_strategy(p.strategy)
    cfg = p.match_config()
    pub = service_publisher(p.live, control.live_meta(strategy, cfg)) if p.live else None
    if pub is not None and pub.error:
        ctx.progress(0.0, pub.error)
    try:
        cm = control.play(strategy, settings, cfg, progress=lambda f: ctx.progress(0.95 * f, "simulating"),
                          live=pub.send if pub is not None and pub.connected else None,
                          ball=p.ball_settings())
    finally:
        if pub is not None:
            pub.close()
    summary = cm.summary()
    forms = control.stored_forms(cm)  # compressed here: write() runs in the job's final transaction

    def write(session) -> dict:
        match_id, created = control.store(session, cm, forms)
        return {"match_id": match_id, "created": created}

    return JobOutput(summary=summary, write=write)


def _cost(p: ControlMatchParams, session, settings) -> Cost:
    from matchlab.jobs.sim import SIM_FRAME_BYTES, SIM_FRAME_S, SimRules, _check_frames

    frames = _check_frames(SimRules(minutes=p.minutes), settings)
    if p.strategy.kind == "stored":
        from matchlab.errors import MatchlabError
        from matchlab.services.control import resolve_strategy

        try:
            resolve_strategy(p.strategy, session)
        except MatchlabError as exc:
            raise ParamRefused("strategy", str(exc)) from None
    # The controller's selection and targets add about as much per frame as the simulation
    # (a controlled minute: 1 876 frames in 1.8 s of CPU here).
    per_frame = max(2 * SIM_FRAME_S, 0.032) if p.live else 2 * SIM_FRAME_S
    return Cost(BASE_MEMORY_BYTES + (128 << 20) + 2 * SIM_FRAME_BYTES * frames, frames * per_frame, ("minutes",),
                f"one controlled {p.minutes:g}-minute match ({frames} frames)")


register(JobKind(name="control-match", params=ControlMatchParams, run=_run, cost=_cost, time_limit_s=3600,
                 description="the representative controller (thesis ch. 5) drives one simulated Mirosot team "
                             "against another; stored with its track and scored as Table 5.6"))


class ControlTournamentParams(BaseModel):
    teams: list[str] = Field(default_factory=lambda: ["1", "2", "3", "4", "5", "role", "random", "stationary"],
                             min_length=1, max_length=12, description="1-5, stored:ID, role, random, stationary")
    versus: list[str] | None = Field(None, max_length=8, description="only each of teams (home) against each of these")
    seeds: int = Field(3, ge=1, le=100, description="matches per ordered pairing, seeds 0..K-1")
    minutes: float = Field(10.0, gt=0, le=MAX_CONTROL_MINUTES)
    method: str = Field("ours", description="ours (with ball play) or thesis")

    @field_validator("teams", "versus")
    @classmethod
    def _teams(cls, v):
        from matchlab.errors import MatchlabError
        from matchlab.services.brains import check_teams

        if v is None:
            return v
        try:
            return check_teams(v)
        except MatchlabError as exc:
            raise ValueError(str(exc)) from None

    @field_validator("method")
    @classmethod
    def _method(cls, v: str) -> str:
        return ControlMatchParams._method(v)

    @model_validator(mode="after")
    def _pairs(self):
        from matchlab.services.brains import pairings

        if not pairings(self.teams, self.versus):
            raise ValueError("teams: a tournament needs at least two teams (or a versus list)")
        return self


def _pairs(p: ControlTournamentParams) -> int:
    from matchlab.services.brains import pairings

    return len(pairings(p.teams, p.versus))


def _run_tournament(ctx, p: ControlTournamentParams) -> JobOutput:
    from matchlab.services import brains

    names = p.teams + (p.versus or [])
    if any(t.startswith("stored:") for t in names):
        with ctx.session() as s:
            strategies = brains.resolve(names, s)
    else:
        strategies = brains.resolve(names)
    result = brains.tournament(p.teams, seeds=p.seeds, minutes=p.minutes, strategies=strategies, versus=p.versus,
                               method=p.method,
                               map=lambda fn, items: ctx.map(fn, list(items), label="matches", stop=0.98))
    return JobOutput(summary={"pairings": result["pairings"]},
                     write=lambda session: brains.store_tournament(session, p.model_dump(mode="json"), result))


def _tournament_cost(p: ControlTournamentParams, _session, settings) -> Cost:
    from matchlab.jobs.sim import SIM_FRAME_BYTES, SIM_FRAME_S, SimRules, _check_frames

    frames = _check_frames(SimRules(minutes=p.minutes), settings)
    matches = p.seeds * max(1, _pairs(p))
    # Each match as one control-match (the controller's work about doubles the simulation's),
    # one after another; only the table is kept.
    return Cost(BASE_MEMORY_BYTES + (128 << 20) + 2 * SIM_FRAME_BYTES * frames, matches * frames * 2 * SIM_FRAME_S,
                ("minutes", "seeds", "teams", "versus"), f"{matches} matches of {p.minutes:g} minutes")


register(JobKind(name="control-tournament", params=ControlTournamentParams, run=_run_tournament,
                 cost=_tournament_cost, time_limit_s=12 * 3600,
                 description="tournament between brains: controlled strategies (with ball play), the role-based "
                             "team and others; per pairing W/D/L, goals, mean goal difference with 95 % interval "
                             "and Table 5.6 for the controlled teams"))
