"""Job kinds of the spatial games (thesis chapter 3): one Space-Time Possession Game (stored as a
match the viewer replays), STPG tournaments (Tables 3.3-3.4), one-round Voronoi series
(Table 3.5, Fig. 3.16) and N-round comparisons (§3.5). Their games fan out through
``ctx.map``: over Dask when ``MATCHLAB_DASK_ADDRESS`` is set, in the worker otherwise."""

from __future__ import annotations

from pydantic import BaseModel, Field, field_validator, model_validator

from matchlab.errors import AnalysisError
from matchlab.jobs.kinds import BASE_MEMORY_BYTES, Cost, JobKind, JobOutput, register
from matchlab.services import games as game_service


class StpgRules(BaseModel):
    width: int = Field(31, ge=4, le=200)
    height: int = Field(21, ge=3, le=200)
    players: int = Field(5, ge=1, le=20)
    ticks: int = Field(100, ge=1, le=2000)
    condition: str = Field("i", description="winning condition i..vii (thesis §3.2.1)")
    cells: int = Field(0, ge=0, le=200 * 200, description="M for conditions iii-vi (at most the grid's cells)")
    hold: int = Field(0, ge=0, le=2000, description="N for conditions v-vi (at most the ticks)")

    @model_validator(mode="after")
    def _rules(self):
        if self.cells > self.width * self.height:
            raise ValueError(f"cells (M) = {self.cells} is more than the grid's {self.width * self.height} cells")
        if self.hold > self.ticks:
            raise ValueError(f"hold (N) = {self.hold} is more than the game's {self.ticks} ticks")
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
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed")

    @field_validator("home", "away")
    @classmethod
    def _strategy(cls, v: str) -> str:
        return _stpg_names([v])[0]


class TournamentParams(StpgRules):
    games: int = Field(10, ge=1, le=200, description="games per pairing (the thesis plays 10)")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed")
    strategies: list[str] | None = Field(None, description="default: all ten of §3.2.2")
    ordered: bool = Field(False, description="play both orders of each pair (the thesis plays 45 unordered pairs)")

    @field_validator("strategies")
    @classmethod
    def _strategies(cls, v):
        return _stpg_names(v)


class VoronoiSeriesParams(BaseModel):
    strategies: list[str] | None = Field(None, description="default: all ten of Table 3.5")
    games: int = Field(100, ge=1, le=2000)
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed")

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
    seed: int = Field(0, ge=0, le=2**32 - 1, description="random seed")

    @field_validator("strategies")
    @classmethod
    def _strategies(cls, v):
        from matchlab.games import VORONOI_STRATEGIES

        return _known(v, VORONOI_STRATEGIES)


def _store_run(game: str, params: BaseModel, results: dict, match=None):
    blob = None if match is None else match.to_npz_bytes()  # here: write() runs in the job's final transaction

    def write(session) -> dict:
        return game_service.store_game_run(session, game, params.model_dump(mode="json"), results, match, blob)

    return write


def _forget_grids(run):
    """The kind's run, after which the worker process lets go of the game's distance table
    (2 C^2 bytes, kept for the next game of a tournament): the next job in this process starts
    from its base memory, as its estimate assumes."""
    def wrapped(ctx, p):
        from matchlab.games.grid import distance_table

        try:
            return run(ctx, p)
        finally:
            distance_table.cache_clear()

    return wrapped


@_forget_grids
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


@_forget_grids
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


def _pairs(strategies: list[str] | None, default: int, ordered: bool = False) -> int:
    n = len(strategies) if strategies else default
    return n * (n - 1) // (1 if ordered else 2)


# Measured here (benchmarks/job_caps.py prints the figures of the last run): a game's memory is
# its chessboard distance table, 2 C^2 bytes for C = width x height cells (built once, shared
# by the game's players and, in a tournament, by its games), plus ~16 bytes per cell and tick of
# history (positions, ownership, the replay); its time is ~7 ns per table entry to build, then
# per move (a player a tick) ~50 us plus ~10 ns per cell. 140 x 140, 20 ticks: 0.83 GB
# resident, 2.5 s.
TABLE_ENTRY_S = 7e-9


def _stpg_game_cost(p: StpgRules) -> tuple[float, float, float]:
    """(memory bytes, seconds to build the table, seconds to play) of one game."""
    c = p.width * p.height
    memory = 2.0 * c * c + 16.0 * c * (p.ticks + 1)
    return memory, TABLE_ENTRY_S * c * c, p.ticks * 2 * p.players * (5e-5 + 1e-8 * c)


def _grid_what(p: StpgRules) -> str:
    return f"{p.width} x {p.height} cells, {p.players} a side, {p.ticks} ticks"


def _stpg_cost(p: StpgGameParams, _session, _settings) -> Cost:
    memory, table_s, play_s = _stpg_game_cost(p)
    return Cost(BASE_MEMORY_BYTES + memory, table_s + play_s, ("width", "height", "ticks", "players"),
                f"one game of {_grid_what(p)}")


def _tournament_cost(p: TournamentParams, _session, _settings) -> Cost:
    # Games run one after another in the worker (or one per Dask worker, each as large).
    memory, table_s, play_s = _stpg_game_cost(p)
    games = p.games * _pairs(p.strategies, 10, p.ordered)
    return Cost(BASE_MEMORY_BYTES + memory, table_s + games * play_s,
                ("games", "width", "height", "ticks", "players", "strategies"), f"{games} games of {_grid_what(p)}")


# A one-round Voronoi game ~0.04 s, an N-round game ~0.01 s a round and pair of strategies;
# both hold a few markers and a Voronoi diagram at a time (tens of MB).
def _series_cost(p: VoronoiSeriesParams, _session, _settings) -> Cost:
    n = len(p.strategies) if p.strategies else 10
    return Cost(BASE_MEMORY_BYTES + (64 << 20), 0.04 * p.games * n, ("games", "strategies"),
                f"{p.games} one-round games for each of {n} strategies")


def _rounds_cost(p: RoundsParams, _session, _settings) -> Cost:
    n = len(p.strategies) if p.strategies else 5  # STRONG_WEAK_MIX
    return Cost(BASE_MEMORY_BYTES + (64 << 20), 0.01 * p.games * p.rounds * n * n, ("games", "rounds", "strategies"),
                f"{p.games} games of {p.rounds} rounds for {n * n} pairings")


register(JobKind(name="stpg-game", params=StpgGameParams, run=_run_stpg_game, cost=_stpg_cost, time_limit_s=3600,
                 description="one Space-Time Possession Game, stored as a match for the viewer (thesis §3.2)"))
register(JobKind(name="stpg-tournament", params=TournamentParams, run=_run_tournament, cost=_tournament_cost,
                 time_limit_s=6 * 3600,
                 description="every pairing of STPG strategies: Tables 3.3 (wins) and 3.4 (areas)"))
register(JobKind(name="voronoi-series", params=VoronoiSeriesParams, run=_run_voronoi_series, cost=_series_cost,
                 time_limit_s=6 * 3600, description="one-round Voronoi games per strategy: Table 3.5 and Fig. 3.16"))
register(JobKind(name="voronoi-rounds", params=RoundsParams, run=_run_rounds, cost=_rounds_cost,
                 time_limit_s=6 * 3600,
                 description="N-round Voronoi games: strong vs weak vs mixed marking over time (§3.5)"))
