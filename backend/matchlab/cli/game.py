"""`matchlab game ...`: the spatial games of thesis chapter 3.

- ``game stpg --home A --away B --seed S``: one Space-Time Possession Game (§3.2).
- ``game stpg --tournament --games 10``: Tables 3.3 (wins) and 3.4 (average areas).
- ``game voronoi --strategy NAME|all --games 100 --seed 0``: Table 3.5 and Fig. 3.16.
- ``game voronoi-rounds --home A --away B`` or ``--compare``: the N-round game (§3.5).

Long runs show a progress bar on stderr (not with ``--json``); ``--workers N`` plays the games
in N processes.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from typing import Annotated, Callable, Iterator

import numpy as np
import typer

from matchlab.cli.output import command, echo_json, progress

Workers = Annotated[int, typer.Option("--workers", min=1, help="processes to play games in")]
Json = Annotated[bool, typer.Option("--json", help="print one JSON object")]


@contextmanager
def _mapper(workers: int) -> Iterator[Callable]:
    if workers <= 1:
        yield map
        return
    with ProcessPoolExecutor(workers) as pool:
        yield lambda fn, items: pool.map(fn, items, chunksize=4)


def _bar(label: str, total: int, enabled: bool) -> Callable:
    return lambda results: progress(results, label, enabled=enabled, total=total)


def _names(csv: str | None) -> list[str] | None:
    return [s.strip() for s in csv.split(",") if s.strip()] if csv else None


def _table(title: str, names: list[str], rows: np.ndarray, extra: list, fmt: str,
           extra_label: str = "total", diagonal: bool = False) -> None:
    typer.echo(title)
    typer.echo(f"{'':>14}" + "".join(f"{n[:8]:>9}" for n in names) + f"{extra_label:>9}")
    for i, name in enumerate(names):
        cells = "".join(f"{'-':>9}" if i == j and not diagonal else f"{rows[i, j]:>9{fmt}}"
                        for j in range(len(names)))
        typer.echo(f"{name[:14]:>14}{cells}{extra[i]:>9{fmt}}")


def stpg(
    home: Annotated[str, typer.Option(help="home strategy (left team)")] = "Cooperative",
    away: Annotated[str, typer.Option(help="away strategy (right team)")] = "Team Grow",
    seed: int = 0,
    tournament: Annotated[bool, typer.Option("--tournament", help="every pairing")] = False,
    games: Annotated[int, typer.Option(min=1, help="games per pairing")] = 10,
    ordered: Annotated[bool, typer.Option("--ordered",
                                          help="play both orders of each pair")] = False,
    strategies: Annotated[str | None, typer.Option(help="comma-separated subset")] = None,
    width: int = 31, height: int = 21, players: int = 5, ticks: int = 100,
    condition: Annotated[str, typer.Option(help="winning condition i..vii")] = "i",
    cells: Annotated[int, typer.Option(help="M for conditions iii-vi")] = 0,
    hold: Annotated[int, typer.Option(help="N for conditions v-vi")] = 0,
    history: Annotated[bool, typer.Option("--history", help="include per-tick areas")] = False,
    workers: Workers = 1,
    as_json: Json = False,
):
    """One Space-Time Possession Game, or a tournament (Tables 3.3-3.4)."""
    from matchlab.services import games as game_service

    cfg = game_service.stpg_config(width=width, height=height, players=players, ticks=ticks,
                                   condition=condition, cells=cells, hold=hold)
    if not tournament:
        g = game_service.play_stpg(cfg, home, away, seed)
        d = {"home": g.home, "away": g.away, "seed": seed, "winner": g.winner,
             "end_tick": g.end_tick, "area_pct": [round(v, 2) for v in g.final_area_pct],
             "area_cells": g.areas[-1].tolist(), "grid": [width, height]}
        if history:
            d["areas_by_tick"] = g.areas.tolist()
        if as_json:
            echo_json(d)
            return
        result = {None: "draw", 0: f"{g.home} (home) wins", 1: f"{g.away} (away) wins"}
        home_pct, away_pct = d["area_pct"]
        typer.echo(f"{g.home} v {g.away}, seed {seed}: {result[g.winner]} at tick "
                   f"{g.end_tick}; areas {home_pct:.2f} % / {away_pct:.2f} %")
        return
    pairing = "ordered" if ordered else "unordered"
    names = _names(strategies)
    n_tasks = game_service.tournament_size(names, games, seed, cfg, pairing)
    with _mapper(workers) as mapper:
        r = game_service.stpg_tournament(names, games, seed, cfg, pairing, map=mapper,
                                         progress=_bar("STPG games", n_tasks, not as_json))
    if as_json:
        echo_json(r.to_dict())
        return
    names = list(r.strategies)
    _table("Wins (row strategy against column strategy; Table 3.3)", names, r.wins,
           r.totals.tolist(), "d")
    _table("Average area held, % (Table 3.4)", names, r.areas,
           [round(v, 2) for v in r.mean_areas], ".2f", "average")
    typer.echo("ranking: " + ", ".join(r.ranking()))


def voronoi(
    strategy: Annotated[str, typer.Option(help="a Table 3.5 strategy, Mix or 'all'")] = "all",
    games: Annotated[int, typer.Option(min=1)] = 100,
    seed: int = 0,
    players: int = 5,
    circles: Annotated[str, typer.Option(help="weak marking's circles: bounded|delaunay")] = "bounded",
    segments: Annotated[str, typer.Option(help="weak marking's segments: overlaps (whole common parts "
                                               "of circles) | cells (every cell of the arrangement)")] = "overlaps",
    workers: Workers = 1,
    as_json: Json = False,
):
    """One-round Voronoi games against random opponents (Table 3.5, Fig. 3.16)."""
    from matchlab.games import TABLE_3_5_ROWS, Arena
    from matchlab.services import games as game_service

    names = list(TABLE_3_5_ROWS) if strategy.lower() == "all" else [strategy]
    arena = Arena(circles=circles, segments=segments)
    with _mapper(workers) as mapper:
        out = [s.to_dict() for s in game_service.voronoi_series(
            names, games, seed, players=players, arena=arena, map_for=lambda _i, _name: mapper,
            progress_for=lambda name: _bar(name, games, not as_json))]
    if as_json:
        echo_json(out[0] if len(out) == 1 else {"strategies": out})
        return
    typer.echo(f"{'strategy':<18}{'wins':>6}{'mean %':>9}{'median %':>10}  "
               "histogram (5 % bins)")
    for d in out:
        hist = " ".join(str(c) for c in d["histogram"]["counts"])
        typer.echo(f"{d['strategy']:<18}{d['wins']:>6}{d['mean_pct']:>9.1f}"
                   f"{d['median_pct']:>10.1f}  {hist}")


def voronoi_rounds(
    home: Annotated[str, typer.Option(help="home placement strategy")] = "Mix",
    away: Annotated[str, typer.Option(help="away placement strategy")] = "One-on-one",
    compare: Annotated[bool, typer.Option("--compare",
                                          help="strong v weak v mix, all pairs")] = False,
    strategies: Annotated[str | None,
                          typer.Option(help="comma-separated, for --compare")] = None,
    rounds: Annotated[int, typer.Option(min=1)] = 50,
    max_step: Annotated[float, typer.Option(help="largest move per round, arena units")] = 2.0,
    games: Annotated[int, typer.Option(min=1)] = 10,
    seed: int = 0,
    workers: Workers = 1,
    as_json: Json = False,
):
    """N-round Voronoi games: simultaneous moves of at most --max-step per round (§3.5)."""
    from matchlab.games import STRONG_WEAK_MIX, RoundsConfig
    from matchlab.services import games as game_service

    cfg = RoundsConfig(rounds=rounds, max_step=max_step)
    names = _names(strategies) or list(STRONG_WEAK_MIX)
    pairs = (names, None) if compare else ([home], [away])
    total = games * (len(names) ** 2 if compare else 1)
    with _mapper(workers) as mapper:
        r = game_service.voronoi_rounds(pairs[0], pairs[1], games, seed, cfg, map=mapper,
                                        progress=_bar("N-round games", total, not as_json))
    if as_json:
        echo_json(r.to_dict())
        return
    final = r.mean_pct[:, :, -1]
    if not compare:
        typer.echo(f"{r.strategies[0]} v {r.opponents[0]}, {games} games of {rounds} rounds: "
                   f"home wins {r.wins[0, 0]}, final area {final[0, 0]:.1f} %, mean over "
                   f"rounds {r.mean_pct[0, 0, 1:].mean():.1f} %")
        return
    _table("Home area after the last round, % (mean over games)", list(r.strategies),
           final, [round(v, 1) for v in r.overall_pct[:, 1:].mean(1)], ".1f",
           "all rnds", diagonal=True)
    typer.echo("ranking by area over all rounds: " + ", ".join(r.ranking()))


def register(app: typer.Typer) -> None:
    game_app = typer.Typer(help="Spatial games: Space-Time Possession Game, Voronoi games.", no_args_is_help=True)
    app.add_typer(game_app, name="game")
    command(game_app, stpg, "stpg")
    command(game_app, voronoi, "voronoi")
    command(game_app, voronoi_rounds, "voronoi-rounds")
