"""One camera frame of the simulated world: the teams see it, act, the world steps, the referee rules.

The one stepper behind the match runner (:mod:`.match`), the gymnasium env (:mod:`.env`),
``sim serve`` (:mod:`.serve`) and the Appendix A benchmarks (:mod:`.appendix_a`)::

    settled state -> each team's vision (A.1-A.2) -> Snapshot (own frame) -> team -> wheel pulses
        -> world.step(frame_steps) -> referee (goals, restarts) -> next settled state

A side without a team is driven from outside (the env's agent, ``sim serve``'s network
clients, set before :meth:`Stepper.step`). A team that is a
:class:`~matchlab.teams.BrainTeam` gives its whole :class:`~matchlab.teams.Turn` (decision,
command, thinking time); any other team its pulses only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.robots.league import League
from matchlab.robots.state import Snapshot, WorldState, snapshot_for
from matchlab.robots.team import Team, TeamSetup
from matchlab.sim.referee import Referee
from matchlab.sim.vision import Vision
from matchlab.sim.world import World
from matchlab.teams import Turn


@dataclass(frozen=True, eq=False)
class Sides:
    """The teams playing, by side (0 = left), and each one's vision."""

    teams: dict[int, Team]
    visions: dict[int, Vision]


def seeded_sides(lg: League, frame_s: float, seed: int, teams: dict[int, Team]) -> Sides:
    """``teams`` reset for ``lg``, each with its own vision; one seed sequence gives every stream
    (a vision's noise from stream ``side``, a team's own randomness from stream ``2 + side``),
    so one seed gives one match, and one team's noise never changes the other's."""
    seeds = np.random.SeedSequence(seed).spawn(4)
    visions = {}
    for side, team in teams.items():
        team.reset(TeamSetup(n=lg.robots_per_team, pitch=lg.pitch, robot=lg.robot, frame_s=frame_s,
                             seed=int(seeds[2 + side].generate_state(1)[0])))
        visions[side] = Vision(lg.vision, np.random.default_rng(seeds[side]), frame_s)
    return Sides(dict(teams), visions)


def _pulses(cmd, lg: League) -> np.ndarray:
    """A team's answer as (n, 2) int pulses; anything else stops its robots (robots stop when in doubt)."""
    if isinstance(cmd, np.ndarray) and cmd.dtype == np.int64 and cmd.shape == (lg.robots_per_team, 2):
        return cmd  # the usual answer (the motion stage's); World.command clips it
    try:
        p = np.asarray(cmd, dtype=float).reshape(lg.robots_per_team, 2)
    except (TypeError, ValueError):
        return np.zeros((lg.robots_per_team, 2), dtype=np.int64)
    p = np.where(np.isfinite(p), p, 0.0)
    return np.clip(np.rint(p), -lg.robot.max_pulses, lg.robot.max_pulses).astype(np.int64)


class Stepper:
    """``world`` with its ``referee`` (None: no rules, play on) and the ``sides`` playing it;
    one camera frame is ``frame_steps`` physics steps. ``frame`` counts the frames stepped."""

    def __init__(self, world: World, sides: Sides, *, referee: Referee | None = None, frame_steps: int = 1):
        self.world, self.sides, self.referee, self.frame_steps = world, sides, referee, int(frame_steps)
        self.league = world.league
        self.frame = 0

    @property
    def mode(self) -> str:
        return self.referee.mode if self.referee is not None else "play_on"

    @property
    def score(self) -> tuple[int, int]:
        return (self.referee.score[0], self.referee.score[1]) if self.referee is not None else (0, 0)

    def settle(self) -> WorldState:
        """The world's state after the referee looked at it (a goal or a restart places the robots)."""
        st = self.world.state()
        if self.referee is not None and self.referee.update(st):
            st = self.world.state()
        return st

    def snapshot(self, side: int, st: WorldState) -> Snapshot:
        """What team ``side`` sees of ``st`` this frame (its vision, its own frame); once a frame."""
        r = self.referee
        return snapshot_for(side, self.sides.visions[side].observe(st), frame=self.frame,
                            mode=r.kind if r is not None else "play_on", taker=r.taker if r is not None else -1,
                            score=self.score, pitch=self.league.pitch)

    def act(self, st: WorldState) -> dict[int, Turn | None]:
        """Every team answers ``st`` (the settled state); its wheel commands go to the world."""
        out: dict[int, Turn | None] = {}
        for side, team in self.sides.teams.items():
            snap = self.snapshot(side, st)
            play = getattr(team, "play", None)
            if play is not None:
                turn = play(snap)
                out[side] = turn
                self.world.command(side, turn.command.pulses)
            else:
                out[side] = None
                self.world.command(side, _pulses(team(snap), self.league))
        return out

    def step(self, st: WorldState) -> tuple[dict[int, Turn | None], WorldState]:
        """One frame from the settled state ``st``: the teams' turns and the next settled state."""
        turns = self.act(st)
        self.world.step(self.frame_steps)
        self.frame += 1
        return turns, self.settle()
