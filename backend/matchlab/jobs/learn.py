"""Job kind of the learning loop (issue 25, thesis Fig. 5.4): generations of controlled matches,
each abstracted and rebuilt into the next strategy, then the held-out comparison; progress per
generation and match, everything stored in the job's final transaction."""

from __future__ import annotations

from pydantic import BaseModel, Field, field_validator, model_validator

from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, ParamRefused, register


def _spec(v: str) -> str:
    text = str(v).strip()
    if not (text in {"1", "2", "3", "4", "5"} or (text.startswith("stored:") and text[7:].isdigit())):
        raise ValueError(f"unknown strategy {v!r}: 1-5 (thesis Table 5.1) or stored:ID")
    return text


class LearnParams(BaseModel):
    opponent: str = Field("role", description="role, random, stationary, or a strategy of ours: 1-5 or stored:ID")
    start: str = Field("3", description="the starting strategy: 1-5 (thesis Table 5.1) or stored:ID")
    generations: int = Field(3, ge=1, le=20)
    matches: int = Field(4, ge=2, le=20, description="matches per generation")
    minutes: float = Field(2.0, gt=0, le=10, description="each match, two halves")
    seed: int = Field(0, ge=0, le=2**31, description="first learning seed")
    held_out_seeds: list[int] = Field(default_factory=lambda: [9101, 9102], min_length=1, max_length=20)
    method: str = Field("ours", description="ours, thesis or thesis-full")
    sub_plays: bool = Field(True, description="also abstract IHIP, IHOP, IAIP, IAOP")
    max_variables: int = Field(7, ge=1, le=20, description="own variables per representative")
    desirable: str = Field("own", description="own: our primitives above our median goal difference; winners: "
                                              "the primitives of each match's winner (Listing 4.3)")
    keep: str = Field("best", description="the learnt strategy: best (of those built and played, on their own "
                                          "learning matches) or last (built from every match)")
    ball_play: bool | None = Field(None, description="goalkeeper, ball carrier and defender before the rebuild "
                                                     "(default: on with ours, off with the thesis's methods)")

    @field_validator("start")
    @classmethod
    def _start(cls, v: str) -> str:
        return _spec(v)

    @field_validator("opponent")
    @classmethod
    def _opponent(cls, v: str) -> str:
        from matchlab.teams import TEAMS

        text = str(v).strip().lower()
        if text in TEAMS:
            return text
        try:
            return _spec(v)
        except ValueError:
            raise ValueError(f"unknown opponent {v!r}: {', '.join(sorted(TEAMS))}, or a strategy 1-5 or stored:ID") from None

    @model_validator(mode="after")
    def _checked(self):
        from matchlab.errors import MatchlabError

        try:
            self.settings()  # an overlap of held-out and learning seeds is a 422 now, not a failed job
        except MatchlabError as exc:
            raise ValueError(str(exc)) from None
        return self

    def settings(self):
        from matchlab.services.learning import LearnSettings

        d = self.model_dump()
        d["held_out_seeds"] = tuple(d["held_out_seeds"])
        return LearnSettings(**d).checked()


def _run(ctx, p: LearnParams) -> JobOutput:
    from matchlab.services import control, learning

    settings = p.settings()
    with ctx.session() as s:  # a stored:ID strategy is read from the database
        start = control.resolve_strategy(p.start, s)
        opponent = control.resolve_strategy(p.opponent, s) if settings.opponent_is_strategy else None
    result = learning.learn(settings, start, opponent=opponent, progress=lambda f, m: ctx.progress(0.97 * f, m))
    summary = learning.report(result)

    def write(session) -> dict:
        refs = learning.store(session, result, job_id=ctx.job_id)
        return {"learn_run_id": refs["run_id"], "learnt": refs["learnt"]}

    return JobOutput(summary={k: summary[k] for k in ("held_out", "timings_s")}, write=write)


def _matches(p: LearnParams) -> int:
    return p.generations * p.matches + 2 * len(p.held_out_seeds)


def _cost(p: LearnParams, session, settings) -> Cost:
    from matchlab.jobs.sim import SIM_FRAME_BYTES, SIM_FRAME_S, SimRules, _check_frames

    frames = _check_frames(SimRules(minutes=p.minutes), settings)
    for field in ("start", "opponent"):
        spec = getattr(p, field)
        if spec.startswith("stored:"):
            from matchlab.errors import MatchlabError
            from matchlab.services.control import resolve_strategy

            try:
                resolve_strategy(spec, session)
            except MatchlabError as exc:
                raise ParamRefused(field, str(exc)) from None
    matches = _matches(p)
    # Every match as one control-match (the controller about doubles the simulation's work); the
    # learning matches of a run are all kept in memory for the abstraction of our own matches so
    # far (positions, headings and the control track: under 1 KB a frame), and each generation's abstraction costs ~1.4 s of measuring per
    # two minutes of play (measured on a learn run here).
    kept = p.generations * p.matches * frames
    seconds = matches * frames * 2 * SIM_FRAME_S + p.generations * p.matches * 0.7 * p.minutes
    return Cost(BASE_MEMORY_BYTES + (256 << 20) + 2 * SIM_FRAME_BYTES * frames + 1024 * kept, seconds,
                ("matches", "generations", "minutes", "held_out_seeds"),
                f"{matches} matches of {p.minutes:g} minutes over {p.generations} generations")


register(JobKind(name="learn", params=LearnParams, run=_run, cost=_cost, time_limit_s=6 * 3600,
                 description="the loop of thesis Fig. 5.4 on our own matches: play a strategy, abstract the plays "
                             "from our matches, rebuild the next strategy from the best hubs, play on; start and "
                             "learnt strategies compared on held-out seeds"))
