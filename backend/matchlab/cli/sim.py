"""`matchlab sim ...`: simulated Mirosot/VSS matches, tournaments, the FIRASim-speaking server, Appendix A.

    matchlab sim match --home role --away role --seed 0 --minutes 10 --out F.jsonl [--store]
    matchlab sim tournament --teams role,random,stationary --games 1 --minutes 2
    matchlab sim serve [--vision 224.0.0.1:10002] [--commands 127.0.0.1:20011] [--yellow role]
    matchlab sim bench goto|static|moving
    matchlab sim teams
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from matchlab.cli.output import command, echo_json, fail

League = Annotated[str, typer.Option(help="mirosot (5 v 5, 2.2 x 1.8 m) or vss (3 v 3, 1.5 x 1.3 m)")]
Robots = Annotated[Optional[int], typer.Option(help="robots a side (default: the league's)")]
AsJson = Annotated[bool, typer.Option("--json", help="print the result as one JSON object")]


def _bar(enabled: bool):
    """A rich progress bar on stderr (a terminal only) and its update function."""
    if not enabled or not sys.stderr.isatty():
        return None, None
    from rich.progress import Progress

    bar = Progress(transient=True)
    task = bar.add_task("simulating", total=1.0)
    return bar, (lambda f: bar.update(task, completed=f))


def match(
    home: Annotated[str, typer.Option(help="left team: role, random or stationary")] = "role",
    away: Annotated[str, typer.Option(help="right team")] = "role",
    seed: Annotated[int, typer.Option(help="one seed, one match, byte for byte")] = 0,
    minutes: Annotated[float, typer.Option(help="whole match (two halves)")] = 10.0,
    out: Annotated[Optional[Path], typer.Option(help="write the tracking log: F.jsonl (JSON Lines) or F.csv")] = None,
    store: Annotated[bool, typer.Option("--store", help="store it in the database (like matchlab import)")] = False,
    league: League = "mirosot",
    robots: Robots = None,
    noise: Annotated[bool, typer.Option(help="vision noise on what the teams see")] = True,
    latency: Annotated[int, typer.Option(help="vision latency, frames")] = 0,
    drop_rate: Annotated[float, typer.Option(help="share of camera frames lost")] = 0.0,
    goal_area_rule: Annotated[bool, typer.Option(help="free kick when two defenders crowd their goal area")] = False,
    step_ms: Annotated[float, typer.Option(help="physics step, ms")] = 16.0,
    frame_steps: Annotated[int, typer.Option(help="physics steps per camera frame")] = 2,
    live: Annotated[Optional[str], typer.Option(help="publish to this live channel of the running service")] = None,
    realtime: Annotated[bool, typer.Option("--realtime", help="pace the match in real time (default: flat out)")] = False,
    as_json: AsJson = False,
):
    """Play one simulated match and write / store it as a tracking log (info, space, events read it)."""
    from matchlab.services import simulation
    from matchlab.sim.match import MatchConfig

    cfg = MatchConfig(home=home, away=away, league=league, robots=robots, minutes=minutes, seed=seed,
                      step_ms=step_ms, frame_steps=frame_steps, noise=noise, latency_frames=latency,
                      drop_rate=drop_rate, goal_area_rule=goal_area_rule).checked()
    if out is not None and out.suffix.lower() not in (".jsonl", ".csv"):
        fail(f"--out must end in .jsonl or .csv, not '{out.suffix}'")
    from matchlab.live.publisher import service_publisher

    pub = service_publisher(live, simulation.channel_meta(cfg)) if live else None
    if pub is not None and pub.error:
        typer.echo(f"warning: {pub.error} (no live view)", err=True)
    bar, update = _bar(not as_json)
    try:
        if bar is not None:
            bar.start()
        from matchlab.robots.clock import RealClock

        sim = simulation.simulate(cfg, progress=update, live=pub.send if pub is not None and pub.connected else None,
                                  clock=RealClock() if realtime else None)
    finally:
        if bar is not None:
            bar.stop()
        if pub is not None:
            pub.close()
    result = simulation.summary(sim)
    if out is not None:
        if out.suffix.lower() == ".jsonl":
            out.write_bytes(sim.data)
        else:
            from matchlab.io.tracking import write_tracking_csv

            write_tracking_csv(sim.match, out)
        result["out"] = str(out)
    if store:
        result["match_id"], result["created"] = _store(sim)
    if as_json:
        echo_json(result)
        return
    (l_, r_), (ls, rs) = result["teams"], result["score"]
    typer.echo(f"{l_} {ls} - {rs} {r_}  ({result['frames']} frames at {result['frame_rate_hz']:g} Hz, seed {seed})")
    for e in result["events"]:
        typer.echo(f"  {e['name']:<12} goals {e['goals']}, passes {e['passes']} ({e['successful_passes']} successful),"
                   f" shots {e['shots']}, possession {e['possession_pct']:.1f} %")
    if out is not None:
        typer.echo(f"wrote {out}")
    if store:
        typer.echo(f"{'stored' if result['created'] else 'already stored'} as match #{result['match_id']}")


def _store(sim) -> tuple[int, bool]:
    from matchlab.services import simulation
    from matchlab.settings import get_settings
    from matchlab.store.db import session_scope, upgrade

    settings = get_settings()
    settings.ensure_dirs()
    url = settings.resolved_database_url
    upgrade(url)
    blob = sim.match.to_npz_bytes()  # before the write transaction: a running service shares the database
    with session_scope(url) as session:
        return simulation.store(session, sim, blob)


def tournament(
    teams: Annotated[str, typer.Option(help="comma-separated team names")] = "role,random,stationary",
    games: Annotated[int, typer.Option(help="matches per ordered pairing")] = 1,
    minutes: Annotated[float, typer.Option(help="length of each match")] = 2.0,
    seed: int = 0,
    league: League = "mirosot",
    robots: Robots = None,
    workers: Annotated[int, typer.Option(help="processes to play matches in")] = 1,
    as_json: AsJson = False,
):
    """Every ordered pair of teams plays GAMES matches: the league table."""
    from concurrent.futures import ProcessPoolExecutor

    from matchlab.cli.output import progress
    from matchlab.services import simulation
    from matchlab.sim.match import MatchConfig

    names = [t.strip() for t in teams.split(",") if t.strip()]
    base = MatchConfig(league=league, robots=robots, minutes=minutes).checked()
    bar = (lambda it: progress(it, "matches", total=simulation.tournament_size(names, games))) if not as_json else None
    if workers > 1:
        with ProcessPoolExecutor(workers) as ex:
            result = simulation.tournament(names, games=games, seed=seed, base=base, map=ex.map, progress=bar)
    else:
        result = simulation.tournament(names, games=games, seed=seed, base=base, progress=bar)
    if as_json:
        echo_json(result)
        return
    typer.echo(f"{'team':<12}{'P':>4}{'W':>4}{'D':>4}{'L':>4}{'GF':>5}{'GA':>5}{'Pts':>5}{'passes':>8}")
    for r in result["table"]:
        typer.echo(f"{r['team']:<12}{r['played']:>4}{r['won']:>4}{r['drawn']:>4}{r['lost']:>4}{r['goals_for']:>5}"
                   f"{r['goals_against']:>5}{r['points']:>5}{r['passes']:>8}")


def _address(text: str, default_port: int) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host:
        return text, default_port
    try:
        return host, int(port)
    except ValueError:
        fail(f"bad address {text!r}: expected HOST:PORT")


def serve(
    vision: Annotated[str, typer.Option(help="where vision goes: multicast group or unicast HOST:PORT")] = "224.0.0.1:10002",
    commands: Annotated[str, typer.Option(help="where commands are read, HOST:PORT (FIRASim binds 0.0.0.0)")] = "127.0.0.1:20011",
    interface: Annotated[str, typer.Option(help="interface address multicast leaves from")] = "127.0.0.1",
    league: League = "mirosot",
    robots: Robots = None,
    blue: Annotated[str, typer.Option(help="'external' (UDP commands) or a built-in team")] = "external",
    yellow: Annotated[str, typer.Option(help="'external' or a built-in team (role, random, stationary)")] = "external",
    blue_side: Annotated[str, typer.Option(help="left or right (FIRASim puts blue on the right)")] = "right",
    wheel_radius: Annotated[float, typer.Option(help="m; command rad/s x this = rim speed (FIRASim: 0.02)")] = 0.02,
    referee: Annotated[bool, typer.Option(help="count goals, kick off again, free balls")] = True,
    command_timeout: Annotated[Optional[float], typer.Option(help="s; stop a robot without commands this long (FIRASim: never)")] = None,
    seconds: Annotated[Optional[float], typer.Option(help="stop after this long (default: until Ctrl-C)")] = None,
    as_json: AsJson = False,
):
    """Run the world in real time behind FIRASim's protocol (vision Environment out, command Packet in)."""
    from matchlab.sim.serve import FiraServer, ServeConfig
    from matchlab.wire import fira

    vhost, vport = _address(vision, fira.VISION_PORT)
    chost, cport = _address(commands, fira.COMMAND_PORT)
    cfg = ServeConfig(league=league, robots=robots, vision_address=vhost, vision_port=vport, interface=interface,
                      bind=chost, command_port=cport, wheel_radius=wheel_radius, blue_side=blue_side, blue=blue,
                      yellow=yellow, referee=referee, command_timeout=command_timeout)
    try:
        server = FiraServer(cfg)
    except OSError as exc:
        fail(f"cannot open the sockets: {exc}")
    signal.signal(signal.SIGTERM, lambda *_: server.stop())
    if not as_json:
        host, port = server.command_address
        typer.echo(f"FIRASim protocol: vision -> {vhost}:{vport}, commands <- {host}:{port} "
                   f"({league}, blue {blue} on the {blue_side}, yellow {yellow}); Ctrl-C stops", err=True)
    try:
        server.serve(frames=None if seconds is None else int(seconds / server.frame_s))
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    stats = server.stats.to_dict()
    stats["goals"] = list(server.referee.score) if server.referee is not None else [0, 0]
    if as_json:
        echo_json(stats)
    else:
        typer.echo(f"{stats['frames']} frames sent; {stats['datagrams']} command datagrams, {stats['commands']} commands"
                   f" applied, {stats['malformed']} malformed, {stats['unknown_robot']} for unknown robots,"
                   f" {stats['ignored']} for built-in teams", err=True)


