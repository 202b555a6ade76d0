"""`matchlab control ...`: the representative controller of thesis ch. 5.

    matchlab control strategies                      Table 5.1's strategies and the stored ones
    matchlab control targets --strategy 3 --frames F.jsonl --json
    matchlab control match --strategy 3 --seed 0 --minutes 10 [--method thesis] [--store]
    matchlab control evaluate --frames 1000 [--simulate --minutes 10]     Table 5.6
    matchlab control strategy --analysis 4 --hub 17 [--analysis 5 --hub 3]   a strategy from hubs
    matchlab control tournament --teams 1,2,3,4,5,role,random,stationary --seeds K --minutes M [--versus role]

``--method ours`` (exact selection on segment targets with hysteresis) or ``thesis`` (Listing
5.4's greedy on Listing 5.2's Delaunay targets); ``--selection``, ``--targets``,
``--hysteresis/--no-hysteresis``, ``--predict``, ``--aim``, ``--place`` and ``--switch-zone`` change one part of it.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Optional

import typer

from matchlab.cli.output import command, echo_json
from matchlab.errors import AnalysisError, LogFormatError

Json = Annotated[bool, typer.Option("--json", help="print JSON")]
StrategyOpt = Annotated[str, typer.Option("--strategy", help="1-5 (thesis Table 5.1) or stored:ID")]
Method = Annotated[str, typer.Option(help="ours (exact + segments + hysteresis), thesis (greedy + Delaunay, "
                                           "Listing 5.4 as worded) or thesis-full (overvalued at the maximum)")]
Selection = Annotated[Optional[str], typer.Option(help="greedy (Listing 5.4) or exact")]
Targets = Annotated[Optional[str], typer.Option(help="delaunay (Listing 5.2) or segments")]
Hysteresis = Annotated[Optional[bool], typer.Option("--hysteresis/--no-hysteresis", help="keep plans and targets")]
Predict = Annotated[Optional[float], typer.Option(help="s of ball prediction (0: off)")]
Aim = Annotated[Optional[str], typer.Option(help="exact selection stays close to: slack or values")]
Place = Annotated[Optional[str], typer.Option(help="where in its segment a robot goes: near (least movement) or deep")]
SwitchZone = Annotated[Optional[float], typer.Option(help="m: with the ball this near the halfway line, the other "
                                                          "representative is a soft second aim (0: off)")]


def _settings(method: str, selection, targets, hysteresis, predict, aim, team: int = 0, place=None, switch_zone=None):
    from matchlab.services.control import METHODS

    if method not in METHODS:
        raise AnalysisError(f"unknown method {method!r} ({', '.join(METHODS)})")
    changes = {k: v for k, v in (("selection", selection), ("targets", targets), ("hysteresis", hysteresis),
                                 ("predict", predict), ("aim", aim), ("place", place), ("switch_zone", switch_zone))
               if v is not None}
    return replace(METHODS[method], team=team, **changes)


def _session():
    from matchlab.settings import get_settings
    from matchlab.store.db import session_scope, upgrade

    settings = get_settings()
    settings.ensure_dirs()
    url = settings.resolved_database_url
    upgrade(url)
    return session_scope(url)


def _strategy(spec):
    """The controller's strategy ``spec`` names (a :class:`StrategySpec`, or the option's text,
    parsed here at the edge)."""
    from matchlab.services.control import resolve_strategy
    from matchlab.teams.spec import StrategySpec

    spec = StrategySpec.parse(spec)
    if spec.kind == "stored":
        with _session() as s:
            return resolve_strategy(spec, s)
    return resolve_strategy(spec)


def strategies(as_json: Json = False):
    """The strategies a controller can play: Table 5.1's five and those made from stored hubs."""
    from matchlab.services.control import list_strategies

    with _session() as s:
        rows = list_strategies(s)
    if as_json:
        echo_json(rows)
        return
    for r in rows:
        typer.echo(f"{r['spec']:>10}  {r['name']}  ({r.get('description', '')})")
        for p in r["plays"]:
            reqs = " ".join(f"{q['label']}{q['relation']}{q['robots']}" for q in p["requirements"])
            typer.echo(f"{'':>12}{p['play']:<8} {reqs}")


