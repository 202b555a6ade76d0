"""`matchlab lab ...`: the lab's loop from a terminal (vision PC in, radio out), and its status.

    matchlab lab run --vision fira://224.0.0.1:10002 --radio serial:///dev/ttyUSB0 --strategy 3
    matchlab lab run --vision fira://224.0.0.1:10002 --radio fira://127.0.0.1:20011 --strategy 3 --seconds 60
    matchlab lab status --json
"""

from __future__ import annotations

import signal
import time
from typing import Annotated, Optional

import typer

from matchlab.cli.output import command, echo_json

AsJson = Annotated[bool, typer.Option("--json", help="print the result as one JSON object")]


def run(
    vision: Annotated[str, typer.Option(help="fira://GROUP:PORT (FIRASim, matchlab sim serve), ssl://224.5.23.2:10006, "
                                             "grsim://224.5.23.2:10020; unicast HOST:PORT too; ?interface=ADDR")] = "fira://224.0.0.1:10002",
    radio: Annotated[str, typer.Option(help="serial:///dev/ttyUSB0?baud=115200, fira://HOST:PORT or grsim://HOST:PORT")] = "fira://127.0.0.1:20011",
    strategy: Annotated[str, typer.Option(help="1-5 (thesis Table 5.1), stored:ID (from hubs), role, formation, stationary")] = "3",
    colour: Annotated[str, typer.Option(help="our robots' colour: blue or yellow")] = "blue",
    side: Annotated[str, typer.Option(help="the goal we defend: left, right or auto (where our robots stand at the start)")] = "auto",
    league: Annotated[str, typer.Option(help="mirosot (5 v 5, 2.2 x 1.8 m) or vss (1.5 x 1.3 m)")] = "mirosot",
    robots: Annotated[Optional[int], typer.Option(help="robots a side (default: the league's)")] = None,
    seconds: Annotated[Optional[float], typer.Option(help="stop after this long (default: until Ctrl-C)")] = None,
    vision_timeout_ms: Annotated[float, typer.Option(help="the watchdog stops the robots after this long without vision")] = 100.0,
    scale: Annotated[Optional[float], typer.Option(help="metres per vision unit (default: 0.001 for SSL-Vision, 1 for FIRASim)")] = None,
    flip: Annotated[bool, typer.Option("--flip", help="vision's +x points at the other goal")] = False,
    record: Annotated[bool, typer.Option(help="store the session as a match")] = True,
    live: Annotated[Optional[str], typer.Option(help="publish to this live channel of the running service")] = None,
    realtime: Annotated[bool, typer.Option("--realtime", help="SCHED_FIFO for the loop where the OS allows it")] = False,
    as_json: AsJson = False,
):
    """Run the lab's loop here until Ctrl-C (or --seconds): vision in, strategy, radio out; store the session."""
    from matchlab.lab.config import LabConfig, open_loop
    from matchlab.lab.failsafe import Guardian, StopGate
    from matchlab.lab.loop import ESTOPPED, STOPPED
    from matchlab.lab.process import run_loop
    from matchlab.services import lab_sessions
    from matchlab.lab.status import claim, release
    from matchlab.settings import get_settings
    from matchlab.robots.clock import RealClock

    settings = get_settings()
    cfg = LabConfig(vision=vision, radio=radio, strategy=strategy, colour=colour, side=side, league=league,
                    robots=robots, vision_timeout_ms=vision_timeout_ms, scale=scale, flip=flip, record=record,
                    realtime=realtime)
    claim(settings.data_dir, owner="cli")
    left_behind = lab_sessions.store_left_behind(settings.data_dir, settings.resolved_database_url)
    sessions = []
    pub = _publisher(live, cfg) if live else None

    def say(ev: dict) -> None:
        if not as_json:
            typer.echo(f"{time.strftime('%H:%M:%S', time.localtime(ev['t']))} {ev['kind']}: {ev['message']}", err=True)

    # a kill -9 of this process leaves no loop to stop the robots: the guardian does; it starts
    # now, beside the loop's opening, and the loop drives once it is ready
    guard = Guardian(cfg)
    try:
        strategy = None
        if cfg.strategy.kind == "stored":  # loaded here: the loop never opens the store
            from matchlab.services.control import load_strategy
            from matchlab.store.db import upgrade

            upgrade(settings.resolved_database_url)
            strategy = load_strategy(settings.resolved_database_url, cfg.strategy)
        loop = open_loop(cfg, clock=RealClock(), strategy=strategy, on_event=say, on_session=sessions.append,
                         on_frame=pub.send if pub is not None and pub.connected else None,
                         record_dir=lab_sessions.recordings_dir(settings.data_dir), record_meta={"config": cfg.to_dict()})
    except BaseException:
        guard.done()  # nothing was driven
        raise
    flag = {"stop": False}

    def interrupted(*_):
        flag["stop"] = True

    old = signal.signal(signal.SIGTERM, interrupted), signal.signal(signal.SIGINT, interrupted)
    loop.radio = StopGate(loop.radio, lambda: flag["stop"])  # after Ctrl-C only zeros leave
    if not guard.wait_ready():
        loop._event("warning", "the guardian process did not start: a kill -9 of lab run would leave the robots on "
                               "their last command")
    if realtime:
        from matchlab.lab.process import raise_priority

        loop._event("priority", raise_priority())
    loop.start()
    why = "stopped"
    try:
        why = run_loop(loop, should_stop=lambda: flag["stop"] or loop.state in (STOPPED, ESTOPPED),
                       data_dir=settings.data_dir, owner="cli",
                       until=None if seconds is None else time.monotonic() + seconds)
        if flag["stop"]:
            why = "interrupted"
        elif loop.state in (STOPPED, ESTOPPED):
            why = loop.reason
    finally:
        loop.close(why)  # zeros at once, repeated
        guard.done()
        signal.signal(signal.SIGTERM, old[0])
        signal.signal(signal.SIGINT, old[1])
        release(settings.data_dir)
        if pub is not None:
            pub.close()
    status = loop.status()
    result = {"ended": why, "status": status, "match": None, "matches": [], "left_behind": left_behind,
              "events": list(loop.events)}
    for rec in sessions:
        for path in rec.finish():
            stored = lab_sessions.store_recording(path, settings.resolved_database_url)
            if stored is not None:
                result["matches"].append(stored)
    result["match"] = result["matches"][0] if result["matches"] else None
    if as_json:
        echo_json(result)
    else:
        t = status["timing"]["end_to_end_ms"]
        typer.echo(f"lab ended: {why}; {status['vision']['frames']} camera frames, {status['radio']['sent']} commands "
                   f"sent, end to end p50 {t['p50']} ms, p99 {t['p99']} ms", err=True)
        if result["match"]:
            typer.echo(f"session stored as match #{result['match']['match_id']} ({result['match']['frames']} frames)")
    if why.startswith("controller error"):
        raise typer.Exit(1)


