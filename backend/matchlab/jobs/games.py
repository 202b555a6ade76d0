"""Job kinds of the spatial games (thesis chapter 3): one Space-Time Possession Game (stored as a
match the viewer replays), STPG tournaments (Tables 3.3-3.4), one-round Voronoi series
(Table 3.5, Fig. 3.16) and N-round comparisons (§3.5). Their games fan out through
``ctx.map``: over Dask when ``MATCHLAB_DASK_ADDRESS`` is set, in the worker otherwise."""

from __future__ import annotations

from pydantic import BaseModel, Field, field_validator, model_validator

from matchlab.errors import AnalysisError
from matchlab.jobs.kinds import JobKind, JobOutput, register
from matchlab.services import games as game_service


class StpgRules(BaseModel):
    width: int = Field(31, ge=4, le=200)
    height: int = Field(21, ge=3, le=200)
    players: int = Field(5, ge=1, le=20)
    ticks: int = Field(100, ge=1, le=2000)
    condition: str = Field("i", description="winning condition i..vii (thesis §3.2.1)")
    cells: int = Field(0, ge=0, description="M for conditions iii-vi")
    hold: int = Field(0, ge=0, description="N for conditions v-vi")

    @model_validator(mode="after")
    def _rules(self):
        self.config()  # the winning condition's own checks (M and N present where needed)
        return self

    def config(self):
        try:
            return game_service.stpg_config(width=self.width, height=self.height, players=self.players,
                                            ticks=self.ticks, condition=self.condition, cells=self.cells,
                                            hold=self.hold)
        except AnalysisError as exc:
            raise ValueError(str(exc)) from None

    @field_validator("condition")
    @classmethod
    def _known(cls, v: str) -> str:
        from matchlab.games import WINNING_CONDITIONS

        if v not in WINNING_CONDITIONS and v not in WINNING_CONDITIONS.values():
            raise ValueError(f"unknown winning condition {v!r}; expected one of {sorted(WINNING_CONDITIONS)}")
        return v


def _known(names: list[str] | None, choices) -> list[str] | None:
    """``names`` spelled as in ``choices`` (case aside); a ValueError (a 422) names the first unknown."""
    if names is None:
        return None
    known = {n.lower(): n for n in choices}
    bad = [n for n in names if n.lower() not in known]
    if bad:
        raise ValueError(f"unknown strategy {bad[0]!r}; expected one of {sorted(choices)}")
    return [known[n.lower()] for n in names]


def _stpg_names(names: list[str] | None) -> list[str] | None:
    from matchlab.games import STPG_STRATEGIES

    return _known(names, STPG_STRATEGIES)


class StpgGameParams(StpgRules):
    home: str = "Cooperative"
    away: str = "Team Grow"
    seed: int = 0

    @field_validator("home", "away")
    @classmethod
    def _strategy(cls, v: str) -> str:
        return _stpg_names([v])[0]


class TournamentParams(StpgRules):
    games: int = Field(10, ge=1, le=200, description="games per pairing (the thesis plays 10)")
    seed: int = 0
    strategies: list[str] | None = Field(None, description="default: all ten of §3.2.2")
    ordered: bool = Field(False, description="play both orders of each pair (the thesis plays 45 unordered pairs)")

    @field_validator("strategies")
    @classmethod
    def _strategies(cls, v):
        return _stpg_names(v)


class VoronoiSeriesParams(BaseModel):
    strategies: list[str] | None = Field(None, description="default: all ten of Table 3.5")
    games: int = Field(100, ge=1, le=2000)
    seed: int = 0

    @field_validator("strategies")
    @classmethod
    def _strategies(cls, v):
        from matchlab.games import VORONOI_STRATEGIES

        return _known(v, VORONOI_STRATEGIES)


class RoundsParams(BaseModel):
    strategies: list[str] | None = Field(None, description="default: strong, weak and mixed markers")
    games: int = Field(10, ge=1, le=200)
    rounds: int = Field(50, ge=1, le=500)
    max_step: float = Field(2.0, gt=0, le=64)
    seed: int = 0


def _store_run(game: str, params: BaseModel, results: dict, match=None):
    blob = None if match is None else match.to_npz_bytes()  # here: write() runs in the job's final transaction

    def write(session) -> dict:
        return game_service.store_game_run(session, game, params.model_dump(mode="json"), results, match, blob)

    return write


