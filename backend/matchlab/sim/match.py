"""Simulated matches: world + referee + vision + two teams, recorded as a :class:`~matchlab.model.Match`.

One camera frame = ``frame_steps`` physics steps of ``step_ms`` (16 ms x 2 = 32 ms by default,
31.25 Hz, the nearest to the thesis's 30 fps camera on FIRASim's 16 ms step; ``--step-ms
16.667 --frame-steps 2`` gives exactly 30 Hz). Each frame (:class:`~matchlab.sim.step.Stepper`):
the referee applies the rules to the true state, the frame is recorded, each team's vision turns
the state into its snapshot, the teams answer with wheel pulses, the world steps. Everything random draws from one
``numpy`` seed sequence (one stream per team's vision and per team), and pymunk is
deterministic for the same inputs, so one seed gives one match, byte for byte.

The record is the true state (what an analyst's tracking log would ideally hold); the teams
act on what their vision saw. Play modes and scores are the referee's
(:mod:`matchlab.sim.referee`), so :func:`matchlab.events.detect_events` finds goals, passes
(kicks are inferred from the ball, as for any tracking log) and shots in it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Callable

import numpy as np

from matchlab.model.match import Match, MatchMeta, TeamInfo
from matchlab.robots.league import League, VisionSpec, league as league_named, league_constants
from matchlab.robots.state import WorldState
from matchlab.sim.errors import SimError
from matchlab.sim.referee import Referee
from matchlab.sim.step import Stepper, seeded_sides
from matchlab.sim.world import World
from matchlab.teams import Team, Turn, make_team

MAX_MINUTES = 600.0


@dataclass(frozen=True)
class MatchConfig:
    home: str = "role"  # the left team (defends x < 0)
    away: str = "role"
    league: str = "mirosot"
    robots: int | None = None  # per team; the league's default when None
    minutes: float = 10.0  # whole match, two halves
    seed: int = 0
    step_ms: float = 16.0
    frame_steps: int = 2
    noise: bool = True  # vision noise (Appendix A.1) on what the teams see
    latency_frames: int = 0
    drop_rate: float = 0.0
    goal_area_rule: bool = False

    def checked(self) -> "MatchConfig":
        """Itself, or :class:`SimError` naming the first impossible setting."""
        if not (isinstance(self.minutes, (int, float)) and 0 < self.minutes <= MAX_MINUTES):
            raise SimError(f"minutes must be in (0, {MAX_MINUTES:g}], not {self.minutes}")
        if not 1 <= int(self.frame_steps) <= 10:
            raise SimError(f"frame_steps must be 1-10, not {self.frame_steps}")
        if not 0 <= self.drop_rate < 1:
            raise SimError(f"drop_rate must be in [0, 1), not {self.drop_rate}")
        if not 0 <= self.latency_frames <= 30:
            raise SimError(f"latency_frames must be 0-30, not {self.latency_frames}")
        if not 1 <= self.step_ms <= 50:
            raise SimError(f"step_ms must be 1-50, not {self.step_ms}")
        self.make_league()
        for name in (self.home, self.away):
            make_team(name)
        return self

    def make_league(self) -> League:
        lg = league_named(self.league, self.robots)
        vis = lg.vision if self.noise else VisionSpec(sigma_pos=0.0, sigma_theta=0.0)
        vis = replace(vis, latency_frames=self.latency_frames, drop_rate=self.drop_rate)
        return replace(lg, vision=vis)

    @property
    def frame_s(self) -> float:
        return self.step_ms / 1000.0 * self.frame_steps

    def to_dict(self) -> dict:
        return asdict(self)


class Recorder:
    """Frame arrays of a match being played (preallocated for ``frames`` frames)."""

    def __init__(self, frames: int, n: int):
        self.players = np.full((frames, 2, n, 2), np.nan)
        self.body = np.full((frames, 2, n), np.nan)
        self.vel = np.full((frames, 2, n, 2), np.nan)
        self.ball = np.full((frames, 2), np.nan)
        self.ball_vel = np.full((frames, 2), np.nan)
        self.t = np.zeros(frames)
        self.mode = np.zeros(frames, dtype=np.int16)
        self.score = np.zeros((frames, 2), dtype=np.int16)
        self.names: list[str] = []
        self.count = 0

    def add(self, st: WorldState, mode: str, score) -> None:
        i = self.count
        self.players[i] = st.robots[..., :2]
        self.body[i] = st.robots[..., 2]
        self.vel[i] = st.robot_vel[..., :2]
        self.ball[i], self.ball_vel[i], self.t[i] = st.ball, st.ball_vel, st.t
        if mode not in self.names:
            self.names.append(mode)
        self.mode[i] = self.names.index(mode)
        self.score[i] = score
        self.count += 1

    def match(self, meta: MatchMeta) -> Match:
        T = self.count
        m = Match(meta=meta, frame=np.arange(T, dtype=np.int64), t=self.t[:T].round(6), ball=self.ball[:T],
                  players=self.players[:T], playmode=self.mode[:T], score=self.score[:T],
                  stopped=np.zeros(T, dtype=bool), playmode_names=tuple(self.names), ball_vel=self.ball_vel[:T],
                  player_vel=self.vel[:T], body=self.body[:T])
        m.validate()
        return m


FrameHook = Callable[[int, WorldState, str, tuple[int, int], dict[int, Turn | None]], None]


def run_match(config: MatchConfig, *, home: Team | None = None, away: Team | None = None,
              progress: Callable[[float], None] | None = None, on_frame: FrameHook | None = None,
              clock=None) -> Match:
    """Play one match and return it as a :class:`Match` (left = ``home``).

    ``home``/``away`` replace the named teams by team objects (a
    :class:`~matchlab.teams.BrainTeam` playing the controller, say). ``on_frame(i, state, mode,
    score, turns)`` sees every recorded frame with the teams' turns on it (the live view, a
    controlled match's track; no turns on the last frame); ``progress(share)`` is called about a
    hundred times. ``clock`` (:class:`~matchlab.robots.clock.RealClock`) paces the frames in
    real time; none runs flat out.
    """
    cfg = config.checked()
    lg = cfg.make_league()
    world = World(lg, step_s=cfg.step_ms / 1000.0)
    frame_s = cfg.frame_s
    total = int(round(cfg.minutes * 60.0 / frame_s))
    referee = Referee(world, half_s=total * frame_s / 2.0, goal_area_rule=cfg.goal_area_rule)
    teams = [home or make_team(cfg.home), away or make_team(cfg.away)]
    stepper = Stepper(world, seeded_sides(lg, frame_s, cfg.seed, {0: teams[0], 1: teams[1]}), referee=referee,
                      frame_steps=cfg.frame_steps)
    rec = Recorder(total + 1, lg.robots_per_team)
    referee.start()
    tick = max(1, total // 100)
    t0 = clock.now() if clock is not None else 0.0
    st = stepper.settle()
    for i in range(total + 1):
        if clock is not None:
            clock.sleep_until(t0 + i * frame_s)
        mode, score = referee.mode, stepper.score
        rec.add(st, mode, score)
        if referee.finished:
            if on_frame is not None:
                on_frame(i, st, mode, score, {})
            break
        turns, nxt = stepper.step(st)
        if on_frame is not None:
            on_frame(i, st, mode, score, turns)
        st = nxt
        if progress is not None and i % tick == 0:
            progress(i / total)
    meta = MatchMeta(
        league=lg.name, format="sim", format_version="1",
        teams=(TeamInfo(teams[0].name, tuple(range(1, lg.robots_per_team + 1))),
               TeamInfo(teams[1].name, tuple(range(1, lg.robots_per_team + 1)))),
        final_score=(referee.score[0], referee.score[1]), pitch=lg.pitch, constants=league_constants(lg, frame_s),
        frame_rate_hz=1.0 / frame_s, source_name=f"sim-{teams[0].name}-{teams[1].name}-seed{cfg.seed}",
        params={"sim": cfg.to_dict()},
    )
    if progress is not None:
        progress(1.0)
    return rec.match(meta)