def _publisher(channel: str, cfg):
    from matchlab.live.meta import ChannelMeta
    from matchlab.live.publisher import service_publisher
    from matchlab.robots.league import league as league_named

    lg = league_named(cfg.league, cfg.robots)
    ids = tuple(range(lg.robots_per_team))
    ours, theirs = f"{cfg.colour} ({cfg.strategy.label})", "yellow" if cfg.colour == "blue" else "blue"
    pub = service_publisher(channel, ChannelMeta(pitch=lg.pitch, team_names=(ours, theirs), player_ids=(ids, ids),
                                                 league=lg.name, frame_rate_hz=30.0), max_rate_hz=30.0)
    if pub.error:
        typer.echo(f"warning: {pub.error} (no live view)", err=True)
    return pub


def status(as_json: AsJson = False):
    """The lab running on this data directory (from the service or `matchlab lab run`), if any."""
    from matchlab.lab.status import read_status
    from matchlab.settings import get_settings

    st = read_status(get_settings().data_dir) or {"state": "closed"}
    if as_json:
        echo_json(st)
        return
    if st["state"] == "closed":
        typer.echo("no lab is running")
        return
    t = st["timing"]["end_to_end_ms"]
    typer.echo(f"{st['state']}{': ' + st['reason'] if st.get('reason') else ''} ({st['owner']}, pid {st['pid']}); "
               f"strategy {st['strategy']}, {st['colour']} on the {st['side']}; vision {st['vision']['url']} "
               f"age {st['vision']['age_ms']} ms; radio {st['radio']['name']}, {st['radio']['sent']} sent; "
               f"end to end p50 {t['p50']} ms, p99 {t['p99']} ms")
    for r in st["robots"]:
        typer.echo(f"  robot {r['id']}: {'seen' if r['seen'] else 'not seen'}, pose {r['pose']}, target {r['target']}, "
                   f"command {r['command']}")


def register(app: typer.Typer) -> None:
    lab_app = typer.Typer(help="The lab: vision PC in, radio out, the control loop with its watchdog (thesis §5.4).",
                          no_args_is_help=True)
    for fn in (run, status):
        command(lab_app, fn)
    app.add_typer(lab_app, name="lab")