def _run_stpg_game(ctx, p: StpgGameParams) -> JobOutput:
    game = game_service.play_stpg(p.config(), p.home, p.away, p.seed)
    ctx.progress(0.9, f"played {game.end_tick} ticks")
    match = game_service.stpg_replay(game, p.model_dump(mode="json"), home=p.home, away=p.away, seed=p.seed)
    home_pct, away_pct = game.final_area_pct
    results = {"home": p.home, "away": p.away, "seed": p.seed, "winner": game.winner, "end_tick": game.end_tick,
               "final_area_pct": [round(home_pct, 2), round(away_pct, 2)],
               "area_pct_by_tick": (100.0 * game.areas / (p.width * p.height)).round(2).tolist()}
    return JobOutput(summary={k: v for k, v in results.items() if k != "area_pct_by_tick"},
                     write=_store_run("stpg", p, results, match))


def _run_tournament(ctx, p: TournamentParams) -> JobOutput:
    from matchlab.games import STPG_STRATEGIES

    pairing = "ordered" if p.ordered else "unordered"
    result = game_service.stpg_tournament(p.strategies or list(STPG_STRATEGIES), p.games, p.seed, p.config(),
                                          pairing, map=lambda fn, items: ctx.map(fn, list(items), label="games",
                                                                                 stop=0.98)).to_dict()
    result["thesis"] = game_service.thesis_tables_3_3_3_4()
    return JobOutput(summary={"totals": result.get("totals"), "ranking": result.get("ranking")},
                     write=_store_run("stpg-tournament", p, result))


def _run_voronoi_series(ctx, p: VoronoiSeriesParams) -> JobOutput:
    from matchlab.games import VORONOI_STRATEGIES

    names = p.strategies or list(VORONOI_STRATEGIES)

    def map_for(i: int, name: str):
        lo, hi = i / len(names), (i + 1) / len(names)
        return lambda fn, items: ctx.map(fn, list(items), label=name, start=lo, stop=hi)

    rows = []
    for series in game_service.voronoi_series(names, p.games, p.seed, map_for=map_for):
        row = series.to_dict()
        row["thesis"] = game_service.table_3_5_row(series.strategy)
        rows.append(row)
    result = {"games": p.games, "seed": p.seed, "strategies": rows}
    summary = {r["strategy"]: {"wins": r["wins"], "mean_pct": r["mean_pct"], "median_pct": r["median_pct"]} for r in rows}
    return JobOutput(summary=summary, write=_store_run("voronoi", p, result))


def _run_rounds(ctx, p: RoundsParams) -> JobOutput:
    from matchlab.games import STRONG_WEAK_MIX, RoundsConfig

    cfg = RoundsConfig(rounds=p.rounds, max_step=p.max_step)
    cmp = game_service.voronoi_rounds(p.strategies or STRONG_WEAK_MIX, None, p.games, p.seed, cfg,
                                      map=lambda fn, items: ctx.map(fn, list(items), label="games", stop=0.98))
    result = cmp.to_dict()
    return JobOutput(summary={"ranking": result["ranking"]}, write=_store_run("voronoi-rounds", p, result))


register(JobKind(name="stpg-game", params=StpgGameParams, run=_run_stpg_game, time_limit_s=600,
                 description="one Space-Time Possession Game, stored as a match for the viewer (thesis §3.2)"))
def _pairs(strategies: list[str] | None, default: int, ordered: bool = False) -> int:
    n = len(strategies) if strategies else default
    return n * (n - 1) // (1 if ordered else 2)


# Sized to the work, measured here: an STPG game ~0.25 s, a one-round Voronoi game ~0.04 s, an
# N-round game ~0.01 s a round; the limits leave about ten times that.
register(JobKind(name="stpg-tournament", params=TournamentParams, run=_run_tournament, time_limit_s=6 * 3600,
                 time_limit=lambda p: 120 + 2.5 * p.games * _pairs(p.strategies, 10, p.ordered),
                 description="every pairing of STPG strategies: Tables 3.3 (wins) and 3.4 (areas)"))
register(JobKind(name="voronoi-series", params=VoronoiSeriesParams, run=_run_voronoi_series, time_limit_s=6 * 3600,
                 time_limit=lambda p: 120 + 0.5 * p.games * (len(p.strategies) if p.strategies else 10),
                 description="one-round Voronoi games per strategy: Table 3.5 and Fig. 3.16"))
register(JobKind(name="voronoi-rounds", params=RoundsParams, run=_run_rounds, time_limit_s=6 * 3600,
                 time_limit=lambda p: 120 + 0.1 * p.games * p.rounds * (len(p.strategies) if p.strategies else 3) ** 2,
                 description="N-round Voronoi games: strong vs weak vs mixed marking over time (§3.5)"))