def _read_frames(path: Path) -> list[dict]:
    """Every line of F.jsonl as a dict; a line that is not a JSON object is an error naming it."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise LogFormatError(f"cannot read: {exc.strerror}", source=str(path)) from None
    out = []
    for i, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            d = json.loads(line)
        except json.JSONDecodeError as exc:
            raise LogFormatError(f"not JSON ({exc.msg})", source=str(path), line=i) from None
        if not isinstance(d, dict):
            raise LogFormatError("expected a JSON object {\"ball\", \"home\", \"away\"}", source=str(path), line=i)
        out.append(d)
    return out


def targets(
    frames: Annotated[Path, typer.Option("--frames", help='JSON Lines: {"ball": [x, y], "home": [[x, y], ...], '
                                                           '"away": [...], "t": s (optional)} per frame, metres')],
    strategy: StrategyOpt = "1",
    method: Method = "ours",
    selection: Selection = None,
    targets_: Annotated[Optional[str], typer.Option("--targets", help="delaunay (Listing 5.2) or segments")] = None,
    hysteresis: Hysteresis = None,
    predict: Predict = None,
    aim: Aim = None,
    place: Place = None,
    switch_zone: SwitchZone = None,
    team: Annotated[int, typer.Option(help="0: home defends the goal at x = -length/2; 1: the other")] = 0,
    as_json: Json = False,
):
    """One decision per input frame, frames in order (the controller's memory runs across them):
    the valid representative, a target per robot, and which variables the targets meet."""
    from matchlab.control import Controller
    from matchlab.model.pitch import MIROSOT_PITCH

    st = _strategy(strategy)
    ctl = Controller(st, MIROSOT_PITCH, _settings(method, selection, targets_, hysteresis, predict, aim, team, place,
                                                         switch_zone))
    for k, d in enumerate(_read_frames(frames)):
        dec = ctl(d.get("ball"), d.get("home"), d.get("away"), t=d.get("t") if isinstance(d.get("t"), (int, float))
                  else None)
        out = dec.to_dict()
        if as_json:
            typer.echo(json.dumps(out))
            continue
        met = sum(out["met"].values())
        pts = " ".join("hold" if p is None else f"({p[0]:+.2f},{p[1]:+.2f})" for p in out["targets"])
        typer.echo(f"{k:5d}  {out['representative'] or out['fallback']:<8} met {met}/{len(out['met'])}  {pts}")


def match(
    strategy: StrategyOpt = "1",
    seed: Annotated[int, typer.Option(help="one seed, one match")] = 0,
    minutes: Annotated[float, typer.Option(help="whole match (two halves), at most 60")] = 10.0,
    opponent: Annotated[str, typer.Option(help="the other team: role, random or stationary")] = "role",
    method: Method = "ours",
    selection: Selection = None,
    targets_: Annotated[Optional[str], typer.Option("--targets", help="delaunay or segments")] = None,
    hysteresis: Hysteresis = None,
    predict: Predict = None,
    aim: Aim = None,
    place: Place = None,
    switch_zone: SwitchZone = None,
    ball_play: Annotated[Optional[bool], typer.Option("--ball-play/--no-ball-play", help="goalkeeper, ball carrier "
                         "and defender before the rebuild (default: on with ours, off with the thesis's methods)")] = None,
    store: Annotated[bool, typer.Option("--store", help="store the match and the controller's track")] = False,
    out: Annotated[Optional[Path], typer.Option(help="write the tracking log (F.jsonl)")] = None,
    live: Annotated[Optional[str], typer.Option(help="publish to this live channel of the running service")] = None,
    as_json: Json = False,
):
    """A simulated match: the controller drives the left team against OPPONENT (thesis §5.4)."""
    from matchlab.cli.output import progress_bar
    from matchlab.services import control
    from matchlab.services.control_match import ControlMatchParams

    p = ControlMatchParams(strategy=strategy, seed=seed, minutes=minutes, opponent=opponent, method=method,
                           selection=selection, targets=targets_, hysteresis=hysteresis, predict=predict, aim=aim,
                           place=place, switch_zone=switch_zone, ball_play=ball_play, live=live)
    st = _strategy(p.strategy)
    settings, cfg = p.settings(), p.match_config()
    pub = None
    if live:
        from matchlab.live.publisher import service_publisher

        pub = service_publisher(live, control.live_meta(st, cfg))
        if pub.error:
            typer.echo(f"warning: {pub.error} (no live view)", err=True)
    try:
        with progress_bar("simulating", enabled=not as_json) as update:
            cm = control.play(st, settings, cfg, progress=update,
                              live=pub.send if pub is not None and pub.connected else None,
                              ball=p.ball_settings())
    finally:
        if pub is not None:
            pub.close()
    result = cm.summary()
    if out is not None:
        out.write_bytes(cm.sim.data)
        result["out"] = str(out)
    if store:
        forms = control.stored_forms(cm)  # before the write transaction: a running service shares the database
        with _session() as s:
            result["match_id"], result["created"] = control.store(s, cm, forms)
    if as_json:
        echo_json(result)
        return
    (left, right), (ls, rs) = result["teams"], result["score"]
    typer.echo(f"{left} {ls} - {rs} {right}  ({result['frames']} frames, seed {seed}, {settings.method})")
    for r in result["reproduction"]:
        typer.echo(f"  {r['play']}: {r['frames_reproduced']:.1f} % frames reproduced, {r['variables_met']:.1f} % "
                   f"variables met ({r['frames']} frames in play)")
        typer.echo("    " + "  ".join(f"{v['label']}{v['relation']}{v['robots']}: {v['mean']:.2f}" for v in r["variables"]))
    lat = result["latency"]
    typer.echo(f"  targets met the representative in {result['targets_met_pct']} % of frames; controller "
               f"p50 {lat.get('p50_ms')} ms, p99 {lat.get('p99_ms')} ms")
    if store:
        typer.echo(f"{'stored' if result['created'] else 'already stored'} as match #{result['match_id']}")


def evaluate(
    strategy: Annotated[str, typer.Option("--strategy", help="all, or built-in numbers: 1,3")] = "all",
    frames: Annotated[int, typer.Option(min=10, help="frames for the controller alone")] = 1000,
    seed: int = 0,
    methods: Annotated[str, typer.Option(help="comma-separated: thesis, thesis-full, ours")] = "thesis,ours",
    simulate: Annotated[bool, typer.Option("--simulate", help="also one match per strategy and method")] = False,
    minutes: Annotated[float, typer.Option(help="length of each simulated match")] = 10.0,
    place: Place = None,
    switch_zone: SwitchZone = None,
    as_json: Json = False,
):
    """Table 5.6: % of frames reproducing the representative and % of variables met, the
    controller alone on simulated frames (and with --simulate in matches), beside the thesis."""
    from matchlab.cli.output import progress_bar
    from matchlab.services import control

    numbers = list(range(1, 6)) if strategy == "all" else [int(x) for x in strategy.split(",") if x.strip()]
    names = [m.strip() for m in methods.split(",") if m.strip()]
    unknown = [m for m in names if m not in control.METHODS]
    if unknown:
        raise AnalysisError(f"unknown method {', '.join(unknown)} ({', '.join(control.METHODS)})")
    with progress_bar("Table 5.6", enabled=not as_json) as update:
        ours = {k: v for k, v in (("place", place), ("switch_zone", switch_zone)) if v is not None}
        # --place and --switch-zone change ours only (the thesis's methods place no robot in a segment)
        chosen = {m: replace(control.METHODS[m], **ours) if m == "ours" else control.METHODS[m] for m in names}
        table = control.table_5_6(numbers, chosen, frames=frames, seed=seed,
                                  simulate=simulate, minutes=minutes, progress=lambda f, _m: update(f))
    if as_json:
        echo_json(table)
        return
    typer.echo(f"Table 5.6 -- {table['frames']} frames from {table['source']}"
               + (f"; simulated matches of {minutes:g} min" if simulate else ""))
    head = f"{'':<12}" + "".join(f"{'published ' + k:>23}" for k in ("controller", "simurosot"))
    head += "".join(f"{m + ' controller':>23}" + (f"{m + ' simulation':>23}" if simulate else "") for m in names)
    typer.echo(head + "    (% frames / % variables)")
    for row in table["rows"]:
        pub = row["published"]
        cells = "".join(f"{pub[k][0]:>14.1f} / {pub[k][1]:5.1f}" for k in ("controller", "simurosot"))
        for m in names:
            c = row[m]["controller"]
            cells += f"{c[0]:>14.1f} / {c[1]:5.1f}"
            if simulate:
                s = row[m]["simulation"]
                cells += f"{s[0]:>14.1f} / {s[1]:5.1f}"
        typer.echo(f"{row['play'] + ' ' + str(row['strategy']):<12}{cells}")


def strategy(
    analysis: Annotated[list[int], typer.Option("--analysis", help="analysis run id (one per --hub)")],
    hub: Annotated[list[int], typer.Option("--hub", help="hub id of that run")],
    base: Annotated[int, typer.Option(help="built-in strategy giving the play no hub gives")] = 1,
    name: Annotated[Optional[str], typer.Option(help="a name for it")] = None,
    as_json: Json = False,
):
    """Store a strategy made from stored hubs (rescaled 11 -> 5 a side, thesis §5.2, §4.10)."""
    from matchlab.services import control

    if len(analysis) != len(hub):
        raise AnalysisError(f"give one --hub per --analysis (got {len(analysis)} and {len(hub)})")
    with _session() as s:
        st = control.strategy_from_hubs(s, list(zip(analysis, hub)), base=base, name=name)
        sid = control.save_strategy(s, st)
    out = {"spec": f"stored:{sid}", "id": sid, **st.to_dict(), "warnings": control.strategy_warnings(st)}
    for w in out["warnings"]:
        typer.echo(f"warning: {w}", err=True)
    if as_json:
        echo_json(out)
        return
    typer.echo(f"stored as stored:{sid}  {st.name}")
    for p in st.plays:
        typer.echo(f"  {p.play:<8} " + " ".join(f"{r.label}{r.relation}{r.robots}" for r in p.requirements))
        for note in p.notes:
            typer.echo(f"    note: {note}")


def tournament(
    teams: Annotated[str, typer.Option(help="comma-separated: 1-5, stored:ID, role, random, stationary")] =
    "1,2,3,4,5,role,random,stationary",
    versus: Annotated[Optional[str], typer.Option(help="only each of TEAMS (home) against each of these")] = None,
    seeds: Annotated[int, typer.Option(min=1, max=100, help="matches per ordered pairing, seeds 0..K-1")] = 3,
    minutes: Annotated[float, typer.Option(help="length of each match")] = 10.0,
    method: Method = "ours",
    workers: Annotated[int, typer.Option(min=1, help="processes to play matches in")] = 1,
    as_json: Json = False,
):
    """Every ordered pairing of brains plays K seeds: W/D/L, goals, the mean goal difference
    with its 95 % interval, and Table 5.6 for the controlled teams (thesis further work 3)."""
    from concurrent.futures import ProcessPoolExecutor

    from matchlab.cli.output import progress
    from matchlab.services import brains
    from matchlab.services.control import METHODS

    if method not in METHODS:
        raise AnalysisError(f"unknown method {method!r} ({', '.join(METHODS)})")
    names = brains.check_teams([t for t in teams.split(",") if t.strip()])
    against = brains.check_teams([t for t in versus.split(",") if t.strip()]) if versus else None
    if any(t.startswith("stored:") for t in names + (against or [])):
        with _session() as s:
            strategies = brains.resolve(names + (against or []), s)
    else:
        strategies = brains.resolve(names + (against or []))
    total = brains.tournament_size(names, seeds, against)
    bar = (lambda it: progress(it, "matches", total=total)) if not as_json else None
    kw = dict(seeds=seeds, minutes=minutes, strategies=strategies, versus=against, method=method, progress=bar)
    if workers > 1:
        with ProcessPoolExecutor(workers) as ex:
            result = brains.tournament(names, map=ex.map, **kw)
    else:
        result = brains.tournament(names, **kw)
    if as_json:
        echo_json(result)
        return
    typer.echo(f"{'home':<12}{'away':<12}{'P':>4}{'W':>4}{'D':>4}{'L':>4}{'GF':>5}{'GA':>5}{'GD mean [95 %]':>24}"
               "   Table 5.6 (home: % frames / % variables)")
    for r in result["pairings"]:
        lo, hi = r["goal_difference_95"]
        t56 = "  ".join(f"{x['play']} {x['frames_reproduced']:.1f}/{x['variables_met']:.1f}"
                        for x in r.get("home_table_5_6", []))
        typer.echo(f"{r['home']:<12}{r['away']:<12}{r['played']:>4}{r['won']:>4}{r['drawn']:>4}{r['lost']:>4}"
                   f"{r['goals_for']:>5}{r['goals_against']:>5}{r['goal_difference_mean']:>+9.2f} [{lo:+.2f}, {hi:+.2f}]"
                   f"   {t56}")


def register(app: typer.Typer) -> None:
    control_app = typer.Typer(help="The representative controller (thesis ch. 5).", no_args_is_help=True)
    app.add_typer(control_app, name="control")
    command(control_app, strategies, "strategies")
    command(control_app, targets, "targets")
    command(control_app, match, "match")
    command(control_app, evaluate, "evaluate")
    command(control_app, strategy, "strategy")
    command(control_app, tournament, "tournament")