def bench(
    which: Annotated[str, typer.Argument(help="goto, static or moving (thesis A.5, A.6, A.7)")],
    trials: Annotated[Optional[int], typer.Option(help="runs (default: GoTo 20, the thesis's shot counts)")] = None,
    noise: Annotated[bool, typer.Option(help="vision noise (Appendix A.1)")] = True,
    seed: int = 0,
    as_json: AsJson = False,
):
    """An Appendix A robot benchmark on the simulator, ours beside the thesis's figures."""
    from matchlab.sim import appendix_a as A

    if which == "goto":
        out = {}
        for method in ("trajectory", "pd"):
            runs = [A.goto_trial(method=method, seed=seed + s, noise=noise) for s in range(trials or 20)]
            secs = [r.seconds for r in runs]
            out[method] = {"runs": len(runs), "arrived": sum(r.arrived for r in runs),
                           "mean_s": round(sum(secs) / len(secs), 3), "min_s": min(secs), "max_s": max(secs)}
        out["thesis_s"] = A.THESIS_GOTO_TABLE
        lines = [f"GoTo 150 cm within 2.5 cm: {m} mean {v['mean_s']:.2f} s (min {v['min_s']:.2f}, max {v['max_s']:.2f})"
                 for m, v in out.items() if m != "thesis_s"] + [f"thesis best (GoTo 1): {A.THESIS_GOTO_S} s"]
    elif which == "static":
        rows = []
        for k in range(1, 9):
            s = A.summary(A.static_ball(k, trials=trials or A.THESIS_STATIC_SHOTS[k - 1], seed=seed, noise=noise))
            rows.append({"position": f"p{k}", **s, "thesis_pct": A.THESIS_STATIC[k - 1]})
        out = {"positions": rows}
        lines = [f"{r['position']}: {r['goals']}/{r['trials']} = {r['goal_pct']:.0f} %  (thesis {r['thesis_pct']} %)"
                 for r in rows]
    elif which == "moving":
        s = A.summary(A.moving_ball(trials=trials or A.THESIS_MOVING["trials"], seed=seed, noise=noise))
        out = {**s, "thesis": A.THESIS_MOVING}
        lines = [f"moving ball: {s['trials']} trials, hit {s['hits']}, goal {s['goals']}  "
                 f"(thesis: 149 trials, hit 64, goal 55)"]
    else:
        fail(f"unknown benchmark {which!r}; expected goto, static or moving")
    if as_json:
        echo_json(out)
    else:
        for line in lines:
            typer.echo(line)


def teams(as_json: AsJson = False):
    """The built-in teams."""
    from matchlab.teams import TEAMS

    out = {name: (cls.__doc__ or "").strip().splitlines()[0] for name, cls in sorted(TEAMS.items())}
    if as_json:
        echo_json(out)
    else:
        for name, doc in out.items():
            typer.echo(f"{name:<12}{doc}")


def register(app: typer.Typer) -> None:
    sim_app = typer.Typer(help="Simulated robot football (Mirosot/VSS on pymunk; thesis §2.3, §5.4, Appendix A).",
                          no_args_is_help=True)
    for fn in (match, tournament, serve, bench, teams):
        command(sim_app, fn)
    app.add_typer(sim_app, name="sim")
