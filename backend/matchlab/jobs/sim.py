"""Job kinds of the simulator (issue 12): one simulated match stored like any log, and tournaments
whose matches fan out through ``ctx.map`` (over Dask when ``MATCHLAB_DASK_ADDRESS`` is set)."""

from __future__ import annotations

from pydantic import BaseModel, Field, field_validator, model_validator

from matchlab.errors import MatchlabError
from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, ParamRefused, register


def _team(v: str) -> str:
    from matchlab.teams import TEAMS

    if v.lower() not in TEAMS:
        raise ValueError(f"unknown team {v!r}; expected one of {sorted(TEAMS)}")
    return v.lower()


class SimRules(BaseModel):
    league: str = Field("mirosot", description="mirosot (5 v 5, 2.2 x 1.8 m) or vss (3 v 3, 1.5 x 1.3 m)")
    robots: int | None = Field(None, ge=1, le=5, description="robots a side (default: the league's)")
    minutes: float = Field(10.0, gt=0, le=60, description="whole match, two halves")
    noise: bool = Field(True, description="vision noise on what the teams see (Appendix A.1)")
    latency_frames: int = Field(0, ge=0, le=30)
    drop_rate: float = Field(0.0, ge=0, lt=1)
    goal_area_rule: bool = False

    @model_validator(mode="after")
    def _league(self):
        from matchlab.robots.league import league

        try:
            league(self.league, self.robots)
        except MatchlabError as exc:
            raise ValueError(str(exc)) from None
        return self

    def config(self, **kw):
        from matchlab.sim.match import MatchConfig

        return MatchConfig(league=self.league, robots=self.robots, minutes=self.minutes, noise=self.noise,
                           latency_frames=self.latency_frames, drop_rate=self.drop_rate,
                           goal_area_rule=self.goal_area_rule, **kw).checked()


class SimMatchParams(SimRules):
    home: str = "role"
    away: str = "role"
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed")
    live: str | None = Field(None, description="live channel name: the viewer shows the match while it runs")

    @field_validator("home", "away")
    @classmethod
    def _teams(cls, v: str) -> str:
        return _team(v)


class SimTournamentParams(SimRules):
    teams: list[str] = Field(default_factory=lambda: ["role", "random", "stationary"], min_length=2, max_length=8)
    games: int = Field(1, ge=1, le=20, description="matches per ordered pairing")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed")
    minutes: float = Field(2.0, gt=0, le=60)

    @field_validator("teams")
    @classmethod
    def _teams(cls, v):
        return [_team(t) for t in v]


# A watched match waits this long for its first viewer before the kick-off (the simulator page
# opens the viewer as it launches the job; a viewer opened later joins the match where it is).
WAIT_FOR_VIEWER_S = 30.0


def _run_match(ctx, p: SimMatchParams) -> JobOutput:
    from matchlab.live.publisher import service_publisher
    from matchlab.robots.clock import RealClock
    from matchlab.services import simulation

    cfg = p.config(home=p.home, away=p.away, seed=p.seed)
    # Watched, the match is played at real time (one frame every frame_s of the wall clock) and
    # every frame is published: the viewer sees the match as it is played, not a 10x blur of
    # one frame in sixteen. Unwatched it runs flat out.
    pub = service_publisher(p.live, simulation.channel_meta(cfg), max_rate_hz=0.0) if p.live else None
    watched = pub is not None and pub.connected
    if pub is not None and pub.error:
        ctx.progress(0.0, pub.error)
    if watched:
        ctx.progress(0.0, f"waiting up to {WAIT_FOR_VIEWER_S:.0f} s for a viewer of live channel {p.live}")
        seen = pub.wait_for_viewer(WAIT_FOR_VIEWER_S)
        ctx.progress(0.0, "a viewer is watching: kick-off" if seen else "no viewer came: playing anyway")
    try:
        sim = simulation.simulate(cfg,
                                  progress=lambda f: ctx.progress(0.95 * f, "playing live" if watched else "simulating"),
                                  live=pub.send if watched else None, clock=RealClock() if watched else None)
    finally:
        if pub is not None:
            pub.close()
    summary = simulation.summary(sim)
    blob = sim.match.to_npz_bytes()  # compressed here: write() runs in the job's final transaction

    def write(session) -> dict:
        match_id, created = simulation.store(session, sim, blob)
        return {"match_id": match_id, "created": created}

    return JobOutput(summary=summary, write=write)


def _run_tournament(ctx, p: SimTournamentParams) -> JobOutput:
    from matchlab.services import simulation

    result = simulation.tournament(p.teams, games=p.games, seed=p.seed, base=p.config(),
                                   map=lambda fn, items: ctx.map(fn, list(items), label="matches", stop=0.98))
    return JobOutput(summary={"table": result["table"]},
                     write=lambda session: simulation.store_tournament(session, p.model_dump(mode="json"), result))


def match_frames(p: SimRules) -> int:
    """Camera frames of one match of these rules (what the stored match holds)."""
    return int(round(p.minutes * 60.0 / p.config().frame_s)) + 1


def _check_frames(p: SimRules, settings) -> int:
    """A match longer than MATCHLAB_MAX_FRAMES would run to the end and then not be stored:
    refused up front instead, naming the minutes that fit."""
    frames = match_frames(p)
    if frames > settings.max_frames:
        fit = (settings.max_frames - 1) * p.config().frame_s / 60.0
        raise ParamRefused("minutes", f"{p.minutes:g} minutes are {frames} frames, more than a match may hold "
                                      f"(MATCHLAB_MAX_FRAMES={settings.max_frames}): at most {fit:.1f} minutes")
    return frames


# Measured here: a simulated frame takes ~0.5-0.6 ms of one core (both teams, the referee,
# vision; services.simulation.simulate of a 4-minute match: 7 501 frames in 3.8 s of CPU),
# budgeted at twice that; the finished match holds ~8 KB a frame while it is compressed and
# stored. A match watched live runs in real time (after waiting for its viewer), one frame per
# frame period.
SIM_FRAME_S = 1e-3
SIM_FRAME_BYTES = 8 << 10


def _frame_seconds(p, live: bool, frame_s: float) -> float:
    return max(SIM_FRAME_S, frame_s) if live else SIM_FRAME_S


def _match_cost(p: SimMatchParams, _session, settings) -> Cost:
    frames = _check_frames(p, settings)
    return Cost(BASE_MEMORY_BYTES + (128 << 20) + SIM_FRAME_BYTES * frames,
                frames * _frame_seconds(p, bool(p.live), p.config().frame_s), ("minutes",),
                f"one {p.minutes:g}-minute match ({frames} frames)")


def _tournament_cost(p: SimTournamentParams, _session, settings) -> Cost:
    frames = _check_frames(p, settings)
    matches = p.games * len(p.teams) * (len(p.teams) - 1)
    return Cost(BASE_MEMORY_BYTES + (128 << 20) + SIM_FRAME_BYTES * frames, matches * frames * SIM_FRAME_S,
                ("minutes", "games", "teams"), f"{matches} matches of {p.minutes:g} minutes ({frames} frames each)")


register(JobKind(name="sim-match", params=SimMatchParams, run=_run_match, cost=_match_cost, time_limit_s=3600,
                 description="one simulated Mirosot/VSS match (role-based team of Listing 2.1 and others), "
                             "stored as a match with its events and team space"))
register(JobKind(name="sim-tournament", params=SimTournamentParams, run=_run_tournament, cost=_tournament_cost,
                 time_limit_s=6 * 3600,
                 description="every ordered pairing of simulated teams plays K matches: a league table"))
