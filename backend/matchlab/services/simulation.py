"""Simulated matches as stored matches: play, write the tracking log, read it back, store it.

The log's bytes are the match's identity (its sha256), and one seed gives one log, so playing
the same match twice stores it once. What ``matchlab sim match --store`` / ``sim tournament``
and the ``sim-match`` / ``sim-tournament`` job kinds share; tournaments take a ``map``-like
callable for their matches (the CLI's process pool, a job's ``ctx.map`` over Dask).
"""

from __future__ import annotations

import hashlib
import io
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Callable

from matchlab.events import detect_events
from matchlab.io import read_match
from matchlab.io.tracking import write_tracking_jsonl
from matchlab.model.frame import Frame
from matchlab.model.match import Match
from matchlab.sim.match import FrameHook, MatchConfig, run_match
from matchlab.sim.tournament import Standings, play_task, tournament_tasks

MapLike = Callable[[Callable, Iterable], Iterable]


@dataclass(frozen=True, eq=False)
class SimulatedMatch:
    match: Match  # as read back from ``data``
    data: bytes  # the tracking JSON Lines log
    name: str


def log_name(cfg: MatchConfig) -> str:
    return f"sim-{cfg.league}-{cfg.home}-v-{cfg.away}-seed{cfg.seed}-{cfg.minutes:g}min.jsonl"


def live_frame(i: int, st, mode: str, score: tuple[int, int]) -> Frame:
    """The live channel's frame of a simulated state."""
    return Frame(t=st.t, ball=st.ball, players=st.robots[..., :2], cycle=i, playmode=mode, score=score,
                 body=st.robots[..., 2])


def simulate(cfg: MatchConfig, *, progress: Callable[[float], None] | None = None,
             live: Callable[[Frame], None] | None = None, home=None, away=None, clock=None,
             name: str | None = None, extra_meta: dict | None = None, on_frame: FrameHook | None = None
             ) -> SimulatedMatch:
    """Play ``cfg`` and return the match as its log reads back. ``live(frame)`` sees every frame;
    ``on_frame`` (:data:`matchlab.sim.match.FrameHook`) every frame with the teams' turns on it
    (when given, it publishes to the live channel itself); ``name`` and ``extra_meta`` (more
    metadata for the log's header) serve matches played by team objects (a controller's) rather
    than by name."""
    hook = on_frame
    if hook is None and live is not None:
        def hook(i, st, mode, score, turns):
            live(live_frame(i, st, mode, score))
    m = run_match(cfg, progress=progress, on_frame=hook, home=home, away=away, clock=clock)
    buf = io.StringIO()
    write_tracking_jsonl(m, buf, {"sim": cfg.to_dict(), **(extra_meta or {})})
    data = buf.getvalue().encode()
    name = name or log_name(cfg)
    return SimulatedMatch(read_match(data, name=name), data, name)


def channel_meta(cfg: MatchConfig):
    """What a live channel showing ``cfg``'s match carries (pitch, teams, ids, rate)."""
    from matchlab.live.meta import ChannelMeta
    from matchlab.robots.league import league_constants

    lg = cfg.make_league()
    ids = tuple(range(1, lg.robots_per_team + 1))
    return ChannelMeta(pitch=lg.pitch, team_names=(cfg.home, cfg.away), player_ids=(ids, ids), league=lg.name,
                       frame_rate_hz=1.0 / cfg.frame_s, kickable_distance=league_constants(lg, cfg.frame_s).kickable_distance)


def summary(sim: SimulatedMatch) -> dict:
    m = sim.match
    ev = detect_events(m)
    return {"name": sim.name, "teams": list(m.meta.team_names), "score": list(m.meta.final_score),
            "frames": m.n_frames, "frame_rate_hz": m.meta.frame_rate_hz, "sha256": m.meta.source_sha256,
            "events": [ev.team_summary(0), ev.team_summary(1)]}


def store(session, sim: SimulatedMatch, blob: bytes | None = None) -> tuple[int, bool]:
    """(match id, created) of the stored match; ``blob`` its ``to_npz_bytes()``, made before the
    transaction (:func:`matchlab.store.matches.add_match`)."""
    from matchlab.store import matches

    row, created = matches.add_match(session, sim.match, name=sim.name, blob=blob)
    return row.id, created


def tournament(teams: Sequence[str], *, games: int, seed: int, base: MatchConfig, map: MapLike = map,
               progress: Callable[[Iterable], Iterable] | None = None) -> dict:
    """Every ordered pairing plays ``games`` matches: ``{"teams", "table", "matches"}``."""
    tasks = tournament_tasks(teams, games, seed, base)
    outcomes = map(play_task, tasks)
    if progress is not None:
        outcomes = progress(outcomes)
    return Standings(tuple(teams), tuple(outcomes)).to_dict()


def tournament_size(teams: Sequence[str], games: int) -> int:
    return len(teams) * (len(teams) - 1) * games


def store_tournament(session, params: dict, result: dict) -> dict:
    """Keep a tournament's table as a game run (the games page lists it); returns its id."""
    from matchlab.store import games as game_store

    text = json.dumps(params, sort_keys=True)
    run = game_store.add_game_run(session, game="sim-tournament", params_json=text,
                                  input_hash=hashlib.sha256(f"sim-tournament:{text}".encode()).hexdigest(),
                                  results_json=json.dumps(result))
    return {"game_run_id": run.id}
