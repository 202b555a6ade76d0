"""`matchlab learn`: the loop of thesis Fig. 5.4 on our own simulated matches.

    matchlab learn --opponent role --start 3 --generations 3 --matches 4 --minutes 2 --seed 0 \\
        --held-out-seeds 9101,9102 [--json]

Each generation plays, abstracts our team's primitives of every match so far and builds the next
strategy from the best hubs; the start and the learnt strategy then play the held-out seeds. The
run is stored (matches, analysis runs, hubs, strategies, linked by the learn run) unless
``--no-store``.
"""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from matchlab.cli.output import command, echo_json
from matchlab.errors import AnalysisError


def _seeds(text: str) -> tuple[int, ...]:
    try:
        seeds = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise AnalysisError(f"--held-out-seeds: comma-separated integers, not {text!r}") from None
    if not seeds:
        raise AnalysisError("--held-out-seeds: give at least one seed")
    return seeds


def _label(name: str) -> str:
    """Chapter 5's x-number of a rebuildable variable (its name when it has none)."""
    from matchlab.control.variables import CHAPTER5

    return next((label for label, n in CHAPTER5.items() if n == name), name)


def _pm(fig: dict) -> str:
    if fig["goal_difference"] is None:
        return "–"
    iv = fig["interval"]
    return f"{fig['goal_difference']:+.2f}" + (f" [{iv[0]:+.2f}, {iv[1]:+.2f}]" if iv else "")


def learn(
    opponent: Annotated[str, typer.Option(help="the other team: role, random, stationary, or a strategy of ours "
                                               "(1-5 or stored:ID)")] = "role",
    start: Annotated[str, typer.Option(help="the starting strategy: 1-5 (thesis Table 5.1) or stored:ID")] = "3",
    generations: Annotated[int, typer.Option(min=1, max=50, help="generations to play and abstract")] = 3,
    matches: Annotated[int, typer.Option(min=2, max=50, help="matches per generation")] = 4,
    minutes: Annotated[float, typer.Option(help="length of each match (two halves)")] = 2.0,
    seed: Annotated[int, typer.Option(help="first learning seed (generation g plays seed + g * matches ...)")] = 0,
    held_out_seeds: Annotated[str, typer.Option(help="seeds the start and learnt strategies are compared on, "
                                                     "never used while learning")] = "9101,9102",
    method: Annotated[str, typer.Option(help="controller: ours, thesis or thesis-full")] = "ours",
    sub_plays: Annotated[bool, typer.Option("--sub-plays/--no-sub-plays",
                                            help="also abstract IHIP, IHOP, IAIP, IAOP")] = True,
    max_variables: Annotated[int, typer.Option(min=1, max=20, help="own variables per representative")] = 7,
    desirable: Annotated[str, typer.Option(help="own: our primitives of matches above our median goal difference; "
                                                "winners: every primitive of a match's winner, ours or the "
                                                "opponent's (Listing 4.3)")] = "own",
    keep: Annotated[str, typer.Option(help="the learnt strategy: best (of those built and played, on their own "
                                           "learning matches) or last (built from every match, never played)")] = "best",
    ball_play: Annotated[Optional[bool], typer.Option("--ball-play/--no-ball-play", help="goalkeeper, ball carrier "
                         "and defender before the rebuild (default: on with ours, off with the thesis's methods)")] = None,
    store: Annotated[bool, typer.Option("--store/--no-store", help="store the run and what it links")] = True,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
):
    """Learn a strategy from our own matches: play, abstract, rebuild, play on (thesis §5.5)."""
    from matchlab.cli.control import _session, _strategy
    from matchlab.cli.output import progress_bar
    from matchlab.services import learning

    settings = learning.LearnSettings(opponent=opponent, start=start, generations=generations, matches=matches,
                                      minutes=minutes, seed=seed, held_out_seeds=_seeds(held_out_seeds),
                                      method=method, sub_plays=sub_plays, max_variables=max_variables,
                                      desirable=desirable, keep=keep, ball_play=ball_play).checked()
    first = _strategy(start)
    other = _strategy(opponent) if settings.opponent_is_strategy else None
    with progress_bar("learning") as update:
        result = learning.learn(settings, first, opponent=other, progress=lambda f, _m: update(f))
    refs = None
    if store:
        with _session() as s:  # everything compressed already: a short write transaction
            refs = learning.store(s, result)
    rep = learning.report(result, refs)
    if as_json:
        echo_json(rep)
        return
    typer.echo(f"learning {result.start.name} vs {opponent}: {generations} generations x {matches} matches of "
               f"{minutes:g} min (seeds {seed}-{seed + generations * matches - 1})")
    for g in rep["generations"]:
        typer.echo(f"  generation {g['generation']}: {g['strategy_name']:<22} goal difference {_pm(g)}  "
                   f"W{g['wins']} D{g['draws']} L{g['losses']}  -> "
                   + (", ".join(f"{h['play']} from {h['concept']} hub <{', '.join(map(_label, h['rebuildable']))}>"
                                for h in g["hubs"]) or "no new hub"))
    h = rep["held_out"]
    typer.echo(f"held out (seeds {', '.join(map(str, h['seeds']))}):")
    for side in ("start", "learnt"):
        f = h[side]
        typer.echo(f"  {side:<7} goal difference {_pm(f)}  W{f['wins']} D{f['draws']} L{f['losses']}")
    typer.echo(f"  learnt - start, paired by seed: {_pm(h['learnt_minus_start'])}")
    played_in = rep["learnt"]["played_in"]
    typer.echo(f"learnt: {result.learnt.name}" + (f" (played in generation {', '.join(map(str, played_in))})"
                                                   if played_in else " (never played while learning)"))
    if refs:
        typer.echo(f"stored as learn run #{refs['run_id']}; learnt strategy {refs['learnt']}")


def register(app: typer.Typer) -> None:
    command(app, learn)
